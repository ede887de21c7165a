// hsc_site_status_watch: a site's observer watching the device's status (tests of the site's
// network, README.md "Deploying at a site").
//
//   hsc_site_status_watch --site DIR
//
// Joins the site with DIR's identity (an observer may read DeviceStatus and write nothing),
// prints "watching" once its reader exists, then one line per change of the device's mode or
// latched faults: "status mode=M faults=0xF at_ms=T reason=…", T the steady (monotonic) clock
// in ms, the same clock as every process on the host. Ends on SIGTERM/SIGINT (exit 0).

#include <signal.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <thread>

#include "device_topicsPubSubTypes.h"
#include "hsc/device/dds/dds_entities.hpp"
#include "hsc/device/dds/idl_conversions.hpp"
#include "hsc/device/dds/participant_factory.hpp"
#include "hsc/device/dds/site_profile.hpp"
#include "hsc/device/dds/topic_qos.hpp"

namespace {

std::atomic<bool> g_stop{false};

void OnSignal(int) {
  g_stop = true;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace hsc::device;
  std::string site;
  double lease_ms = 500.0;
  CLI::App app{"A site observer printing the device's mode and faults as they change"};
  app.add_option("--site", site, "the observer's host folder")->required();
  app.add_option("--liveliness-lease-ms", lease_ms, "as the device's");
  CLI11_PARSE(app, argc, argv);
  struct sigaction action {};
  action.sa_handler = OnSignal;
  sigaction(SIGTERM, &action, nullptr);
  sigaction(SIGINT, &action, nullptr);
  try {
    const SiteProfile profile = LoadSiteProfile(site);
    ParticipantPtr participant = CreateParticipant(profile.profile, profile.config.domain_id);
    fdds::Topic* topic = MakeTopic(
        *participant, fdds::TypeSupport(new idl::DeviceStatusPubSubType()), kDeviceStatusTopic);
    fdds::Subscriber* subscriber = participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    const TopicTiming timing{lease_ms * 1e-3, 1.0};
    fdds::DataReader* reader =
        MakeReader(*subscriber, *topic, DeviceStatusReaderQos(*subscriber, timing));
    std::printf("watching\n");
    std::fflush(stdout);
    idl::DeviceStatus wire;
    DeviceStatus status;
    int last_mode = -1;
    std::uint32_t last_faults = 0xffffffff;
    while (!g_stop) {
      fdds::SampleInfo info;
      while (reader->take_next_sample(&wire, &info) ==
             eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data || FromIdl(wire, status) != WireError::kOk) continue;
        const int mode = static_cast<int>(status.mode);
        if (mode == last_mode && status.latched_faults == last_faults) continue;
        last_mode = mode;
        last_faults = status.latched_faults;
        const auto now = std::chrono::steady_clock::now().time_since_epoch();
        std::printf("status mode=%d faults=0x%x at_ms=%lld reason=%s\n", mode,
                    status.latched_faults,
                    static_cast<long long>(
                        std::chrono::duration_cast<std::chrono::milliseconds>(now).count()),
                    status.fault_reason.data());
        std::fflush(stdout);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hsc_site_status_watch: %s\n", e.what());
    return 1;
  }
}
