// hsc_lockstep_latency: the lockstep step round trip app -> device -> app on loopback against
// the bare Fast DDS ping-pong of the same message sizes, in the same run (DESIGN §9: p99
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
// loopback). Prints one line per measurement and the ratios.

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "device_process.hpp"
#include "hsc/tests/support/child_process.hpp"
#include "hsc/tests/support/dds_domain.hpp"
#include "latency_stats.hpp"
#include "pingpong.hpp"

namespace hsc::device {
namespace {

using std::chrono::milliseconds;
using WallClock = std::chrono::steady_clock;

double Us(WallClock::time_point a, WallClock::time_point b) {
  return std::chrono::duration<double, std::micro>(b - a).count();
}

int Run(int steps, int block, const std::string& profile) {
  const int bare_domain = hsc::test::UniqueDomainId();
  hsc::test::DomainLease device_domain;

  auto echo = hsc::test::ChildProcess::Start({HSC_DDS_PINGPONG, "--role", "echo", "--domain",
                                              std::to_string(bare_domain), "--profile", profile,
                                              "--samples", "17"});
  auto device = hsc::test::ChildProcess::Start(
      {HSC_NACT3D_DEVICE, "--mode", "lockstep", "--domain", std::to_string(device_domain.id()),
       "--profile", profile, "--participant", "synthetic:skill=0.6,seed=4", "--liveliness-lease-ms",
       "1000", "--command-deadline-ms", "1000", "--lockstep-wall-lease-ms", "10000"});
  if (!echo->WaitForLine("echo ready", milliseconds(15000)) ||
      !device->WaitForLine("ready", milliseconds(15000))) {
    std::fprintf(stderr, "a child did not start:\n%s\n%s\n", echo->Output().c_str(),
                 device->Output().c_str());
    return 1;
  }

  Pong pong;
  Endpoints bare = MakePingPong(profile, bare_domain, true, &pong);
  DdsDeviceLinkOptions options;
  options.domain_id = device_domain.id();
  options.profile = {profile, ""};
  options.timing = {1.0, 1.0};
  options.lockstep = true;
  DdsDeviceLink link(options);
  const auto match_deadline = WallClock::now() + std::chrono::seconds(20);
  while (!Matched(bare) && WallClock::now() < match_deadline) {
    std::this_thread::sleep_for(milliseconds(5));
  }
  DeviceControl enable;
  enable.kind = ControlKind::kEnable;
  if (!Matched(bare) || link.WaitForDevice(milliseconds(15000)) != LinkResult::kOk ||
      link.SendControl(enable, milliseconds(5000)).result != LinkResult::kOk) {
    std::fprintf(stderr, "no bare echo or no device\n");
    return 1;
  }

  std::vector<double> bare_us;
  std::vector<double> step_us;
  bare_us.reserve(static_cast<std::size_t>(steps));
  step_us.reserve(static_cast<std::size_t>(steps));
  std::size_t bare_lost = 0;
  std::size_t step_lost = 0;
  idl::FilterCommand ping;
  ping.ticks_to_advance(17);
  FilterCommand command;
  command.mode = FilterMode::kTrial;
  command.ticks_to_advance = 17;
  DeviceSampleBatch reply;
  std::uint64_t bare_seq = 0;
  std::uint64_t step_seq = 0;
  constexpr int kWarmUp = 200;
  for (int i = 0; i < kWarmUp; ++i) {
    PingOnce(bare, pong, ping, ++bare_seq, milliseconds(1000));
    command.seq = ++step_seq;
    link.Step(command, &reply, milliseconds(1000));
  }
  while (bare_us.size() + bare_lost < static_cast<std::size_t>(steps)) {
    for (int i = 0; i < block && bare_us.size() + bare_lost < static_cast<std::size_t>(steps);
         ++i) {
      const auto start = WallClock::now();
      const bool got = PingOnce(bare, pong, ping, ++bare_seq, milliseconds(1000));
      const auto end = WallClock::now();
      if (got) {
        bare_us.push_back(Us(start, end));
      } else {
        ++bare_lost;
      }
    }
    for (int i = 0; i < block && step_us.size() + step_lost < static_cast<std::size_t>(steps);
         ++i) {
      command.seq = ++step_seq;
      command.task_state.trial_time_s = static_cast<double>(step_seq) / 60.0;
      command.task_state.x << 3.0 - 1e-4 * static_cast<double>(step_seq % 10000), 0.0, 0.0, 0.0;
      const auto start = WallClock::now();
      const LinkResult r = link.Step(command, &reply, milliseconds(1000));
      const auto end = WallClock::now();
      if (r == LinkResult::kOk && reply.count == 17) {
        step_us.push_back(Us(start, end));
      } else {
        ++step_lost;
      }
    }
  }
  const LatencySummary b = Summarize(bare_us);
  const LatencySummary s = Summarize(step_us);
  PrintSummary("bare_pingpong", b, bare_lost);
  PrintSummary("lockstep_step", s, step_lost);
  std::printf("ratio lockstep/bare p50=%.2f p99=%.2f max=%.2f (budget: p99 <= 1.5)\n",
              s.p50_us / b.p50_us, s.p99_us / b.p99_us, s.max_us / b.max_us);
  bare.reader->set_listener(nullptr);
  echo->Stop(milliseconds(3000));
  device->Stop(milliseconds(5000));
  return bare_lost + step_lost == 0 ? 0 : 1;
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
