// hsc_device_loop_timing: the device loop's real-time period error next to a bare
// clock_nanosleep 1 kHz loop, measured in the same run (DESIGN §9: device p99 within 1.2× of
// the bare loop's). Both run on one thread with the same real-time setup, in alternating
// blocks so that load on the machine falls on both alike. The device loop runs as in
// nact3d-device: enabled, a simulated arm with a synthetic participant, and a host thread
// sending a FilterCommand and a TaskState every 1/60 s and collecting the samples.
//
//   hsc_device_loop_timing [--seconds S (30)] [--block-seconds B (1)] [--priority P (80)]

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>

#include "hsc/device/clock.hpp"
#include "hsc/device/device_loop.hpp"
#include "hsc/device/participant_spec.hpp"
#include "hsc/device/period_stats.hpp"
#include "hsc/device/real_time.hpp"
#include "hsc/device/simulated_arm.hpp"

namespace hsc::device {
namespace {

struct Options {
  double seconds = 30.0;
  double block_seconds = 1.0;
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

/// The reference: sleep to each absolute 1 ms deadline and record how late it woke.
void BareLoop(SteadyClock& clock, double seconds, PeriodStats* stats) {
  constexpr std::int64_t kPeriodNs = 1'000'000;
  const auto ticks = static_cast<std::int64_t>(seconds * 1000.0);
  std::int64_t deadline = clock.NowNs() + kPeriodNs;
  for (std::int64_t i = 0; i < ticks; ++i) {
    clock.SleepUntilNs(deadline);
    stats->Add(static_cast<double>(clock.NowNs() - deadline) * 1e-9);
    deadline += kPeriodNs;
    if (clock.NowNs() - deadline > 10 * kPeriodNs) deadline = clock.NowNs() + kPeriodNs;
  }
}

void Print(const char* name, const PeriodStats& stats) {
  std::printf("%-12s ticks %8llu  p50 %8.1f us  p99 %8.1f us  max %9.1f us  overruns %llu\n", name,
              static_cast<unsigned long long>(stats.count()), stats.Quantile(0.5) * 1e6,
              stats.Quantile(0.99) * 1e6, stats.max_s() * 1e6,
              static_cast<unsigned long long>(stats.overruns()));
}

int Run(const Options& options) {
  DeviceConfig config;
  config.clock_mode = ClockMode::kRealTime;
  // This shared VM stalls for up to ~100 ms now and then (host and loop alike); a generous
  // lease keeps such a stall from latching safe hold for the rest of the measurement.
  config.watchdog_lease_s = 1.0;
  SteadyClock clock;
  SimulatedArm arm(SimulatedArmParams{},
                   MakeParticipant("synthetic:skill=0.6,seed=1", ParticipantContextFor(config)));
  DeviceLoop loop(config, 1, arm, clock, clock, &arm);

  std::atomic<bool> stop_device{false};
  std::atomic<bool> device_running{false};
  std::atomic<bool> finished{false};
  std::atomic<std::int64_t> device_end_ns{0};
  PeriodStats bare(config.period_s);
  RealTimeGrant grant;

  // The loop thread: real-time setup, then alternating blocks.
  std::thread loop_thread([&] {
    grant = TryRealTimeSetup(options.priority);
    loop.SetRealTimeGrant(grant);
    double done = 0.0;
    while (done < options.seconds - 1e-9) {
      const double block = std::min(options.block_seconds, options.seconds - done);
      BareLoop(clock, block, &bare);
      stop_device = false;
      device_end_ns = clock.NowNs() + SecondsToNs(block);
      device_running = true;
      loop.RunFreeRunning(stop_device);
      device_running = false;
      done += block;
    }
    finished = true;
  });

  // The host: enable, then a command and a frame every 1/60 s (also while the bare loop runs,
  // so that the load is the same and the watchdog stays fed), and the end of each device block.
  DeviceControl enable;
  enable.command_id = 1;
  enable.kind = ControlKind::kEnable;
  loop.PostControl(enable);
  FilterCommand command;
  command.mode = FilterMode::kTrial;
  core::TaskState shown;
  DeviceSampleBatch batch;
  std::uint64_t samples = 0;
  std::int64_t next = clock.NowNs();
  while (!finished) {
    next += SecondsToNs(1.0 / 60.0);
    clock.SleepUntilNs(next);
    if (device_running && clock.NowNs() >= device_end_ns) stop_device = true;
    ++command.seq;
    command.accept = command.seq % 3 != 0;
    loop.PostFilterCommand(command);
    shown.trial_time_s += 1.0 / 60.0;
    shown.x << 3.0 * std::cos(shown.trial_time_s), 1.0, 0.0, 0.0;
    loop.PostTaskState(shown);
    while (loop.CollectSamples(&batch) > 0) samples += batch.count;
  }
  loop_thread.join();
  while (loop.CollectSamples(&batch) > 0) samples += batch.count;

  const DeviceStatus status = loop.Status();
  std::printf(
      "real-time setup: SCHED_FIFO %s%s%s, mlockall %s%s%s\n",
      grant.sched_fifo_granted ? "granted" : "not granted", grant.sched_fifo_granted ? "" : " (",
      grant.sched_fifo_granted ? "" : (grant.sched_fifo_error + ")").c_str(),
      grant.mlockall_granted ? "granted" : "not granted", grant.mlockall_granted ? "" : " (",
      grant.mlockall_granted ? "" : (grant.mlockall_error + ")").c_str());
  std::printf("run: %.0f s each, alternating blocks of %.1f s\n", options.seconds,
              options.block_seconds);
  Print("bare loop", bare);
  Print("device loop", loop.period_stats());
  const double ratio = loop.period_stats().Quantile(0.99) / bare.Quantile(0.99);
  std::printf("p99 ratio device/bare: %.2f (budget <= 1.20: %s)\n", ratio,
              ratio <= 1.2 ? "within" : "over");
  std::printf(
      "device: mode %d, latched faults 0x%x%s%s, samples collected %llu, dropped %llu, "
      "commands ignored %llu (dropped while the bare loop ran: %llu)\n",
      static_cast<int>(status.mode), status.latched_faults, status.latched_faults != 0 ? " " : "",
      status.fault_reason.data(), static_cast<unsigned long long>(samples),
      static_cast<unsigned long long>(status.samples_dropped),
      static_cast<unsigned long long>(status.commands_ignored),
      static_cast<unsigned long long>(loop.counters().commands_dropped));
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
