// Tests of device/device_loop_status.cpp: the samples and the status the loop publishes.
#include "hsc/device/device_loop.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "device_test_rig.hpp"

namespace hsc::device {
namespace {

using test::Rig;

// `accepted` says whether the force moved the model: only in a trial tick the filter accepted.
// Idle holds the arm (the countdown) and says so, as do re-home and a disabled device.
TEST(DeviceLoop, AcceptedIsTrueOnlyForTrialTicksWhoseForceMovedTheModel) {
  Rig rig(test::LockstepConfig());
  rig.ideal.force_n = {5.0, 0.0, 0.0};
  for (const auto& s : rig.Run(20, FilterMode::kIdle)) EXPECT_FALSE(s.accepted) << "disabled";
  rig.Control(ControlKind::kEnable);
  const auto idle = rig.Run(50, FilterMode::kIdle);
  for (const auto& s : idle) {
    EXPECT_FALSE(s.accepted) << "idle holds the arm";
    EXPECT_EQ(s.p_m, idle.front().p_m) << "and the push does not move it";
  }
  for (const auto& s : rig.Run(50, FilterMode::kRehome)) EXPECT_FALSE(s.accepted);
  for (const auto& s : rig.Run(50, FilterMode::kTrial, true)) EXPECT_TRUE(s.accepted);
  for (const auto& s : rig.Run(50, FilterMode::kTrial, false)) EXPECT_FALSE(s.accepted);
}

// The margin a session kept to the watchdog: the longest interval between valid commands while
// enabled, in device time (here lockstep ticks of 1 ms), not counting the time disabled.
TEST(DeviceLoop, TheLongestGapBetweenCommandsWhileEnabledIsReported) {
  Rig rig(test::LockstepConfig());
  rig.Command(16);
  rig.Command(70);  // disabled: not counted
  EXPECT_EQ(rig.loop->command_gap_max_s(), 0.0);
  rig.Control(ControlKind::kEnable);
  rig.Command(16);
  rig.Command(40);
  rig.Command(17);
  rig.Command(1);
  EXPECT_NEAR(rig.loop->command_gap_max_s(), 0.040, 1e-9);
}

TEST(DeviceLoop, ZeroSensorReportsItsOffsetAndCompletionInTheStatus) {
  auto config = test::LockstepConfig();
  Rig rig(config);
  rig.ideal.force_n = {3.0, -2.0, 1.0};
  const auto started = rig.Control(ControlKind::kZeroSensor);
  ASSERT_TRUE(started.last_command_ok);
  EXPECT_EQ(started.zero_count, 0u);
  EXPECT_TRUE(started.zeroing());
  EXPECT_EQ(started.zero_ticks_left, static_cast<std::uint32_t>(config.zero_sensor_ticks));
  rig.Run(config.zero_sensor_ticks);
  const DeviceStatus done = rig.loop->Status();
  EXPECT_EQ(done.zero_count, 1u);
  EXPECT_FALSE(done.zeroing());
  EXPECT_EQ(done.zero_ticks_left, 0u);
  EXPECT_NEAR(done.force_offset_n[0], 3.0, 1e-12);
  EXPECT_NEAR(done.force_offset_n[1], -2.0, 1e-12);
  EXPECT_NEAR(done.force_offset_n[2], 1.0, 1e-12);
}

/// A clock that wakes late by a scripted amount.
class LateClock final : public Clock {
 public:
  std::int64_t NowNs() const override { return now_ns_; }
  void SleepUntilNs(std::int64_t deadline_ns) override {
    now_ns_ = std::max(now_ns_, deadline_ns) + lateness_ns;
  }
  std::int64_t lateness_ns = 0;

 private:
  std::int64_t now_ns_ = 0;
};

TEST(DeviceLoop, CountsPeriodErrorsAndOverrunsFromTheClock) {
  auto config = test::LockstepConfig();
  LateClock clock;
  SimulatedClock wall;
  test::IdealArm arm(config.period_s);
  DeviceLoop loop(config, 1, arm, clock, wall);
  clock.lateness_ns = 50'000;  // 50 µs late on every tick
  loop.RunTicks(990);
  clock.lateness_ns = 3'000'000;  // then ten 3 ms stalls
  loop.RunTicks(10);
  loop.Service();
  EXPECT_EQ(loop.period_stats().count(), 1000u);
  EXPECT_NEAR(loop.period_stats().Quantile(0.5), 50e-6, PeriodStats::kBinWidthS);
  EXPECT_GE(loop.period_stats().max_s(), 3e-3);
  EXPECT_EQ(loop.counters().overruns, 10u);
  DeviceSampleBatch batch;
  std::uint32_t with_overrun_bit = 0;
  while (loop.CollectSamples(&batch) > 0) {
    for (std::uint32_t i = 0; i < batch.count; ++i) {
      with_overrun_bit += (batch.samples[i].faults & kFaultOverrun) != 0 ? 1u : 0u;
    }
  }
  EXPECT_EQ(with_overrun_bit, 10u);
}

}  // namespace
}  // namespace hsc::device
