// hsc_lockstep_latency: the lockstep step round trip app -> device -> app on loopback against
// the bare Fast DDS ping-pong of the same message sizes, in the same run (ARCHITECTURE §9: p99
// within 1.5x of bare).
//
//   hsc_lockstep_latency [--steps 10000] [--block 500] [--profile FILE.xml]
//
// Two children run side by side, each in a domain of its own: the bare echo
// (hsc_dds_pingpong --role echo) and a real nact3d-device --mode lockstep with a synthetic
// participant. This process alternates blocks of --block bare round trips (FilterCommand out,
// a 17-sample DeviceSamples batch back, answered from the echo's listener) and --block
// DdsDeviceLink::Step calls of 17 ticks, until each has --steps measured round trips, so
// both see the same load on a shared machine. Default profile: the test profile (UDP on
// loopback). Prints one line per measurement and the ratios. The measurement itself is
// device/dds's MeasureRoundTrips, which `hsc check-timing` also runs.

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <string>

#include "hsc/device/dds/dds_device_link.hpp"
#include "hsc/device/dds/latency_stats.hpp"
#include "hsc/device/dds/round_trip_timing.hpp"
#include "hsc/device/device_command_line.hpp"
#include "hsc/tests/support/child_process.hpp"
#include "hsc/tests/support/dds_domain.hpp"
#include "hsc/tests/support/dds_test_profile.hpp"

namespace hsc::device {
namespace {

using std::chrono::milliseconds;

int Run(int steps, int block, const std::string& profile) {
  const int bare_domain = hsc::test::UniqueDomainId();
  hsc::test::DomainLease device_domain;

  auto echo = hsc::test::ChildProcess::Start({HSC_DDS_PINGPONG, "--role", "echo", "--domain",
                                              std::to_string(bare_domain), "--profile", profile,
                                              "--samples", "17"});
  const hsc::device::DeviceCommandLine line{.domain = device_domain.id(),
                                            .mode = "lockstep",
                                            .participant = "synthetic:skill=0.6,seed=4",
                                            .profile = profile,
                                            .liveliness_lease_ms = 1000,
                                            .command_deadline_ms = 1000,
                                            .lockstep_wall_lease_ms = 10000};
  std::vector<std::string> device_argv = {HSC_NACT3D_DEVICE};
  for (std::string& arg : hsc::device::DeviceArguments(line)) device_argv.push_back(std::move(arg));
  auto device = hsc::test::ChildProcess::Start(device_argv);
  if (!echo->WaitForLine("echo ready", milliseconds(15000)) ||
      !device->WaitForLine("ready", milliseconds(15000))) {
    std::fprintf(stderr, "a child did not start:\n%s\n%s\n", echo->Output().c_str(),
                 device->Output().c_str());
    return 1;
  }

  BarePing bare({profile, ""}, bare_domain);
  DdsDeviceLinkOptions options;
  options.domain_id = device_domain.id();
  options.profile = {profile, ""};
  options.timing = {1.0, 1.0};
  options.lockstep = true;
  DdsDeviceLink link(options);
  DeviceControl enable;
  enable.kind = ControlKind::kEnable;
  if (!bare.WaitForMatch(std::chrono::seconds(20)) ||
      link.WaitForDevice(milliseconds(15000)) != LinkResult::kOk ||
      link.SendControl(enable, milliseconds(5000)).result != LinkResult::kOk) {
    std::fprintf(stderr, "no bare echo or no device\n");
    return 1;
  }

  RoundTripTimingOptions timing;
  timing.round_trips = steps;
  timing.block = block;
  RoundTripTimingResult r = MeasureRoundTrips(bare, link, timing);
  const LatencySummary b = Summarize(r.bare_us);
  const LatencySummary s = Summarize(r.step_us);
  PrintSummary("bare_pingpong", b, r.bare_lost);
  PrintSummary("lockstep_step", s, r.step_lost);
  std::printf("ratio lockstep/bare p50=%.2f p99=%.2f max=%.2f (budget: p99 <= 1.5)\n",
              s.p50_us / b.p50_us, s.p99_us / b.p99_us, s.max_us / b.max_us);
  echo->Stop(milliseconds(3000));
  device->Stop(milliseconds(5000));
  return r.bare_lost + r.step_lost == 0 ? 0 : 1;
}

}  // namespace
}  // namespace hsc::device

int main(int argc, char** argv) {
  int steps = 10000;
  int block = 500;
  std::string profile = hsc::test::TestDdsProfile().xml_file;
  CLI::App app{"Lockstep step round trip against a bare Fast DDS ping-pong, same run"};
  app.add_option("--steps", steps, "measured steps and bare round trips, each")
      ->check(CLI::PositiveNumber);
  app.add_option("--block", block, "round trips per alternating block")->check(CLI::PositiveNumber);
  app.add_option("--profile", profile, "Fast DDS XML profile (default: the test profile)");
  CLI11_PARSE(app, argc, argv);
  try {
    return hsc::device::Run(steps, block, profile);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hsc_lockstep_latency: %s\n", e.what());
    return 1;
  }
}
