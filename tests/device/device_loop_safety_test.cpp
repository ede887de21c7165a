// Tests of device/device_loop_safety.cpp: e-stop, the watchdog and the lockstep lease.
#include "hsc/device/device_loop.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <string>

#include "device_test_rig.hpp"

namespace hsc::device {
namespace {

using test::Rig;

// The loop's clock on a host that stalls: each wake-up comes `stall_ns` after its deadline (a
// frozen virtual machine, a higher-priority task), once or at every wake-up.
class StallingClock final : public Clock {
 public:
  std::int64_t NowNs() const override { return now_ns_; }
  void SleepUntilNs(std::int64_t deadline_ns) override {
    now_ns_ = std::max(now_ns_, deadline_ns) + stall_ns;
    if (!stall_every_wake) stall_ns = 0;
  }
  std::int64_t stall_ns = 0;
  bool stall_every_wake = false;

 private:
  std::int64_t now_ns_ = 0;
};

// A real-time loop on a StallingClock, run a given number of ticks at a time.
struct StallRig {
  StallRig() : ideal(config().period_s), loop(config(), 7, ideal, clock, wall) {}
  static DeviceConfig config() {
    DeviceConfig c;
    c.clock_mode = ClockMode::kRealTime;
    return c;  // 100 ms lease, 1 ms ticks
  }
  void Enable() {
    DeviceControl control;
    control.command_id = 1;
    control.kind = ControlKind::kEnable;
    loop.PostControl(control);
  }
  void Command() {
    FilterCommand command;
    command.seq = ++seq;
    command.mode = FilterMode::kTrial;
    loop.PostFilterCommand(command);
  }
  void Run(std::int64_t ticks) { loop.RunFreeRunning(never, ticks); }

  StallingClock clock;
  SimulatedClock wall;
  test::IdealArm ideal;
  DeviceLoop loop;
  std::atomic<bool> never{false};
  std::uint64_t seq = 0;
};

TEST(DeviceLoop, EStopStopsTheArmWithinOneTick) {
  Rig rig(test::LockstepConfig());
  rig.Control(ControlKind::kEnable);
  rig.ideal.force_n = {20.0, 0.0, 0.0};
  rig.Run(300);
  ASSERT_GT(std::abs(rig.ideal.commands.back()[0]), 0.1);
  const auto status = rig.Control(ControlKind::kEStop);
  EXPECT_EQ(status.mode, DeviceMode::kSafeHold);
  EXPECT_NE(status.latched_faults & kFaultEStop, 0u);
  const auto next = rig.Run(1);
  ASSERT_EQ(next.size(), 1u);
  EXPECT_EQ(next[0].v_mps, 0.0);
  EXPECT_EQ(rig.ideal.commands.back(), (Vec3{0.0, 0.0, 0.0}));
  EXPECT_NE(next[0].faults & kFaultEStop, 0u);
}

TEST(DeviceLoop, EStopInRealTimeActsOnTheNextTick) {
  auto config = test::LockstepConfig();
  config.clock_mode = ClockMode::kRealTime;
  Rig rig(config);
  rig.Post(ControlKind::kEnable);
  rig.ideal.force_n = {20.0, 0.0, 0.0};
  for (std::uint64_t seq = 1; seq <= 20; ++seq) {
    FilterCommand command;
    command.seq = seq;
    command.mode = FilterMode::kTrial;
    rig.loop->PostFilterCommand(command);
    rig.loop->RunTicks(16);
  }
  ASSERT_GT(rig.ideal.commands.back()[0], 0.1);
  DeviceControl stop;
  stop.command_id = 2;
  stop.kind = ControlKind::kEStop;
  rig.loop->PostControl(stop);
  rig.loop->RunTicks(1);
  EXPECT_EQ(rig.ideal.commands.back(), (Vec3{0.0, 0.0, 0.0}));
  EXPECT_EQ(rig.loop->Status().mode, DeviceMode::kSafeHold);
  EXPECT_EQ(rig.loop->Status().last_acked_command_id, 2u);
}

TEST(DeviceLoop, WatchdogTripsAtTheLeaseNotBefore) {
  Rig rig(test::LockstepConfig());  // 100 ms lease, 1 ms ticks
  rig.Control(ControlKind::kEnable);
  rig.Command(0);  // feeds at the current device time
  rig.loop->RunTicks(99);
  EXPECT_EQ(rig.loop->Status().mode, DeviceMode::kEnabled);
  rig.loop->RunTicks(1);
  const auto status = rig.loop->Status();
  EXPECT_EQ(status.mode, DeviceMode::kSafeHold);
  EXPECT_NE(status.latched_faults & kFaultWatchdog, 0u);
  EXPECT_NE(std::string(status.fault_reason.data()).find("watchdog"), std::string::npos);
}

TEST(DeviceLoop, WatchdogStaysLatchedUntilResetThenOnlyEnableEnables) {
  Rig rig(test::LockstepConfig());
  rig.Control(ControlKind::kEnable);
  rig.Command(0);
  rig.loop->RunTicks(150);
  ASSERT_EQ(rig.loop->Status().mode, DeviceMode::kSafeHold);
  // Commands resume: still latched, forces ignored.
  rig.ideal.force_n = {30.0, 0.0, 0.0};
  for (const auto& s : rig.Run(200)) {
    EXPECT_EQ(s.mode, DeviceMode::kSafeHold);
    EXPECT_NE(s.faults & kFaultWatchdog, 0u);
    EXPECT_FALSE(s.accepted);
  }
  const auto refused = rig.Control(ControlKind::kEnable);
  EXPECT_FALSE(refused.last_command_ok);
  EXPECT_EQ(refused.mode, DeviceMode::kSafeHold);
  const auto reset = rig.Control(ControlKind::kReset);
  EXPECT_TRUE(reset.last_command_ok);
  EXPECT_EQ(reset.mode, DeviceMode::kDisabled);
  EXPECT_EQ(reset.latched_faults, 0u);
  EXPECT_EQ(rig.Control(ControlKind::kEnable).mode, DeviceMode::kEnabled);
}

TEST(DeviceLoop, IdleAndRehomeCommandsKeepTheWatchdogFed) {
  Rig rig(test::LockstepConfig());
  rig.Control(ControlKind::kEnable);
  rig.Run(2000, FilterMode::kIdle);
  rig.Run(2000, FilterMode::kRehome);
  rig.Run(2000, FilterMode::kTrial, false);
  EXPECT_EQ(rig.loop->Status().mode, DeviceMode::kEnabled);
  EXPECT_EQ(rig.loop->Status().latched_faults, 0u);
}

TEST(DeviceLoop, LockstepWallClockLeaseCatchesADeadApp) {
  Rig rig(test::LockstepConfig());  // 2 s wall-clock lease
  rig.Control(ControlKind::kEnable);
  rig.Command(16);
  rig.wall.AdvanceNs(SecondsToNs(1.999));
  rig.loop->Service();
  EXPECT_EQ(rig.loop->Status().mode, DeviceMode::kEnabled);
  rig.wall.AdvanceNs(SecondsToNs(0.001));
  rig.loop->Service();
  const auto status = rig.loop->Status();
  EXPECT_EQ(status.mode, DeviceMode::kSafeHold);
  EXPECT_NE(status.latched_faults & kFaultLockstepDeadline, 0u);
  EXPECT_EQ(status.latched_faults & kFaultWatchdog, 0u);
}

TEST(DeviceLoop, RealTimeWatchdogRunsOnTheLoopClock) {
  auto config = test::LockstepConfig();
  config.clock_mode = ClockMode::kRealTime;
  config.watchdog_lease_s = 0.05;
  Rig rig(config);
  rig.Post(ControlKind::kEnable);
  rig.loop->RunTicks(1);   // enable fed the lease at the start of this tick (t = 1 ms)
  rig.loop->RunTicks(49);  // t = 50 ms: 49 ms since the feed
  EXPECT_EQ(rig.loop->Status().mode, DeviceMode::kEnabled);
  rig.loop->RunTicks(1);
  EXPECT_EQ(rig.loop->Status().mode, DeviceMode::kSafeHold);
}

TEST(DeviceLoop, RealTimeWatchdogDoesNotCountAStallOfTheLoopsOwnHost) {
  StallRig rig;
  rig.Enable();
  rig.Command();
  rig.Run(10);
  ASSERT_EQ(rig.loop.Status().mode, DeviceMode::kEnabled);
  // The host does not run the loop for 150 ms, longer than the lease: what the station sent
  // meanwhile still waits in the host's queues, so the loop cannot blame the station.
  rig.clock.stall_ns = SecondsToNs(0.150);
  rig.Run(1);
  EXPECT_EQ(rig.loop.Status().mode, DeviceMode::kEnabled) << rig.loop.Status().fault_reason.data();
  EXPECT_EQ(rig.loop.counters().overruns, 1u);
  rig.Command();  // delivered once the host runs again
  rig.Run(50);
  EXPECT_EQ(rig.loop.Status().mode, DeviceMode::kEnabled);
  // The lease itself is unchanged: 100 ticks without a command after the stall hold the arm.
  rig.Command();
  rig.Run(100);
  EXPECT_EQ(rig.loop.Status().mode, DeviceMode::kEnabled);
  rig.Run(1);
  const DeviceStatus status = rig.loop.Status();
  EXPECT_EQ(status.mode, DeviceMode::kSafeHold);
  EXPECT_NE(std::string(status.fault_reason.data()).find("100 ms of device time"),
            std::string::npos)
      << status.fault_reason.data();
}

TEST(DeviceLoop, RealTimeWatchdogHoldsALoopThatKeepsFallingBehindWithinTwoLeases) {
  StallRig rig;
  rig.Enable();
  rig.Command();
  rig.Run(1);  // the command feeds the leases at this tick
  // From now on every wake-up comes 20 ms late: each tick resynchronises, so device time
  // advances 1 ms per 21 ms of the loop's clock, and only the bound can hold the arm.
  rig.clock.stall_every_wake = true;
  rig.clock.stall_ns = SecondsToNs(0.020);
  rig.Run(9);  // 189 ms of the loop's clock, 9 ms of device time
  EXPECT_EQ(rig.loop.Status().mode, DeviceMode::kEnabled);
  rig.Run(1);  // 210 ms
  const DeviceStatus status = rig.loop.Status();
  EXPECT_EQ(status.mode, DeviceMode::kSafeHold);
  EXPECT_NE(status.latched_faults & kFaultWatchdog, 0u);
  EXPECT_NE(std::string(status.fault_reason.data()).find("200 ms of the loop's clock"),
            std::string::npos)
      << status.fault_reason.data();
}

}  // namespace
}  // namespace hsc::device
