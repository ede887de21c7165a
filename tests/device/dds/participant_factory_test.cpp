#include "hsc/device/dds/participant_factory.hpp"

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <gtest/gtest.h>
#include <unistd.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include <chrono>
#include <mutex>
#include <stdexcept>
#include <vector>

#include "hsc/tests/support/dds_domain.hpp"
#include "hsc/tests/support/dds_test_profile.hpp"
#include "hsc/tests/support/process_sockets.hpp"
#include "hsc/tests/support/wait.hpp"

namespace hsc::device {
namespace {

namespace rtps = eprosima::fastrtps::rtps;
using std::chrono::milliseconds;

DdsProfile FactoryTestProfile() {
  return {test::TestDdsProfile().xml_file, test::TestDdsProfile().participant_profile};
}

// What remote participants announce about themselves.
class DiscoveryRecorder : public fdds::DomainParticipantListener {
 public:
  void on_participant_discovery(fdds::DomainParticipant*,
                                rtps::ParticipantDiscoveryInfo&& info) override {
    if (info.status != rtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT) return;
    std::lock_guard lock(mutex_);
    ++discovered_;
    for (const auto* list : {&info.info.metatraffic_locators, &info.info.default_locators}) {
      unicast_.insert(unicast_.end(), list->unicast.begin(), list->unicast.end());
      multicast_ += list->multicast.size();
    }
  }
  int discovered() const {
    std::lock_guard lock(mutex_);
    return discovered_;
  }
  std::vector<rtps::Locator_t> unicast() const {
    std::lock_guard lock(mutex_);
    return unicast_;
  }
  std::size_t multicast() const {
    std::lock_guard lock(mutex_);
    return multicast_;
  }

 private:
  mutable std::mutex mutex_;
  int discovered_ = 0;
  std::vector<rtps::Locator_t> unicast_;
  std::size_t multicast_ = 0;
};

// Two participants made by the factory discover each other; what they announce and which
// sockets this process holds are all loopback.
void ExpectLoopbackOnly(const DdsProfile& profile) {
  const int domain = test::UniqueDomainId();
  DiscoveryRecorder recorder_a;
  DiscoveryRecorder recorder_b;
  ParticipantPtr a = CreateParticipant(profile, domain, &recorder_a, fdds::StatusMask::none());
  ParticipantPtr b = CreateParticipant(profile, domain, &recorder_b, fdds::StatusMask::none());
  ASSERT_TRUE(
      test::WaitUntil([&] { return recorder_a.discovered() > 0 && recorder_b.discovered() > 0; },
                      milliseconds(10000)))
      << "the two participants did not discover each other in domain " << domain;
  const auto sockets = test::UdpSocketsOfProcess(getpid());
  EXPECT_FALSE(sockets.empty());
  for (const auto& s : sockets) {
    EXPECT_EQ(s.local_address, "127.0.0.1")
        << "a UDP socket on " << s.local_address << ":" << s.local_port;
  }
  for (const auto* recorder : {&recorder_a, &recorder_b}) {
    EXPECT_EQ(recorder->multicast(), 0u) << "a multicast locator was announced";
    ASSERT_FALSE(recorder->unicast().empty());
    for (const auto& loc : recorder->unicast()) {
      if (loc.kind == LOCATOR_KIND_SHM) continue;  // shared memory never leaves the host
      EXPECT_EQ(loc.kind, LOCATOR_KIND_UDPv4);
      EXPECT_EQ(rtps::IPLocator::toIPv4string(loc), "127.0.0.1");
    }
  }
}

TEST(ParticipantFactory, TestProfileParticipantsAnnounceAndListenOnLoopbackOnly) {
  ExpectLoopbackOnly(FactoryTestProfile());
}

TEST(ParticipantFactory, DefaultProfileParticipantsAnnounceAndListenOnLoopbackOnly) {
  ExpectLoopbackOnly(DefaultDdsProfile());
}

TEST(ParticipantFactory, AnEmptyProfileNameTakesTheFilesDefaultProfile) {
  ExpectLoopbackOnly({test::TestDdsProfile().xml_file, ""});
}

// No shared memory: a killed peer leaves Fast DDS 2.9's interprocess mutexes locked and takes
// the survivor down (tested by killing the device in a loop, tests/app/main_test.cpp).
TEST(ParticipantFactory, DefaultProfileConfiguresLoopbackUdpOnlyWithoutMulticast) {
  ParticipantPtr participant = CreateParticipant(DefaultDdsProfile(), test::UniqueDomainId());
  const fdds::DomainParticipantQos& qos = participant->get_qos();
  EXPECT_FALSE(qos.transport().use_builtin_transports);
  int udp = 0;
  int shm = 0;
  for (const auto& transport : qos.transport().user_transports) {
    if (auto d = std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(
            transport)) {
      ++udp;
      EXPECT_EQ(d->interfaceWhiteList, (std::vector<std::string>{"127.0.0.1"}));
    } else if (std::dynamic_pointer_cast<eprosima::fastdds::rtps::SharedMemTransportDescriptor>(
                   transport)) {
      ++shm;
    } else {
      ADD_FAILURE() << "a transport that is neither UDPv4 nor shared memory";
    }
  }
  EXPECT_EQ(udp, 1);
  EXPECT_EQ(shm, 0);
  const auto& builtin = qos.wire_protocol().builtin;
  EXPECT_TRUE(builtin.metatrafficMulticastLocatorList.empty());
  EXPECT_TRUE(qos.wire_protocol().default_multicast_locator_list.empty());
  ASSERT_FALSE(builtin.metatrafficUnicastLocatorList.empty());
  for (const auto& loc : builtin.metatrafficUnicastLocatorList) {
    EXPECT_EQ(rtps::IPLocator::toIPv4string(loc), "127.0.0.1");
  }
  ASSERT_FALSE(builtin.initialPeersList.empty());
  for (const auto& loc : builtin.initialPeersList) {
    EXPECT_EQ(rtps::IPLocator::toIPv4string(loc), "127.0.0.1");
  }
}

TEST(ParticipantFactory, AMissingFileIsAnErrorNamingIt) {
  try {
    CreateParticipant({"/nonexistent/profile.xml", ""}, test::UniqueDomainId());
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/profile.xml"), std::string::npos)
        << e.what();
  }
}

TEST(ParticipantFactory, AnUnknownProfileNameIsAnErrorNamingIt) {
  try {
    CreateParticipant({test::TestDdsProfile().xml_file, "no_such_profile"}, test::UniqueDomainId());
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_profile"), std::string::npos) << e.what();
  }
}

TEST(ParticipantFactory, ADomainIdOutOfRangeIsRefused) {
  EXPECT_THROW(CreateParticipant(FactoryTestProfile(), 233), std::invalid_argument);
  EXPECT_THROW(CreateParticipant(FactoryTestProfile(), -1), std::invalid_argument);
}

}  // namespace
}  // namespace hsc::device
