#include "hsc/tests/support/dds_test_profile.hpp"

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <gtest/gtest.h>
#include <unistd.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include <chrono>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "hsc/tests/support/child_process.hpp"
#include "hsc/tests/support/dds_domain.hpp"
#include "hsc/tests/support/process_sockets.hpp"
#include "hsc/tests/support/wait.hpp"

namespace hsc::test {
namespace {

namespace fdds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
using std::chrono::milliseconds;

void ExpectAllLoopbackUdp(const rtps::LocatorList_t& list, const char* what) {
  EXPECT_FALSE(list.empty()) << what << " is empty";
  for (const auto& loc : list) {
    EXPECT_EQ(loc.kind, LOCATOR_KIND_UDPv4) << what;
    EXPECT_EQ(rtps::IPLocator::toIPv4string(loc), "127.0.0.1") << what;
  }
}

TEST(DdsTestProfile, ParticipantUsesLoopbackUdpOnlyWithoutMulticast) {
  LoadTestDdsProfile();
  fdds::DomainParticipantQos qos;
  ASSERT_EQ(fdds::DomainParticipantFactory::get_instance()->get_participant_qos_from_profile(
                TestDdsProfile().participant_profile, qos),
            eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);

  // Only our UDPv4 transport: no built-in shared-memory (or other) transport.
  EXPECT_FALSE(qos.transport().use_builtin_transports);
  ASSERT_EQ(qos.transport().user_transports.size(), 1u);
  auto udp = std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(
      qos.transport().user_transports.front());
  ASSERT_NE(udp, nullptr) << "the only transport must be UDPv4";
  EXPECT_EQ(udp->interfaceWhiteList, (std::vector<std::string>{"127.0.0.1"}));

  const auto& builtin = qos.wire_protocol().builtin;
  ExpectAllLoopbackUdp(builtin.metatrafficUnicastLocatorList, "metatraffic unicast");
  ExpectAllLoopbackUdp(builtin.initialPeersList, "initial peers");
  ExpectAllLoopbackUdp(qos.wire_protocol().default_unicast_locator_list, "default unicast");
  EXPECT_TRUE(builtin.metatrafficMulticastLocatorList.empty());
  EXPECT_TRUE(qos.wire_protocol().default_multicast_locator_list.empty());
}

TEST(DdsTestProfile, WritersAndReadersHaveDataSharingOff) {
  LoadTestDdsProfile();
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipant* participant = factory->create_participant_with_profile(
      UniqueDomainId(), TestDdsProfile().participant_profile);
  ASSERT_NE(participant, nullptr);
  fdds::Publisher* publisher = participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  fdds::Subscriber* subscriber = participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  ASSERT_NE(publisher, nullptr);
  ASSERT_NE(subscriber, nullptr);
  EXPECT_EQ(publisher->get_default_datawriter_qos().data_sharing().kind(), fdds::OFF);
  EXPECT_EQ(subscriber->get_default_datareader_qos().data_sharing().kind(), fdds::OFF);
  participant->delete_contained_entities();
  factory->delete_participant(participant);
}

// Records what remote participants announce about themselves.
class DiscoveryRecorder : public fdds::DomainParticipantListener {
 public:
  struct Remote {
    std::vector<rtps::Locator_t> unicast;
    size_t multicast = 0;
  };

  void on_participant_discovery(fdds::DomainParticipant*,
                                rtps::ParticipantDiscoveryInfo&& info) override {
    if (info.status != rtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT) return;
    Remote remote;
    for (const auto* list : {&info.info.metatraffic_locators, &info.info.default_locators}) {
      remote.unicast.insert(remote.unicast.end(), list->unicast.begin(), list->unicast.end());
      remote.multicast += list->multicast.size();
    }
    std::lock_guard lock(mutex_);
    remotes_.push_back(std::move(remote));
  }

  std::vector<Remote> remotes() const {
    std::lock_guard lock(mutex_);
    return remotes_;
  }

 private:
  mutable std::mutex mutex_;
  std::vector<Remote> remotes_;
};

TEST(DdsTestProfile, TwoProcessesDiscoverEachOtherOverLoopbackOnly) {
  LoadTestDdsProfile();
  const int domain = UniqueDomainId();
  auto probe = ChildProcess::Start({HSC_DDS_PROBE, "--domain", std::to_string(domain)});
  ASSERT_TRUE(probe->WaitForLine("ready", milliseconds(10000))) << probe->Output();

  DiscoveryRecorder recorder;
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipant* participant = factory->create_participant_with_profile(
      domain, TestDdsProfile().participant_profile, &recorder, fdds::StatusMask::none());
  ASSERT_NE(participant, nullptr);

  // Both directions: we see the probe, the probe sees us.
  const bool we_saw_it =
      WaitUntil([&] { return !recorder.remotes().empty(); }, milliseconds(15000));
  const auto its_line = probe->WaitForLine("discovered", milliseconds(15000));
  // What both processes listen on, while both participants live.
  const auto probe_sockets = UdpSocketsOfProcess(probe->pid());
  const auto our_sockets = UdpSocketsOfProcess(getpid());
  participant->set_listener(nullptr);
  factory->delete_participant(participant);

  for (const auto* sockets : {&probe_sockets, &our_sockets}) {
    EXPECT_FALSE(sockets->empty());
    for (const auto& s : *sockets) {
      EXPECT_EQ(s.local_address, "127.0.0.1")
          << "a UDP socket on " << s.local_address << ":" << s.local_port
          << " (multicast or wildcard binds must not exist)";
    }
  }

  ASSERT_TRUE(we_saw_it) << "no participant discovered in domain " << domain;
  ASSERT_TRUE(its_line) << probe->Output();
  for (const auto& remote : recorder.remotes()) {
    EXPECT_EQ(remote.multicast, 0u) << "the probe announced a multicast locator";
    ASSERT_FALSE(remote.unicast.empty());
    for (const auto& loc : remote.unicast) {
      EXPECT_EQ(rtps::IPLocator::toIPv4string(loc), "127.0.0.1");
    }
  }
  EXPECT_NE(its_line->find("non_loopback=0"), std::string::npos) << *its_line;
  EXPECT_NE(its_line->find("multicast=0"), std::string::npos) << *its_line;

  // SIGTERM ends the probe cleanly: it deletes its participant and exits 0.
  const ExitStatus status = probe->Stop();
  EXPECT_TRUE(status.Succeeded()) << status.Describe() << "\n" << probe->Output();
  EXPECT_EQ(probe->CountLines("stopped"), 1);
}

}  // namespace
}  // namespace hsc::test
