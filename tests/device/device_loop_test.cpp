#include "hsc/device/device_loop.hpp"

#include <gtest/gtest.h>

#include <cmath>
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
  DeviceControl enable;
  enable.command_id = 1;
  enable.kind = ControlKind::kEnable;
  rig.loop->PostControl(enable);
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
    command.accept = (i % 3) != 0;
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
  DeviceControl enable;
  enable.command_id = 1;
  enable.kind = ControlKind::kEnable;
  rig.loop->PostControl(enable);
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

}  // namespace
}  // namespace hsc::device
