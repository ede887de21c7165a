#include "hsc/device/loop_timing.hpp"

#include <sys/mman.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <stdexcept>
#include <thread>

#include "hsc/device/clock.hpp"
#include "hsc/device/device_loop.hpp"
#include "hsc/device/participant_spec.hpp"
#include "hsc/device/simulated_arm.hpp"

namespace hsc::device {
namespace {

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

}  // namespace

LoopTimingResult MeasureLoopTiming(const LoopTimingOptions& options) {
  if (!(options.seconds > 0.0) || !(options.block_seconds > 0.0)) {
    throw std::invalid_argument("loop timing: seconds and block seconds: expected > 0");
  }
  DeviceConfig config;
  config.clock_mode = ClockMode::kRealTime;
  // This shared VM stalls for up to ~100 ms now and then (host and loop alike); a generous
  // lease keeps such a stall from latching safe hold for the rest of the measurement.
  config.watchdog_lease_s = 1.0;
  SteadyClock clock;
  SimulatedArm arm(SimulatedArmParams{},
                   MakeParticipant("synthetic:skill=0.6,seed=1", ParticipantContextFor(config)));
  DeviceLoop loop(config, 1, arm, clock, clock, &arm);
  LoopTimingResult result(config.period_s);

  std::atomic<bool> stop_device{false};
  std::atomic<bool> device_running{false};
  std::atomic<bool> finished{false};
  std::atomic<std::int64_t> device_end_ns{0};

  // The loop thread: real-time setup, then alternating blocks.
  std::thread loop_thread([&] {
    result.grant = TryRealTimeSetup(options.priority);
    loop.SetRealTimeGrant(result.grant);
    double done = 0.0;
    while (done < options.seconds - 1e-9) {
      const double block = std::min(options.block_seconds, options.seconds - done);
      BareLoop(clock, block, &result.bare);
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
    while (loop.CollectSamples(&batch) > 0) result.samples_collected += batch.count;
  }
  loop_thread.join();
  while (loop.CollectSamples(&batch) > 0) result.samples_collected += batch.count;
  if (options.unlock_after && result.grant.mlockall_granted) munlockall();

  result.device = loop.period_stats();
  result.status = loop.Status();
  result.commands_dropped = loop.counters().commands_dropped;
  return result;
}

}  // namespace hsc::device
