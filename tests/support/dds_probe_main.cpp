// hsc_dds_probe: a minimal DDS participant in its own process, for tests of the DDS set-up.
//
//   hsc_dds_probe --domain N [--lifetime-s S]
//
// Creates a participant from the test profile in domain N and prints one line per event:
//   ready <guid-prefix>
//   discovered <guid-prefix> unicast=<n> non_loopback=<n> multicast=<n>
//   stopped
// It ends on SIGTERM/SIGINT (exit 0) or after --lifetime-s seconds (exit 3), so it never
// outlives a test that forgot it.

#include <fastdds/rtps/common/Locator.h>
#include <fastrtps/utils/IPLocator.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>

#include <signal.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>
#include <thread>

#include "hsc/tests/support/dds_test_profile.hpp"

namespace {

namespace fdds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;

std::atomic<bool> g_stop{false};

void OnSignal(int) {
  g_stop = true;
}

std::string PrefixString(const rtps::GuidPrefix_t& prefix) {
  std::ostringstream s;
  s << prefix;
  return s.str();
}

class Listener : public fdds::DomainParticipantListener {
 public:
  void on_participant_discovery(fdds::DomainParticipant*,
                                rtps::ParticipantDiscoveryInfo&& info) override {
    if (info.status != rtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT) return;
    int unicast = 0;
    int non_loopback = 0;
    int multicast = 0;
    for (const auto* list : {&info.info.metatraffic_locators, &info.info.default_locators}) {
      for (const auto& loc : list->unicast) {
        ++unicast;
        if (rtps::IPLocator::toIPv4string(loc) != "127.0.0.1") ++non_loopback;
      }
      multicast += static_cast<int>(list->multicast.size());
    }
    std::printf("discovered %s unicast=%d non_loopback=%d multicast=%d\n",
                PrefixString(info.info.m_guid.guidPrefix).c_str(), unicast, non_loopback,
                multicast);
    std::fflush(stdout);
  }
};

}  // namespace

int main(int argc, char** argv) {
  int domain = -1;
  int lifetime_s = 60;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--domain") == 0 && i + 1 < argc) {
      domain = std::atoi(argv[++i]);
    } else if (std::strcmp(argv[i], "--lifetime-s") == 0 && i + 1 < argc) {
      lifetime_s = std::atoi(argv[++i]);
    } else {
      std::fprintf(stderr, "hsc_dds_probe: unknown argument '%s'\n", argv[i]);
      return 2;
    }
  }
  if (domain < 0 || domain > 232) {
    std::fprintf(stderr, "hsc_dds_probe: --domain N with 0 <= N <= 232 is required\n");
    return 2;
  }
  struct sigaction action {};
  action.sa_handler = OnSignal;
  sigaction(SIGTERM, &action, nullptr);
  sigaction(SIGINT, &action, nullptr);

  hsc::test::LoadTestDdsProfile();
  Listener listener;
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipant* participant = factory->create_participant_with_profile(
      static_cast<fdds::DomainId_t>(domain), hsc::test::TestDdsProfile().participant_profile,
      &listener, fdds::StatusMask::none());
  if (participant == nullptr) {
    std::fprintf(stderr, "hsc_dds_probe: could not create a participant in domain %d\n", domain);
    return 1;
  }
  std::printf("ready %s\n", PrefixString(participant->guid().guidPrefix).c_str());
  std::fflush(stdout);

  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(lifetime_s);
  while (!g_stop && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  factory->delete_participant(participant);
  std::printf("stopped\n");
  std::fflush(stdout);
  return g_stop ? 0 : 3;
}
