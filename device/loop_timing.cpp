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
/// Each error goes to both `pooled` and `half`.
void BareLoop(SteadyClock& clock, std::int64_t ticks, PeriodStats* pooled, PeriodStats* half) {
  constexpr std::int64_t kPeriodNs = 1'000'000;
  std::int64_t deadline = clock.NowNs() + kPeriodNs;
  for (std::int64_t i = 0; i < ticks; ++i) {
    clock.SleepUntilNs(deadline);
    const double error_s = static_cast<double>(clock.NowNs() - deadline) * 1e-9;
    pooled->Add(error_s);
    half->Add(error_s);
    deadline += kPeriodNs;
    if (clock.NowNs() - deadline > 10 * kPeriodNs) deadline = clock.NowNs() + kPeriodNs;
  }
}

double P99Ratio(const PeriodStats& num, const PeriodStats& den) {
  return std::max(num.Quantile(0.99), PeriodStats::kBinWidthS) /
         std::max(den.Quantile(0.99), PeriodStats::kBinWidthS);
}

}  // namespace

double DeviceToBareP99Ratio(const LoopTimingResult& r) {
  return P99Ratio(r.device, r.bare);
}
double BareHalvesP99Ratio(const LoopTimingResult& r) {
  return P99Ratio(r.bare_second, r.bare_first);
}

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

  // Each cycle runs a bare block, a device block and a second bare block of the same number of
  // ticks, so that the loops sample the same stretches of the machine's load (its stalls come
  // in bursts of tens of milliseconds). The two bare halves against each other give the
  // measurement's own noise: a ratio that two identical loops also miss says nothing of the
  // device loop.
  const auto total_ticks = std::max<std::int64_t>(1, std::llround(options.seconds * 1000.0));
  const auto block_ticks = std::max<std::int64_t>(1, std::llround(options.block_seconds * 1000.0));
  const std::atomic<bool> never_stop{false};
  std::atomic<bool> finished{false};

  // The loop thread: real-time setup, then alternating blocks.
  std::thread loop_thread([&] {
    result.grant = TryRealTimeSetup(options.priority);
    loop.SetRealTimeGrant(result.grant);
    for (std::int64_t done = 0; done < total_ticks; done += block_ticks) {
      const std::int64_t block = std::min(block_ticks, total_ticks - done);
      BareLoop(clock, block, &result.bare, &result.bare_first);
      loop.RunFreeRunning(never_stop, block);
      BareLoop(clock, block, &result.bare, &result.bare_second);
    }
    finished = true;
  });

  // The host: enable, then a command and a frame every 1/60 s (also while the bare loop runs,
  // so that the load is the same and the watchdog stays fed).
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
    ++command.seq;
    command.action =
        (command.seq % 3 != 0) ? core::FilterAction::kAccept : core::FilterAction::kReject;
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
