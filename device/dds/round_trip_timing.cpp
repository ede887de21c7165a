#include "hsc/device/dds/round_trip_timing.hpp"

#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#include <algorithm>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

#include "device_topicsPubSubTypes.h"
#include "hsc/device/dds/dds_entities.hpp"
#include "hsc/device/dds/participant_factory.hpp"
#include "hsc/device/dds/topic_qos.hpp"

namespace hsc::device {
namespace {

using eprosima::fastrtps::types::ReturnCode_t;
using WallClock = std::chrono::steady_clock;

/// Echo side: every command is answered from the listener with a batch of the same seq.
class EchoListener : public fdds::DataReaderListener {
 public:
  EchoListener(fdds::DataWriter* writer, int samples) : writer_(writer) {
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

/// Ping side: the newest reply's seq, handed to the waiting thread.
class PongListener : public fdds::DataReaderListener {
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

/// The ping side (`ping`) or the echo side of the bare ping-pong.
Endpoints MakePingPong(const DdsProfile& profile, int domain, bool ping,
                       fdds::DataReaderListener* listener) {
  const TopicTiming timing{1.0, 1.0};
  Endpoints e;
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

double Us(WallClock::time_point a, WallClock::time_point b) {
  return std::chrono::duration<double, std::micro>(b - a).count();
}

}  // namespace

struct BareEcho::Impl {
  Endpoints endpoints;
  std::unique_ptr<EchoListener> listener;
  ~Impl() {
    if (endpoints.reader != nullptr) endpoints.reader->set_listener(nullptr);
    endpoints.participant.reset();
  }
};

BareEcho::BareEcho(const DdsProfile& profile, int domain, int samples)
    : impl_(std::make_unique<Impl>()) {
  // The listener needs the writer, the writer needs the participant: make, then attach.
  impl_->endpoints = MakePingPong(profile, domain, false, nullptr);
  impl_->listener = std::make_unique<EchoListener>(impl_->endpoints.writer, samples);
  impl_->endpoints.reader->set_listener(impl_->listener.get(), fdds::StatusMask::data_available());
}

BareEcho::~BareEcho() = default;

struct BarePing::Impl {
  PongListener pong;
  Endpoints endpoints;
  idl::FilterCommand command;
  std::uint64_t seq = 0;
  ~Impl() {
    if (endpoints.reader != nullptr) endpoints.reader->set_listener(nullptr);
    endpoints.participant.reset();
  }
};

BarePing::BarePing(const DdsProfile& profile, int domain) : impl_(std::make_unique<Impl>()) {
  impl_->endpoints = MakePingPong(profile, domain, true, &impl_->pong);
  impl_->command.ticks_to_advance(kTimedStepTicks);
}

BarePing::~BarePing() = default;

bool BarePing::Matched() const {
  fdds::PublicationMatchedStatus pub;
  fdds::SubscriptionMatchedStatus sub;
  impl_->endpoints.writer->get_publication_matched_status(pub);
  impl_->endpoints.reader->get_subscription_matched_status(sub);
  return pub.current_count > 0 && sub.current_count > 0;
}

bool BarePing::WaitForMatch(std::chrono::milliseconds timeout) const {
  const auto deadline = WallClock::now() + timeout;
  while (!Matched() && WallClock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return Matched();
}

bool BarePing::RoundTrip(std::chrono::milliseconds timeout) {
  impl_->command.seq(++impl_->seq);
  impl_->endpoints.writer->write(&impl_->command);
  return impl_->pong.WaitFor(impl_->seq, timeout);
}

RoundTripTimingResult MeasureRoundTrips(BarePing& bare, DeviceLink& link,
                                        const RoundTripTimingOptions& options) {
  RoundTripTimingResult r;
  const auto wanted = static_cast<std::size_t>(std::max(options.round_trips, 0));
  const int block = std::max(options.block, 1);
  r.bare_us.reserve(wanted);
  r.step_us.reserve(wanted);
  FilterCommand command;
  command.mode = FilterMode::kTrial;
  command.ticks_to_advance = kTimedStepTicks;
  DeviceSampleBatch reply;
  std::uint64_t step_seq = 0;
  for (int i = 0; i < options.warm_up; ++i) {
    bare.RoundTrip(options.timeout);
    command.seq = ++step_seq;
    link.Step(command, &reply, options.timeout);
  }
  while (r.bare_us.size() + r.bare_lost < wanted || r.step_us.size() + r.step_lost < wanted) {
    for (int i = 0; i < block && r.bare_us.size() + r.bare_lost < wanted; ++i) {
      const auto start = WallClock::now();
      const bool got = bare.RoundTrip(options.timeout);
      const auto end = WallClock::now();
      if (got) {
        r.bare_us.push_back(Us(start, end));
      } else {
        ++r.bare_lost;
      }
    }
    for (int i = 0; i < block && r.step_us.size() + r.step_lost < wanted; ++i) {
      command.seq = ++step_seq;
      command.task_state.trial_time_s = static_cast<double>(step_seq) / 60.0;
      command.task_state.x << 3.0 - 1e-4 * static_cast<double>(step_seq % 10000), 0.0, 0.0, 0.0;
      const auto start = WallClock::now();
      const LinkResult result = link.Step(command, &reply, options.timeout);
      const auto end = WallClock::now();
      if (result == LinkResult::kOk && reply.count == kTimedStepTicks) {
        r.step_us.push_back(Us(start, end));
      } else {
        ++r.step_lost;
      }
    }
  }
  return r;
}

}  // namespace hsc::device
