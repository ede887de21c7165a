// hsc_device_app_probe: a minimal app for tests that need an app process to kill.
//
//   hsc_device_app_probe --domain N --profile FILE.xml [--participant-profile NAME]
//                        --mode realtime|lockstep [--liveliness-lease-ms L] [--lifetime-s S]
//                        [--wait-ms W]
//
// Connects to the device through DdsDeviceLink, enables it, prints "feeding", then keeps it
// fed like the session runner does: a FilterCommand every 16 ms (lockstep: a 16-tick step).
// Ends on SIGTERM/SIGINT (exit 0) or after --lifetime-s (exit 3); exit 1 if the device never
// answered in --wait-ms (default 15 s); exit 4 if Fast DDS refused its participant or writers
// (a site's DDS Security: an expired certificate, no write grant).

#include <signal.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <exception>
#include <memory>
#include <thread>

#include "hsc/device/dds/dds_device_link.hpp"

namespace {

std::atomic<bool> g_stop{false};
void OnSignal(int) {
  g_stop = true;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace hsc::device;
  using std::chrono::milliseconds;
  DdsDeviceLinkOptions options;
  std::string mode = "realtime";
  double lease_ms = 500.0;
  int lifetime_s = 60;
  int wait_ms = 15000;
  options.profile.participant_profile.clear();  // the file's default unless named
  CLI::App app{"A minimal app that keeps a device enabled and fed"};
  app.add_option("--domain", options.domain_id, "DDS domain id")->required();
  app.add_option("--profile", options.profile.xml_file, "Fast DDS XML profile")->required();
  app.add_option("--mode", mode, "the device's clock mode")
      ->check(CLI::IsMember({"realtime", "lockstep"}));
  app.add_option("--liveliness-lease-ms", lease_ms, "as the device's");
  app.add_option("--lifetime-s", lifetime_s, "ends by itself after this long");
  app.add_option("--participant-profile", options.profile.participant_profile,
                 "participant profile in --profile (default: the file's default)");
  app.add_option("--wait-ms", wait_ms, "how long to wait for the device");
  CLI11_PARSE(app, argc, argv);
  options.lockstep = mode == "lockstep";
  options.timing.liveliness_lease_s = lease_ms * 1e-3;
  options.timing.filter_command_deadline_s = 1.0;

  struct sigaction action {};
  action.sa_handler = OnSignal;
  sigaction(SIGTERM, &action, nullptr);
  sigaction(SIGINT, &action, nullptr);

  std::unique_ptr<DdsDeviceLink> made;
  try {
    made = std::make_unique<DdsDeviceLink>(options);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hsc_device_app_probe: refused: %s\n", e.what());
    return 4;
  }
  DdsDeviceLink& link = *made;
  if (link.WaitForDevice(milliseconds(wait_ms)) != LinkResult::kOk) {
    std::fprintf(stderr, "hsc_device_app_probe: no device in domain %d\n", options.domain_id);
    return 1;
  }
  DeviceControl enable;
  enable.kind = ControlKind::kEnable;
  const ControlAck ack = link.SendControl(enable, milliseconds(5000));
  if (ack.result != LinkResult::kOk) {
    std::fprintf(stderr, "hsc_device_app_probe: enable: %s %s\n", Describe(ack.result),
                 ack.reason.data());
    return 1;
  }
  std::printf("feeding\n");
  std::fflush(stdout);
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(lifetime_s);
  DeviceSampleBatch batch;
  for (std::uint64_t seq = 1; !g_stop && std::chrono::steady_clock::now() < end; ++seq) {
    FilterCommand command;
    command.seq = seq;
    command.mode = FilterMode::kIdle;
    if (options.lockstep) {
      command.ticks_to_advance = 16;
      link.Step(command, &batch, milliseconds(1000));
    } else {
      link.SendCommand(command);
      link.TakeSamples(&batch);
    }
    std::this_thread::sleep_for(milliseconds(16));
  }
  return g_stop ? 0 : 3;
}
