#include "hsc/device/device_loop.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#include "device_test_rig.hpp"
#include "hsc/device/participant_spec.hpp"
#include "hsc/device/simulated_arm.hpp"
#include "hsc/device/synthetic_participant.hpp"
#include "hsc/tests/support/allocation_counter.hpp"

namespace hsc::device {
namespace {

using test::Rig;

TEST(DeviceLoop, StartsDisabledAndIgnoresForceUntilEnabled) {
  Rig rig(test::LockstepConfig());
  rig.ideal.force_n = {20.0, 0.0, 0.0};
  EXPECT_EQ(rig.loop->Status().mode, DeviceMode::kDisabled);
  const auto before = rig.Run(50);
  for (const auto& s : before) {
    EXPECT_EQ(s.mode, DeviceMode::kDisabled);
    EXPECT_EQ(s.p_m, 0.0);
    EXPECT_FALSE(s.accepted);
  }
  EXPECT_EQ(rig.Control(ControlKind::kEnable).mode, DeviceMode::kEnabled);
  const auto after = rig.Run(50);
  EXPECT_GT(after.back().p_m, 0.0);
}

TEST(DeviceLoop, ConstantPushWithAcceptanceMovesHandleAndCartTheSameWay) {
  Rig rig(test::LockstepConfig());
  rig.Control(ControlKind::kEnable);
  rig.ideal.force_n = {5.0, 0.0, 0.0};
  const auto samples = rig.Run(300);
  for (std::size_t i = 1; i < samples.size(); ++i) {
    EXPECT_GT(samples[i].p_m, samples[i - 1].p_m) << i;
    EXPECT_GT(samples[i].cart_pos_m, samples[i - 1].cart_pos_m) << i;
    EXPECT_GT(samples[i].cart_acc_mps2, 0.0);
    EXPECT_GT(samples[i].u_user_mps2, 0.0);
    EXPECT_DOUBLE_EQ(samples[i].cart_pos_m, 10.0 * samples[i].p_m);
    EXPECT_DOUBLE_EQ(samples[i].cart_vel_mps, 10.0 * samples[i].v_mps);
  }
}

TEST(DeviceLoop, RejectionHoldsVelocityWhateverTheForce) {
  Rig rig(test::LockstepConfig());
  rig.Control(ControlKind::kEnable);
  rig.ideal.force_n = {5.0, 0.0, 0.0};
  const double v_held = rig.Run(200).back().v_mps;
  ASSERT_GT(v_held, 0.0);
  rig.ideal.force_n = {-30.0, 0.0, 0.0};
  const auto rejected = rig.Run(100, FilterMode::kTrial, /*accept=*/false);
  for (const auto& s : rejected) {
    EXPECT_EQ(s.v_mps, v_held);
    EXPECT_EQ(s.a_mps2, 0.0);
    EXPECT_FALSE(s.accepted);
    EXPECT_LT(s.u_user_mps2, 0.0);  // the push is still measured, only not obeyed
  }
}

// The hybrid filter saturates an accepted input at ±u_sat; the device does the same to the cart's
// acceleration, whatever the push (ARCHITECTURE §4).
TEST(DeviceLoop, AnAcceptedPushBeyondUSatAcceleratesTheCartAtUSat) {
  const auto config = test::LockstepConfig();
  Rig rig(config);
  rig.Control(ControlKind::kEnable);
  rig.ideal.force_n = {40.0, 0.0, 0.0};
  const auto pushed = rig.Run(30);
  for (std::size_t i = 1; i < pushed.size(); ++i) {
    EXPECT_NEAR(pushed[i].cart_acc_mps2, config.task.u_sat_mps2, 1e-6) << i;
    EXPECT_TRUE(pushed[i].accepted);
  }
  rig.ideal.force_n = {0.2, 0.0, 0.0};  // a gentle push is obeyed as it is
  const auto gentle = rig.Run(400);
  EXPECT_LT(std::abs(gentle.back().cart_acc_mps2), config.task.u_sat_mps2);
  EXPECT_GT(std::abs(gentle.back().cart_acc_mps2), 0.0);
}

// Replace (the paper's MIG variant): the force is ignored and the cart accelerates at u_applied.
TEST(DeviceLoop, ReplaceAcceleratesTheCartAtTheAppliedInput) {
  Rig rig(test::LockstepConfig());
  rig.Control(ControlKind::kEnable);
  rig.ideal.force_n = {-30.0, 0.0, 0.0};
  FilterCommand command;
  command.seq = ++rig.seq;
  command.mode = FilterMode::kTrial;
  command.action = core::FilterAction::kReplace;
  command.u_applied_mps2 = 6.0;
  command.ticks_to_advance = 17;
  DeviceSampleBatch reply;
  rig.loop->Lockstep(command, &reply);
  ASSERT_EQ(reply.count, 17u);
  for (std::uint32_t i = 0; i < reply.count; ++i) {
    EXPECT_NEAR(reply.samples[i].cart_acc_mps2, 6.0, 1e-9) << i;
    EXPECT_FALSE(reply.samples[i].accepted);
  }
  EXPECT_NEAR(reply.samples[16].cart_vel_mps, 6.0 * 17 * 1e-3, 1e-9);
}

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

TEST(DeviceLoop, AdmittanceFollowsTheClosedFormStepResponse) {
  auto config = test::LockstepConfig();
  config.damping_nspm = 4.0;
  Rig rig(config);
  rig.Control(ControlKind::kEnable);
  const double f = 3.0;
  rig.ideal.force_n = {f, 0.0, 0.0};
  const auto samples = rig.Run(800);
  const double m = config.arm_mass_kg + config.inertia_kg;
  const double d = config.damping_nspm;
  for (const auto& s : samples) {
    const double t = s.time_s;
    const double v = f / d * (1.0 - std::exp(-d * t / m));
    const double p = f / d * t - f * m / (d * d) * (1.0 - std::exp(-d * t / m));
    EXPECT_NEAR(s.v_mps, v, 1e-12);
    EXPECT_NEAR(s.p_m, p, 1e-12);
  }
}

TEST(DeviceLoop, UserAccelerationIsScaledNetForceOverMassAndSaturates) {
  auto config = test::LockstepConfig();
  Rig rig(config);
  rig.Control(ControlKind::kEnable);
  const double m = config.arm_mass_kg + config.inertia_kg;
  rig.ideal.force_n = {4.0, 0.0, 0.0};
  const auto samples = rig.Run(100);
  for (std::size_t i = 1; i < samples.size(); ++i) {
    const double expected = config.k_cart * (4.0 - config.damping_nspm * samples[i - 1].v_mps) / m;
    EXPECT_NEAR(samples[i].u_user_mps2, expected, 1e-12);
  }
  rig.ideal.force_n = {59.0, 0.0, 0.0};  // k_cart · 59 / 5 ≈ 118 m/s² ≫ u_sat
  EXPECT_EQ(rig.Run(1).back().u_user_mps2, config.task.u_sat_mps2);
  rig.ideal.force_n = {-59.0, 0.0, 0.0};
  EXPECT_EQ(rig.Run(1).back().u_user_mps2, -config.task.u_sat_mps2);
}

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

TEST(DeviceLoop, ZeroHeapAllocationsPerTickAfterWarmUp) {
  auto config = test::LockstepConfig();
  SimulatedArmParams arm_params;
  SimulatedArm arm(arm_params,
                   std::make_unique<SyntheticParticipant>(ParticipantContextFor(config), 0.5, 7));
  Rig rig(config, &arm, &arm);
  rig.Control(ControlKind::kEnable);
  rig.Run(200);
  DeviceSampleBatch reply;
  FilterCommand command;
  command.mode = FilterMode::kTrial;
  command.ticks_to_advance = 17;
  hsc::test::ScopedAllocationCounter counter;
  for (int i = 0; i < 200; ++i) {
    command.seq = ++rig.seq;
    command.action = ((i % 3) != 0) ? core::FilterAction::kAccept : core::FilterAction::kReject;
    command.mode = i < 150 ? FilterMode::kTrial : FilterMode::kRehome;
    command.task_state.x(0) = 3.0 - 0.01 * i;
    rig.loop->Lockstep(command, &reply);
    rig.loop->Service();
    (void)rig.loop->Status();
  }
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_EQ(rig.loop->tick(), 200 + 200 * 17);
}

TEST(DeviceLoop, ZeroHeapAllocationsOnTheRealTimePath) {
  auto config = test::LockstepConfig();
  config.clock_mode = ClockMode::kRealTime;
  SimulatedArmParams arm_params;
  SimulatedArm arm(arm_params,
                   std::make_unique<SyntheticParticipant>(ParticipantContextFor(config), 0.5, 7));
  Rig rig(config, &arm, &arm);
  rig.Post(ControlKind::kEnable);
  rig.loop->RunTicks(100);
  DeviceSampleBatch batch;
  FilterCommand command;
  command.mode = FilterMode::kTrial;
  core::TaskState shown;
  hsc::test::ScopedAllocationCounter counter;
  for (int i = 0; i < 300; ++i) {
    command.seq = static_cast<std::uint64_t>(i + 1);
    rig.loop->PostFilterCommand(command);
    shown.x(0) = 3.0 - 0.01 * i;
    rig.loop->PostTaskState(shown);
    rig.loop->RunTicks(16);
    rig.loop->CollectSamples(&batch);
    (void)rig.loop->Status();
  }
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_EQ(rig.loop->Status().mode, DeviceMode::kEnabled);
}

// --- watchdog ---------------------------------------------------------------------------------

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

TEST(DeviceLoop, SafeHoldRampsTheVelocityToZeroAndIgnoresForce) {
  auto config = test::LockstepConfig();
  Rig rig(config);
  rig.Control(ControlKind::kEnable);
  rig.ideal.force_n = {40.0, 0.0, 0.0};
  const double v0 = rig.Run(200).back().v_mps;
  ASSERT_GT(v0, 0.3);
  rig.Command(0);
  rig.loop->RunTicks(100);  // watchdog trips on the last of these
  ASSERT_EQ(rig.loop->Status().mode, DeviceMode::kSafeHold);
  DeviceSampleBatch batch;
  double previous = 0.0;
  while (rig.loop->CollectSamples(&batch) > 0) previous = batch.samples[batch.count - 1].v_mps;
  ASSERT_GT(previous, 0.3);
  const auto hold = rig.Run(800);
  for (const auto& s : hold) {
    EXPECT_LE(s.v_mps, previous + 1e-15);
    EXPECT_GE(previous - s.v_mps, -1e-15);
    EXPECT_LE(previous - s.v_mps, config.hold_decel_mps2 * config.period_s + 1e-12);
    previous = s.v_mps;
  }
  EXPECT_EQ(hold.back().v_mps, 0.0);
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

// --- commands and controls -------------------------------------------------------------------

TEST(DeviceLoop, StaleDuplicateAndOutOfOrderCommandsAreIgnoredAndCounted) {
  Rig rig(test::LockstepConfig());
  rig.Control(ControlKind::kEnable);
  FilterCommand command;
  command.mode = FilterMode::kTrial;
  command.ticks_to_advance = 5;
  DeviceSampleBatch reply;
  command.seq = 10;
  EXPECT_TRUE(rig.loop->Lockstep(command, &reply).applied);
  EXPECT_EQ(reply.count, 5u);
  for (const std::uint64_t seq : {10u, 9u, 3u, 0u}) {  // duplicate, out of order, stale, zero
    command.seq = seq;
    const auto result = rig.loop->Lockstep(command, &reply);
    EXPECT_FALSE(result.applied) << seq;
    EXPECT_EQ(result.ticks_run, 0u);
    EXPECT_EQ(reply.count, 0u);
  }
  command.seq = 11;
  command.ticks_to_advance = kMaxSamplesPerBatch + 1;  // more than one reply can carry
  EXPECT_FALSE(rig.loop->Lockstep(command, &reply).applied);
  command.ticks_to_advance = 3;
  EXPECT_TRUE(rig.loop->Lockstep(command, &reply).applied);
  EXPECT_EQ(reply.seq, 11u);
  EXPECT_EQ(rig.loop->Status().commands_ignored, 5u);
  EXPECT_EQ(rig.loop->tick(), 8);
}

TEST(DeviceLoop, AnEnableAfterADisableStartsANewCommandSequence) {
  Rig rig(test::LockstepConfig());
  rig.Control(ControlKind::kEnable);
  FilterCommand command;
  command.ticks_to_advance = 2;
  DeviceSampleBatch reply;
  command.seq = 500;
  EXPECT_TRUE(rig.loop->Lockstep(command, &reply).applied);
  // The next session's app counts from 1 again: ignored while the old enable period lasts …
  command.seq = 1;
  EXPECT_FALSE(rig.loop->Lockstep(command, &reply).applied);
  // … and obeyed after a disable and a fresh enable.
  rig.Control(ControlKind::kDisable);
  rig.Control(ControlKind::kEnable);
  EXPECT_TRUE(rig.loop->Lockstep(command, &reply).applied);
  EXPECT_EQ(reply.seq, 1u);
  // An enable while enabled keeps the sequence: a stale command stays stale.
  rig.Control(ControlKind::kEnable);
  EXPECT_FALSE(rig.loop->Lockstep(command, &reply).applied);
}

TEST(DeviceLoop, ADisableAloneRestartsTheSequenceSoADisabledDeviceCanBeSteppedFromOne) {
  Rig rig(test::LockstepConfig());
  rig.Control(ControlKind::kEnable);
  FilterCommand command;
  command.ticks_to_advance = 2;
  DeviceSampleBatch reply;
  command.seq = 500;
  EXPECT_TRUE(rig.loop->Lockstep(command, &reply).applied);
  rig.Control(ControlKind::kDisable);
  // The next session steps the disabled device (e.g. while zeroing the sensor) from 1.
  command.seq = 1;
  command.mode = FilterMode::kIdle;
  const LockstepResult result = rig.loop->Lockstep(command, &reply);
  EXPECT_TRUE(result.applied);
  EXPECT_EQ(result.ticks_run, 2u);
  EXPECT_EQ(reply.samples[0].mode, DeviceMode::kDisabled);
}

TEST(DeviceLoop, RealTimeStaleCommandsDoNotChangeTheAcceptance) {
  auto config = test::LockstepConfig();
  config.clock_mode = ClockMode::kRealTime;
  Rig rig(config);
  rig.Post(ControlKind::kEnable);
  FilterCommand command;
  command.mode = FilterMode::kTrial;
  command.seq = 5;
  command.action = core::FilterAction::kReject;
  rig.loop->PostFilterCommand(command);
  command.seq = 4;  // late duplicate of an older decision
  command.action = core::FilterAction::kAccept;
  rig.loop->PostFilterCommand(command);
  rig.loop->RunTicks(3);
  DeviceSampleBatch batch;
  ASSERT_EQ(rig.loop->CollectSamples(&batch), 3u);
  EXPECT_EQ(batch.seq, 5u);
  EXPECT_FALSE(batch.samples[2].accepted);
  EXPECT_EQ(rig.loop->Status().commands_ignored, 1u);
}

TEST(DeviceLoop, UnknownControlIsRefusedWithAReasonAndAcknowledgedById) {
  Rig rig(test::LockstepConfig());
  DeviceControl control;
  control.command_id = 77;
  control.kind = static_cast<ControlKind>(42);
  rig.loop->PostControl(control);
  rig.loop->Service();
  const auto status = rig.loop->Status();
  EXPECT_EQ(status.last_acked_command_id, 77u);
  EXPECT_FALSE(status.last_command_ok);
  EXPECT_NE(std::string(status.last_command_reason.data()).find("42"), std::string::npos);
  EXPECT_EQ(status.mode, DeviceMode::kDisabled);
}

TEST(DeviceLoop, InvalidSettingsAreRefusedWithAReason) {
  Rig rig(test::LockstepConfig());
  DeviceControl inertia;
  inertia.kind = ControlKind::kSetInertia;
  for (const double kg : {-1.0, std::nan(""), 1e6}) {
    inertia.inertia_kg = kg;
    const auto status = rig.Control(inertia);
    EXPECT_FALSE(status.last_command_ok) << kg;
    EXPECT_NE(std::string(status.last_command_reason.data()).find("inertia"), std::string::npos);
  }
  DeviceControl limits;
  limits.kind = ControlKind::kSetLimits;
  limits.limits.x_max_m = 0.9;  // beyond the 0.6 m reach about the shoulder
  auto status = rig.Control(limits);
  EXPECT_FALSE(status.last_command_ok);
  EXPECT_NE(std::string(status.last_command_reason.data()).find("hardware"), std::string::npos);
  limits.limits = WorkspaceLimits{};
  limits.limits.max_force_n = 5000.0;  // more than the device can push
  EXPECT_FALSE(rig.Control(limits).last_command_ok);
  limits.limits = WorkspaceLimits{};
  limits.limits.x_min_m = 0.2;  // does not contain the start
  EXPECT_FALSE(rig.Control(limits).last_command_ok);
  limits.limits = WorkspaceLimits{};
  limits.limits.x_min_m = -0.3;
  limits.limits.x_max_m = 0.3;
  EXPECT_TRUE(rig.Control(limits).last_command_ok);
  inertia.inertia_kg = 8.0;
  EXPECT_TRUE(rig.Control(inertia).last_command_ok);
  rig.Control(ControlKind::kEnable);
  inertia.inertia_kg = 1.0;
  EXPECT_FALSE(rig.Control(inertia).last_command_ok);  // not while enabled
}

TEST(DeviceLoop, SetInertiaChangesTheAdmittanceMass) {
  Rig rig(test::LockstepConfig());
  DeviceControl inertia;
  inertia.kind = ControlKind::kSetInertia;
  inertia.inertia_kg = 18.0;  // M = 20 kg
  ASSERT_TRUE(rig.Control(inertia).last_command_ok);
  rig.Control(ControlKind::kEnable);
  rig.ideal.force_n = {10.0, 0.0, 0.0};
  const auto s = rig.Run(1).back();
  EXPECT_NEAR(s.u_user_mps2, 10.0 * 10.0 / 20.0, 1e-12);
}

TEST(DeviceLoop, ParticipantModelsAreRefusedOnRealHardware) {
  Rig rig(test::LockstepConfig());  // no ParticipantPort
  DeviceControl control;
  control.kind = ControlKind::kSetParticipantModel;
  std::snprintf(control.participant_spec.data(), control.participant_spec.size(), "none");
  const auto status = rig.Control(control);
  EXPECT_FALSE(status.last_command_ok);
  EXPECT_NE(std::string(status.last_command_reason.data()).find("simulated"), std::string::npos);
}

TEST(DeviceLoop, SetParticipantModelReplacesTheModelOrRefusesABadSpec) {
  auto config = test::LockstepConfig();
  SimulatedArmParams arm_params;
  arm_params.force_noise_n = 0.0;
  SimulatedArm arm(arm_params);
  Rig rig(config, &arm, &arm);
  DeviceControl control;
  control.kind = ControlKind::kSetParticipantModel;
  std::snprintf(control.participant_spec.data(), control.participant_spec.size(),
                "synthetic:skill=2");
  auto status = rig.Control(control);
  EXPECT_FALSE(status.last_command_ok);
  EXPECT_NE(std::string(status.last_command_reason.data()).find("skill=2"), std::string::npos);
  std::snprintf(control.participant_spec.data(), control.participant_spec.size(),
                "synthetic:skill=0.8,seed=4");
  EXPECT_TRUE(rig.Control(control).last_command_ok);
  rig.Control(ControlKind::kEnable);
  FilterCommand command;
  command.mode = FilterMode::kTrial;
  command.ticks_to_advance = 16;
  command.task_state.x << 3.0, 1.0, 0.0, 0.0;  // swinging, far from upright
  DeviceSampleBatch reply;
  double max_force = 0.0;
  for (int i = 0; i < 40; ++i) {
    command.seq = ++rig.seq;
    rig.loop->Lockstep(command, &reply);
    for (std::uint32_t k = 0; k < reply.count; ++k) {
      max_force = std::max(max_force, std::abs(reply.samples[k].force_n[0]));
    }
  }
  EXPECT_GT(max_force, 1.0);  // somebody is pushing now
  control.command_id = 0;
  EXPECT_FALSE(rig.Control(control).last_command_ok);  // not while enabled
}

// --- sensors ---------------------------------------------------------------------------------

TEST(DeviceLoop, InvalidForceSamplesAreIgnoredCountedAndReported) {
  Rig rig(test::LockstepConfig());
  rig.Control(ControlKind::kEnable);
  const double bad[] = {std::nan(""), HUGE_VAL, -HUGE_VAL, 6000.0, -1e9};
  int count = 0;
  for (const double value : bad) {
    for (int axis = 0; axis < 3; ++axis) {
      rig.ideal.force_n = {0.0, 0.0, 0.0};
      rig.ideal.force_n[static_cast<std::size_t>(axis)] = value;
      const auto s = rig.Run(1).back();
      ++count;
      EXPECT_NE(s.faults & kFaultSensor, 0u);
      EXPECT_EQ(s.force_n, (Vec3{0.0, 0.0, 0.0}));
      EXPECT_EQ(s.v_mps, 0.0);
      EXPECT_EQ(s.p_m, 0.0);
    }
  }
  const auto status = rig.loop->Status();
  EXPECT_EQ(status.sensor_faults, static_cast<std::uint64_t>(count));
  EXPECT_EQ(status.mode, DeviceMode::kEnabled);  // momentary, not latched
  rig.ideal.force_n = {1.0, 0.0, 0.0};
  EXPECT_EQ(rig.Run(1).back().faults & kFaultSensor, 0u);
}

TEST(DeviceLoop, ZeroSensorRemovesAConstantOffset) {
  auto config = test::LockstepConfig();
  Rig rig(config);
  rig.ideal.force_n = {3.0, -2.0, 1.0};  // nobody pushes, the sensor reads an offset
  ASSERT_TRUE(rig.Control(ControlKind::kZeroSensor).last_command_ok);
  rig.Run(config.zero_sensor_ticks);
  rig.Control(ControlKind::kEnable);
  const auto s = rig.Run(50).back();
  for (const double f : s.force_n) EXPECT_NEAR(f, 0.0, 1e-12);
  EXPECT_NEAR(s.p_m, 0.0, 1e-12);
}

TEST(DeviceLoop, ZeroSensorReportsItsOffsetAndCompletionInTheStatus) {
  auto config = test::LockstepConfig();
  Rig rig(config);
  rig.ideal.force_n = {3.0, -2.0, 1.0};
  const auto started = rig.Control(ControlKind::kZeroSensor);
  ASSERT_TRUE(started.last_command_ok);
  EXPECT_EQ(started.zero_count, 0u);
  EXPECT_TRUE(started.zeroing);
  rig.Run(config.zero_sensor_ticks);
  const DeviceStatus done = rig.loop->Status();
  EXPECT_EQ(done.zero_count, 1u);
  EXPECT_FALSE(done.zeroing);
  EXPECT_NEAR(done.force_offset_n[0], 3.0, 1e-12);
  EXPECT_NEAR(done.force_offset_n[1], -2.0, 1e-12);
  EXPECT_NEAR(done.force_offset_n[2], 1.0, 1e-12);
}

TEST(DeviceLoop, SetArmMassChangesTheAdmittanceMassOrIsRefusedWithTheRange) {
  Rig rig(test::LockstepConfig());
  DeviceControl mass;
  mass.kind = ControlKind::kSetArmMass;
  for (const double kg : {-1.0, 0.0, 0.01, std::nan(""), 25.0}) {
    mass.arm_mass_kg = kg;
    const auto status = rig.Control(mass);
    EXPECT_FALSE(status.last_command_ok) << kg;
    const std::string reason = status.last_command_reason.data();
    EXPECT_NE(reason.find("arm_mass_kg"), std::string::npos) << reason;
    EXPECT_NE(reason.find("expected in ("), std::string::npos) << reason;
    EXPECT_DOUBLE_EQ(status.arm_mass_kg, 2.0) << "a refused mass changes nothing";
  }
  mass.arm_mass_kg = 4.0;
  const auto set = rig.Control(mass);
  ASSERT_TRUE(set.last_command_ok) << set.last_command_reason.data();
  EXPECT_DOUBLE_EQ(set.arm_mass_kg, 4.0);
  EXPECT_DOUBLE_EQ(set.inertia_kg, 3.0);
  rig.Control(ControlKind::kEnable);
  rig.ideal.force_n = {10.0, 0.0, 0.0};
  EXPECT_NEAR(rig.Run(1).back().u_user_mps2, 10.0 * 10.0 / (4.0 + 3.0), 1e-12);
  mass.arm_mass_kg = 3.0;
  EXPECT_FALSE(rig.Control(mass).last_command_ok);  // not while enabled
}

TEST(DeviceLoop, SetShoulderMovesTheWorkspaceOrIsRefusedWhenTheLimitsFallOutside) {
  Rig rig(test::LockstepConfig());
  DeviceControl shoulder;
  shoulder.kind = ControlKind::kSetShoulder;
  shoulder.shoulder_m = {0.0, 0.1, 0.0};  // in front of the start: start behind the shoulder
  auto status = rig.Control(shoulder);
  EXPECT_FALSE(status.last_command_ok);
  EXPECT_NE(std::string(status.last_command_reason.data()).find("of the start position"),
            std::string::npos)
      << status.last_command_reason.data();
  shoulder.shoulder_m = {0.0, -0.5, 0.0};  // the default ±0.5 m limits reach beyond 0.6 m
  status = rig.Control(shoulder);
  EXPECT_FALSE(status.last_command_ok);
  EXPECT_NE(std::string(status.last_command_reason.data()).find("leave its workspace: expected x"),
            std::string::npos)
      << status.last_command_reason.data();
  shoulder.shoulder_m = {0.0, -0.2, std::nan("")};
  EXPECT_FALSE(rig.Control(shoulder).last_command_ok);
  EXPECT_DOUBLE_EQ(rig.loop->Status().shoulder_m[1], -0.3) << "refusals change nothing";
  shoulder.shoulder_m = {0.02, -0.25, 0.02};
  status = rig.Control(shoulder);
  ASSERT_TRUE(status.last_command_ok) << status.last_command_reason.data();
  EXPECT_EQ(status.shoulder_m, shoulder.shoulder_m);
  // Limits are now checked against the new shoulder: x = -0.56 lies 0.63 m from it.
  DeviceControl limits;
  limits.kind = ControlKind::kSetLimits;
  limits.limits.x_min_m = -0.56;
  limits.limits.x_max_m = 0.3;
  EXPECT_FALSE(rig.Control(limits).last_command_ok);
  limits.limits.x_min_m = -0.4;
  status = rig.Control(limits);
  ASSERT_TRUE(status.last_command_ok) << status.last_command_reason.data();
  EXPECT_DOUBLE_EQ(status.limits.x_min_m, -0.4);
  EXPECT_DOUBLE_EQ(status.limits.x_max_m, 0.3);
}

TEST(DeviceLoop, ForceMagnitudeIsClampedToTheLimit) {
  auto config = test::LockstepConfig();
  Rig rig(config);
  rig.Control(ControlKind::kEnable);
  rig.ideal.force_n = {3000.0, 0.0, 4000.0};  // 5 kN: a sensor-valid but huge push
  const auto s = rig.Run(1).back();
  EXPECT_NE(s.faults & kFaultForceClamp, 0u);
  const double norm = std::hypot(s.force_n[0], s.force_n[1], s.force_n[2]);
  EXPECT_NEAR(norm, config.limits.max_force_n, 1e-9);
  EXPECT_NEAR(s.force_n[0] / s.force_n[2], 0.75, 1e-12);  // direction kept
}

TEST(DeviceLoop, TheForceIsUsedAtTheFloat32PrecisionItIsStoredWithNeverRoundedUp) {
  Rig rig(test::LockstepConfig());
  rig.Control(ControlKind::kEnable);
  const Vec3 pushed{0.1, -1.0 / 3.0, 2.0 / 7.0};
  rig.ideal.force_n = pushed;
  const auto s = rig.Run(1).back();
  for (int i = 0; i < 3; ++i) {
    const double used = s.force_n[static_cast<std::size_t>(i)];
    const double pushed_i = pushed[static_cast<std::size_t>(i)];
    EXPECT_EQ(static_cast<double>(static_cast<float>(used)), used) << "float32-exact, axis " << i;
    EXPECT_LE(std::abs(used), std::abs(pushed_i)) << "toward zero, axis " << i;
    EXPECT_NEAR(used, pushed_i, std::abs(pushed_i) * 1.2e-7) << "one float32 step, axis " << i;
  }
}

// --- limits against a participant pushing as hard as it can --------------------------------

/// Pushes with a fixed force, whatever it sees.
class ConstantPush final : public Participant {
 public:
  explicit ConstantPush(const Vec3& force_n) : force_n_(force_n) {}
  void ObserveTaskState(const core::TaskState&) override {}
  Vec3 HandleForce(const HandleState&) override { return force_n_; }

 private:
  Vec3 force_n_;
};

/// Notes the device time of each trial start it hears of.
class TrialStartRecorder final : public Participant {
 public:
  void ObserveTaskState(const core::TaskState&) override {}
  Vec3 HandleForce(const HandleState& handle) override {
    if (start_pending_) starts_s.push_back(handle.time_s);
    start_pending_ = false;
    return {};
  }
  void ObserveTrialStart() override { start_pending_ = true; }
  std::vector<double> starts_s;

 private:
  bool start_pending_ = false;
};

TEST(DeviceLoop, TheParticipantHearsOfEachTrialStartJustBeforeItsFirstTick) {
  auto recorder = std::make_unique<TrialStartRecorder>();
  TrialStartRecorder* seen = recorder.get();
  SimulatedArmParams arm_params;
  SimulatedArm arm(arm_params, std::move(recorder));
  Rig rig(test::LockstepConfig(), &arm, &arm);
  rig.Control(ControlKind::kEnable);
  rig.Run(37, FilterMode::kIdle);
  const DeviceSample first = rig.Run(50).front();  // trial ticks 38 … 87
  rig.Run(20, FilterMode::kRehome);
  rig.Run(5, FilterMode::kIdle);
  rig.Run(16);  // the second trial starts at tick 113
  // The arm's time at the start of tick n is (n − 1) periods; samples stamp its end.
  ASSERT_EQ(seen->starts_s.size(), 2u);
  EXPECT_EQ(first.tick, 38);
  EXPECT_NEAR(seen->starts_s[0], 37 * 0.001, 1e-12);
  EXPECT_NEAR(seen->starts_s[1], 112 * 0.001, 1e-12);
}

TEST(DeviceLoop, WallsAndLimitsHoldAgainstMaximalPushesInEveryDirection) {
  auto config = test::LockstepConfig();
  config.limits.max_force_n = config.hardware.max_force_n;  // let the whole 4.7 kN through
  config.limits.max_speed_mps = 1.0;
  // No saturation of the accepted input: the whole push accelerates the model, the hardest case
  // for the walls (with u_sat the cart axis accelerates at most at u_sat / k_cart).
  config.task.u_sat_mps2 = 1e9;
  for (int ix = -1; ix <= 1; ++ix) {
    for (int iy = -1; iy <= 1; ++iy) {
      for (int iz = -1; iz <= 1; ++iz) {
        if (ix == 0 && iy == 0 && iz == 0) continue;
        const double n = std::sqrt(static_cast<double>(ix * ix + iy * iy + iz * iz));
        const Vec3 push{4700.0 * ix / n, 4700.0 * iy / n, 4700.0 * iz / n};
        SimulatedArmParams arm_params;
        SimulatedArm arm(arm_params, std::make_unique<ConstantPush>(push));
        Rig rig(config, &arm, &arm);
        rig.Control(ControlKind::kEnable);
        for (const auto& s : rig.Run(3000)) {
          ASSERT_GE(s.p_m, config.limits.x_min_m) << ix << iy << iz;
          ASSERT_LE(s.p_m, config.limits.x_max_m) << ix << iy << iz;
          ASSERT_LE(std::abs(s.v_mps), config.limits.max_speed_mps + 1e-12);
          ASSERT_LE(std::hypot(s.force_n[0], s.force_n[1], s.force_n[2]),
                    config.hardware.max_force_n + 1e-9);
          ASSERT_GE(s.measured_p_m, config.limits.x_min_m - config.measured_position_tolerance_m);
          ASSERT_LE(s.measured_p_m, config.limits.x_max_m + config.measured_position_tolerance_m);
        }
        // The arm itself never left the hardware workspace.
        const Vec3 p = arm.position_m();
        const auto& sh = config.hardware.shoulder_m;
        const double reach = std::hypot(p[0] - sh[0], p[1] - sh[1], p[2] - sh[2]);
        EXPECT_LE(reach, config.hardware.workspace_radius_m + 0.01) << ix << iy << iz;
        EXPECT_GE(p[1], sh[1] - 0.01);
        if (ix != 0) {
          // Pushed against a wall it stays there (no bounce, no creep through).
          EXPECT_NEAR(p[0], ix > 0 ? config.limits.x_max_m : config.limits.x_min_m, 0.01);
        }
      }
    }
  }
}

// --- re-homing ---------------------------------------------------------------------------------

TEST(DeviceLoop, RehomeDrivesTheArmBackAtASafeSpeedAndSaysWhenDone) {
  auto config = test::LockstepConfig();
  Rig rig(config);
  rig.Control(ControlKind::kEnable);
  rig.ideal.force_n = {20.0, 0.0, 0.0};
  rig.Run(600, FilterMode::kTrial);
  const double away = rig.Run(1, FilterMode::kTrial).back().p_m;
  ASSERT_GT(away, 0.2);
  rig.ideal.force_n = {-15.0, 0.0, 0.0};  // a participant not relaxing: ignored
  bool done = false;
  bool slowed = false;  // first it brakes from the speed it had, then it never exceeds the safe one
  int ticks = 0;
  double previous_speed = HUGE_VAL;
  while (!done && ticks < 20000) {
    for (const auto& s : rig.Run(16, FilterMode::kRehome)) {
      const double speed = std::abs(s.v_mps);
      slowed = slowed || speed <= config.rehome_speed_mps;
      if (slowed) {
        EXPECT_LE(speed, config.rehome_speed_mps + 1e-12);
      } else {
        EXPECT_LT(speed, previous_speed);
      }
      previous_speed = speed;
      done = done || s.rehome_done;
      EXPECT_FALSE(s.accepted);
    }
    ticks += 16;
  }
  ASSERT_TRUE(done);
  const auto after = rig.Run(16, FilterMode::kRehome).back();
  EXPECT_TRUE(after.rehome_done);
  EXPECT_EQ(after.p_m, config.start_position_m[0]);
  EXPECT_EQ(after.v_mps, 0.0);
  EXPECT_EQ(rig.loop->Status().mode, DeviceMode::kEnabled);
  // A new re-home request starts again from "not done".
  rig.ideal.force_n = {20.0, 0.0, 0.0};
  rig.Run(300, FilterMode::kTrial);
  EXPECT_FALSE(rig.Run(1, FilterMode::kRehome).back().rehome_done);
}

TEST(DeviceLoop, IdleHoldsTheArmWhereItIsWhateverTheForce) {
  Rig rig(test::LockstepConfig());
  rig.Control(ControlKind::kEnable);
  rig.ideal.force_n = {20.0, 0.0, 0.0};
  const double moved = rig.Run(300, FilterMode::kTrial).back().p_m;
  ASSERT_GT(moved, 0.05);
  // Idle (instructions, countdown, pause): the velocity ramps to zero and then the arm stays
  // put, though the participant keeps pushing.
  rig.Run(2000, FilterMode::kIdle);
  const auto held = rig.Run(500, FilterMode::kIdle);
  EXPECT_EQ(held.front().p_m, held.back().p_m);
  EXPECT_EQ(held.back().v_mps, 0.0);
  EXPECT_NE(held.back().u_user_mps2, 0.0) << "the push is still measured";
}

// --- determinism and period statistics --------------------------------------------------------

TEST(DeviceLoop, SameSeedsGiveBitIdenticalSamples) {
  auto run = [](std::uint64_t seed) {
    auto config = test::LockstepConfig();
    SimulatedArmParams arm_params;
    arm_params.seed = seed;
    SimulatedArm arm(arm_params, std::make_unique<SyntheticParticipant>(
                                     ParticipantContextFor(config), 0.4, seed));
    Rig rig(config, &arm, &arm);
    rig.Control(ControlKind::kEnable);
    std::vector<DeviceSample> all;
    FilterCommand command;
    command.mode = FilterMode::kTrial;
    DeviceSampleBatch reply;
    for (int i = 0; i < 300; ++i) {
      command.seq = static_cast<std::uint64_t>(i + 1);
      command.ticks_to_advance = (i % 3 == 2) ? 16 : 17;
      command.action = ((i % 5) != 0) ? core::FilterAction::kAccept : core::FilterAction::kReject;
      command.task_state.x << 3.1 - 0.01 * i, std::sin(0.1 * i), 0.0, 0.0;
      rig.loop->Lockstep(command, &reply);
      all.insert(all.end(), reply.samples.begin(), reply.samples.begin() + reply.count);
    }
    return all;
  };
  const auto a = run(5);
  const auto b = run(5);
  const auto c = run(6);
  ASSERT_EQ(a.size(), b.size());
  bool all_equal = true;
  for (std::size_t i = 0; i < a.size(); ++i) {
    all_equal = all_equal && std::memcmp(&a[i].force_n, &b[i].force_n, sizeof a[i].force_n) == 0 &&
                a[i].p_m == b[i].p_m && a[i].v_mps == b[i].v_mps &&
                a[i].measured_p_m == b[i].measured_p_m && a[i].u_user_mps2 == b[i].u_user_mps2;
  }
  EXPECT_TRUE(all_equal);
  bool any_different = false;
  for (std::size_t i = 0; i < a.size(); ++i) any_different |= a[i].force_n[0] != c[i].force_n[0];
  EXPECT_TRUE(any_different);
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
