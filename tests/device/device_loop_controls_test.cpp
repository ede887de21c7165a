// Tests of device/device_loop_controls.cpp: filter commands and their sequence, controls and
// their acknowledgements, settings.
#include "hsc/device/device_loop.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>

#include "device_test_rig.hpp"
#include "hsc/device/simulated_arm.hpp"

namespace hsc::device {
namespace {

using test::Rig;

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
  EXPECT_NE(std::string(status.last_command_reason.data()).find("reach about the shoulder"),
            std::string::npos)
      << status.last_command_reason.data();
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
  EXPECT_NE(std::string(status.last_command_reason.data())
                .find("workspace limit x=-0.5 m: outside the 0.6 m reach about the shoulder"),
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

// A pair valid together that neither control alone can set, in either order: each is checked
// against the other's value in force. Shoulder y = −0.35 m reaches |x| ≤ √(0.6² − 0.35²) ≈
// 0.487 m, so the default ±0.5 m limits refuse it; y = −0.2 m reaches 0.566 m, but limits of
// ±0.55 m are refused against the default shoulder's 0.520 m.
TEST(DeviceLoop, SetWorkspaceChecksTheShoulderAndTheLimitsAsOnePair) {
  struct Pair {
    std::array<double, 3> shoulder_m;
    double left_m, right_m;
  };
  for (const Pair& pair :
       {Pair{{0.0, -0.35, 0.0}, -0.4, 0.45}, Pair{{0.0, -0.2, 0.0}, -0.55, 0.55}}) {
    Rig rig(test::LockstepConfig());
    DeviceControl workspace;
    workspace.kind = ControlKind::kSetWorkspace;
    workspace.shoulder_m = pair.shoulder_m;
    workspace.limits.x_min_m = pair.left_m;
    workspace.limits.x_max_m = pair.right_m;
    // One at a time, in either order, one of the two is refused.
    DeviceControl shoulder = workspace;
    shoulder.kind = ControlKind::kSetShoulder;
    DeviceControl limits = workspace;
    limits.kind = ControlKind::kSetLimits;
    const bool shoulder_first = rig.Control(shoulder).last_command_ok;
    Rig other(test::LockstepConfig());
    const bool limits_first = other.Control(limits).last_command_ok;
    EXPECT_FALSE(shoulder_first && limits_first) << pair.shoulder_m[1];
    // Together they are set.
    Rig fresh(test::LockstepConfig());
    const auto status = fresh.Control(workspace);
    ASSERT_TRUE(status.last_command_ok) << status.last_command_reason.data();
    EXPECT_EQ(status.shoulder_m, pair.shoulder_m);
    EXPECT_DOUBLE_EQ(status.limits.x_min_m, pair.left_m);
    EXPECT_DOUBLE_EQ(status.limits.x_max_m, pair.right_m);
  }
}

TEST(DeviceLoop, AnInvalidWorkspacePairIsRefusedNamingTheShoulderTheLimitAndTheReach) {
  Rig rig(test::LockstepConfig());
  DeviceControl workspace;
  workspace.kind = ControlKind::kSetWorkspace;
  workspace.shoulder_m = {0.0, -0.35, 0.0};
  workspace.limits.x_min_m = -0.5;  // beyond the 0.487 m this shoulder reaches
  workspace.limits.x_max_m = 0.45;
  auto status = rig.Control(workspace);
  EXPECT_FALSE(status.last_command_ok);
  const double reach = std::sqrt(0.6 * 0.6 - 0.35 * 0.35);
  char expected[160];
  std::snprintf(expected, sizeof expected,
                "set workspace: shoulder (0, -0.35, 0) m: workspace limit x=-0.5 m: outside the "
                "0.6 m reach about the shoulder: expected x in [%.3g, %.3g] m",
                -reach, reach);
  EXPECT_EQ(std::string(status.last_command_reason.data()), expected);
  EXPECT_DOUBLE_EQ(status.shoulder_m[1], -0.3) << "a refused pair changes neither";
  EXPECT_DOUBLE_EQ(status.limits.x_min_m, -0.5);
  EXPECT_DOUBLE_EQ(status.limits.x_max_m, 0.5);
  // A shoulder in front of the start position is named as such.
  workspace.shoulder_m = {0.0, 0.1, 0.0};
  workspace.limits.x_min_m = -0.4;
  status = rig.Control(workspace);
  EXPECT_FALSE(status.last_command_ok);
  EXPECT_NE(std::string(status.last_command_reason.data())
                .find("set workspace: shoulder (0, 0.1, 0) m: expected finite, y <= 0"),
            std::string::npos)
      << status.last_command_reason.data();
  // Only while not enabled.
  workspace.shoulder_m = {0.0, -0.35, 0.0};
  rig.Control(ControlKind::kEnable);
  status = rig.Control(workspace);
  EXPECT_FALSE(status.last_command_ok);
  EXPECT_NE(std::string(status.last_command_reason.data()).find("only while disabled"),
            std::string::npos);
}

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

}  // namespace
}  // namespace hsc::device
