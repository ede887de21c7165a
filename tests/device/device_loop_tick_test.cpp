// Tests of device/device_loop_tick.cpp: the admittance model, the force sensor, limits, holds and
// re-homing.
#include "hsc/device/device_loop.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "device_test_rig.hpp"
#include "hsc/device/simulated_arm.hpp"

namespace hsc::device {
namespace {

using test::Rig;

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

/// Pushes with a fixed force, whatever it sees.
class ConstantPushAtTick final : public Participant {
 public:
  explicit ConstantPushAtTick(const Vec3& force_n) : force_n_(force_n) {}
  void ObserveTaskState(const core::TaskState&) override {}
  Vec3 HandleForce(const HandleState&) override { return force_n_; }

 private:
  Vec3 force_n_;
};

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
        SimulatedArm arm(arm_params, std::make_unique<ConstantPushAtTick>(push));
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

}  // namespace
}  // namespace hsc::device
