#pragma once

// The bare Fast DDS ping-pong of the lockstep step's message sizes: same generated types, same
// QoS, same participant factory and profile as the device and its link; no device loop and no
// hand-off between threads on the echo side (it replies from the DDS listener).

#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>

#include "device_topicsPubSubTypes.h"
#include "hsc/device/dds/dds_entities.hpp"
#include "hsc/device/dds/participant_factory.hpp"
#include "hsc/device/dds/topic_qos.hpp"

namespace hsc::device {

using eprosima::fastrtps::types::ReturnCode_t;

constexpr const char* kPingTopic = "hsc_bench_Ping";
constexpr const char* kPongTopic = "hsc_bench_Pong";

/// Echo side: every command is answered from the listener with a batch of the same seq.
class Echo : public fdds::DataReaderListener {
 public:
  Echo(fdds::DataWriter* writer, int samples) : writer_(writer) {
    reply_.samples().resize(static_cast<std::size_t>(samples));
    for (int i = 0; i < samples; ++i) {
      reply_.samples()[static_cast<std::size_t>(i)].tick(i);
      reply_.samples()[static_cast<std::size_t>(i)].time_s(0.001 * i);
    }
  }
  void on_data_available(fdds::DataReader* reader) override {
    fdds::SampleInfo info;
    while (reader->take_next_sample(&command_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      reply_.seq(command_.seq());
      writer_->write(&reply_);
    }
  }

 private:
  fdds::DataWriter* writer_;
  idl::FilterCommand command_;
  idl::DeviceSamples reply_;
};

/// Ping side: the newest reply's seq, handed to the waiting main thread.
class Pong : public fdds::DataReaderListener {
 public:
  void on_data_available(fdds::DataReader* reader) override {
    fdds::SampleInfo info;
    while (reader->take_next_sample(&reply_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      {
        const std::lock_guard lock(mutex_);
        last_seq_ = reply_.seq();
      }
      changed_.notify_one();
    }
  }
  bool WaitFor(std::uint64_t seq, std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    return changed_.wait_for(lock, timeout, [&] { return last_seq_ >= seq; });
  }

 private:
  idl::DeviceSamples reply_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::uint64_t last_seq_ = 0;
};

struct Endpoints {
  ParticipantPtr participant;
  fdds::DataWriter* writer = nullptr;
  fdds::DataReader* reader = nullptr;
};

/// The ping side (`ping`) or the echo side of the bare ping-pong, from `profile_file` (empty:
/// the default profile) in `domain`.
inline Endpoints MakePingPong(const std::string& profile_file, int domain, bool ping,
                              fdds::DataReaderListener* listener) {
  const TopicTiming timing{1.0, 1.0};
  Endpoints e;
  const DdsProfile profile =
      profile_file.empty() ? DefaultDdsProfile() : DdsProfile{profile_file, ""};
  e.participant = CreateParticipant(profile, domain);
  fdds::Topic* ping_topic =
      MakeTopic(*e.participant, fdds::TypeSupport(new idl::FilterCommandPubSubType()), kPingTopic);
  fdds::Topic* pong_topic =
      MakeTopic(*e.participant, fdds::TypeSupport(new idl::DeviceSamplesPubSubType()), kPongTopic);
  fdds::Publisher* publisher = e.participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  fdds::Subscriber* subscriber = e.participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (ping) {
    e.writer = MakeWriter(*publisher, *ping_topic, FilterCommandWriterQos(*publisher, timing));
    e.reader = MakeReader(*subscriber, *pong_topic, DeviceSamplesReaderQos(*subscriber, timing),
                          listener, fdds::StatusMask::data_available());
  } else {
    e.writer = MakeWriter(*publisher, *pong_topic, DeviceSamplesWriterQos(*publisher, timing));
    e.reader = MakeReader(*subscriber, *ping_topic, FilterCommandReaderQos(*subscriber, timing),
                          listener, fdds::StatusMask::data_available());
  }
  return e;
}

inline bool Matched(const Endpoints& e) {
  fdds::PublicationMatchedStatus pub;
  fdds::SubscriptionMatchedStatus sub;
  e.writer->get_publication_matched_status(pub);
  e.reader->get_subscription_matched_status(sub);
  return pub.current_count > 0 && sub.current_count > 0;
}

/// One round trip: sends a 17-tick FilterCommand with `seq` and waits for its reply.
inline bool PingOnce(const Endpoints& e, Pong& pong, idl::FilterCommand& command, std::uint64_t seq,
                     std::chrono::milliseconds timeout) {
  command.seq(seq);
  e.writer->write(&command);
  return pong.WaitFor(seq, timeout);
}

}  // namespace hsc::device
