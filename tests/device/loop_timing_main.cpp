// hsc_device_loop_timing: the device loop's real-time period error next to a bare
// clock_nanosleep 1 kHz loop, measured in the same run (ARCHITECTURE §9: device p99 within 1.2× of
// the bare loop's), by device/loop_timing (which `hsc check-timing` also runs).
//
//   hsc_device_loop_timing [--seconds S (30)] [--block-seconds B (0.02)] [--priority P (80)]

#include <cstdio>
#include <exception>
#include <stdexcept>
#include <string>

#include "hsc/device/loop_timing.hpp"

namespace hsc::device {
namespace {

struct Options {
  double seconds = 30.0;
  double block_seconds = LoopTimingOptions{}.block_seconds;
  int priority = 80;
};

Options Parse(int argc, char** argv) {
  Options options;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument(arg + ": expected a value after it");
      return argv[++i];
    };
    if (arg == "--seconds") {
      options.seconds = std::stod(value());
    } else if (arg == "--block-seconds") {
      options.block_seconds = std::stod(value());
    } else if (arg == "--priority") {
      options.priority = std::stoi(value());
    } else {
      throw std::invalid_argument("unknown option " + arg +
                                  ": expected --seconds, --block-seconds or --priority");
    }
  }
  if (!(options.seconds > 0.0) || !(options.block_seconds > 0.0)) {
    throw std::invalid_argument("--seconds and --block-seconds: expected > 0");
  }
  return options;
}

void Print(const char* name, const PeriodStats& stats) {
  std::printf("%-12s ticks %8llu  p50 %8.1f us  p99 %8.1f us  max %9.1f us  overruns %llu\n", name,
              static_cast<unsigned long long>(stats.count()), stats.Quantile(0.5) * 1e6,
              stats.Quantile(0.99) * 1e6, stats.max_s() * 1e6,
              static_cast<unsigned long long>(stats.overruns()));
}

int Run(const Options& options) {
  LoopTimingOptions timing;
  timing.seconds = options.seconds;
  timing.block_seconds = options.block_seconds;
  timing.priority = options.priority;
  const LoopTimingResult r = MeasureLoopTiming(timing);
  const RealTimeGrant& grant = r.grant;
  const PeriodStats& bare = r.bare;
  const DeviceStatus& status = r.status;
  std::printf(
      "real-time setup: SCHED_FIFO %s%s%s, mlockall %s%s%s\n",
      grant.sched_fifo_granted ? "granted" : "not granted", grant.sched_fifo_granted ? "" : " (",
      grant.sched_fifo_granted ? "" : (grant.sched_fifo_error + ")").c_str(),
      grant.mlockall_granted ? "granted" : "not granted", grant.mlockall_granted ? "" : " (",
      grant.mlockall_granted ? "" : (grant.mlockall_error + ")").c_str());
  std::printf("run: %.0f s each (bare twice), alternating blocks of %.3f s\n", options.seconds,
              options.block_seconds);
  Print("bare loop", bare);
  Print("  before", r.bare_first);
  Print("  after", r.bare_second);
  Print("device loop", r.device);
  const double ratio = DeviceToBareP99Ratio(r);
  std::printf("p99 ratio device/bare: %.2f (budget <= 1.20: %s)\n", ratio,
              ratio <= 1.2 ? "within" : "over");
  std::printf("p99 ratio bare after/before (the measurement's own noise): %.2f\n",
              BareHalvesP99Ratio(r));
  std::printf(
      "device: mode %d, latched faults 0x%x%s%s, samples collected %llu, dropped %llu, "
      "commands ignored %llu (dropped while the bare loop ran: %llu)\n",
      static_cast<int>(status.mode), status.latched_faults, status.latched_faults != 0 ? " " : "",
      status.fault_reason.data(), static_cast<unsigned long long>(r.samples_collected),
      static_cast<unsigned long long>(status.samples_dropped),
      static_cast<unsigned long long>(status.commands_ignored),
      static_cast<unsigned long long>(r.commands_dropped));
  return 0;
}

}  // namespace
}  // namespace hsc::device

int main(int argc, char** argv) {
  try {
    return hsc::device::Run(hsc::device::Parse(argc, argv));
  } catch (const std::exception& error) {
    std::fprintf(stderr, "hsc_device_loop_timing: %s\n", error.what());
    return 2;
  }
}
