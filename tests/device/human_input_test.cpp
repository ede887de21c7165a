// device/human_input: the force a person's mouse or gamepad makes on the handle, and the device
// loop carrying it out (kinematics, rejection) through DeviceHost in lockstep.

#include "hsc/device/human_input.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "hsc/device/device_host.hpp"
#include "hsc/device/participant_spec.hpp"

namespace hsc::device {
namespace {

HandleInput Pointer(double pointer_m, std::uint64_t seq, bool present = true) {
  HandleInput input;
  input.seq = seq;
  input.present = present;
  input.pointer_m = pointer_m;
  return input;
}

HandleInput Axis(double axis, std::uint64_t seq) {
  HandleInput input;
  input.seq = seq;
  input.present = true;
  input.axis = axis;
  return input;
}

TEST(HumanInputForce, MouseSpringPullsTheHandleTowardsThePointerWithDamping) {
  HumanInputParams mouse;
  mouse.spring_npm = 150.0;
  mouse.damping_nspm = 30.0;
  const HandleInput input = Pointer(0.08, 1);
  // Hooke's law with viscous damping, written out: 150·(0.08 − 0.02) − 30·0.1.
  EXPECT_DOUBLE_EQ(HumanInputForce(mouse, &input, 0.02, 0.1), 9.0 - 3.0);
  EXPECT_DOUBLE_EQ(HumanInputForce(mouse, &input, 0.08, 0.0), 0.0);
  EXPECT_LT(HumanInputForce(mouse, &input, 0.10, 0.0), 0.0);
}

TEST(HumanInputForce, NoReadingAPointerOutsideTheWindowOrANonFiniteOneMakesNoForce) {
  const HumanInputParams mouse;
  const HandleInput outside = Pointer(0.3, 1, false);
  const HandleInput nan = Pointer(std::numeric_limits<double>::quiet_NaN(), 2);
  const HandleInput inf = Pointer(std::numeric_limits<double>::infinity(), 3);
  EXPECT_EQ(HumanInputForce(mouse, nullptr, 0.0, 0.0), 0.0);
  EXPECT_EQ(HumanInputForce(mouse, &outside, 0.0, 0.0), 0.0);
  EXPECT_EQ(HumanInputForce(mouse, &nan, 0.0, 0.0), 0.0);
  EXPECT_EQ(HumanInputForce(mouse, &inf, 0.0, 0.0), 0.0);
}

TEST(HumanInputForce, GamepadAxisIsTheForceBeyondTheDeadZoneAndAbsurdAxesAreClamped) {
  HumanInputParams pad;
  pad.kind = HumanInputKind::kGamepad;
  pad.full_force_n = 10.0;
  pad.dead_zone = 0.2;
  const HandleInput centre = Axis(0.15, 1);
  const HandleInput half = Axis(-0.6, 2);  // (0.6 − 0.2) / 0.8 = 0.5 of full force, leftwards
  const HandleInput full = Axis(1.0, 3);
  const HandleInput absurd = Axis(1e9, 4);
  const HandleInput nan = Axis(std::nan(""), 5);
  EXPECT_EQ(HumanInputForce(pad, &centre, 0.0, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(HumanInputForce(pad, &half, 0.0, 0.0), -5.0);
  EXPECT_DOUBLE_EQ(HumanInputForce(pad, &full, 0.0, 0.0), 10.0);
  EXPECT_DOUBLE_EQ(HumanInputForce(pad, &absurd, 0.0, 0.0), 10.0);
  EXPECT_EQ(HumanInputForce(pad, &nan, 0.0, 0.0), 0.0);
}

TEST(HumanInputParams, OutOfRangeValuesAreRefusedNamingTheValueAndTheRange) {
  HumanInputParams mouse;
  mouse.spring_npm = -1.0;
  EXPECT_NE(CheckHumanInputParams(mouse).find("spring=-1: expected N/m in (0, 5000]"),
            std::string::npos);
  HumanInputParams pad;
  pad.kind = HumanInputKind::kGamepad;
  pad.dead_zone = 0.95;
  EXPECT_NE(CheckHumanInputParams(pad).find("deadzone=0.95"), std::string::npos);
  EXPECT_EQ(CheckHumanInputParams(HumanInputParams{}), "");
}

TEST(HumanInputSpec, TheSpecTextReadsBackToTheSameParameters) {
  HumanInputParams mouse;
  mouse.spring_npm = 123.5;
  mouse.damping_nspm = 7.25;
  const ParticipantSpec parsed = ParseParticipantSpec(HumanInputSpec(mouse));
  ASSERT_EQ(parsed.kind, ParticipantKind::kHumanInput);
  EXPECT_EQ(parsed.human.kind, HumanInputKind::kMouse);
  EXPECT_EQ(parsed.human.spring_npm, 123.5);
  EXPECT_EQ(parsed.human.damping_nspm, 7.25);

  const ParticipantSpec pad = ParseParticipantSpec("gamepad:force=20,deadzone=0.05");
  EXPECT_EQ(pad.human.kind, HumanInputKind::kGamepad);
  EXPECT_EQ(pad.human.full_force_n, 20.0);
  EXPECT_EQ(pad.human.dead_zone, 0.05);
  EXPECT_EQ(ParseParticipantSpec("gamepad").human.full_force_n, HumanInputParams{}.full_force_n);
}

TEST(HumanInputSpec, BadSpecsAreRefusedNamingTheSpecAndWhatWasExpected) {
  try {
    ParseParticipantSpec("mouse:spring=abc");
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("\"mouse:spring=abc\": spring=abc: expected a number"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(ParseParticipantSpec("mouse:force=3"), std::invalid_argument);
  EXPECT_THROW(ParseParticipantSpec("gamepad:deadzone=2"), std::invalid_argument);
  EXPECT_THROW(ParseParticipantSpec("mousey"), std::invalid_argument);
}

// A lockstep device with a person's input device as its participant model, enabled.
struct HumanRig {
  explicit HumanRig(const std::string& spec) : host(Options(spec), 7) {
    DeviceControl enable;
    enable.command_id = 1;
    enable.kind = ControlKind::kEnable;
    host.PostControl(enable);
  }
  static DeviceHostOptions Options(const std::string& spec) {
    DeviceHostOptions options;
    options.config.clock_mode = ClockMode::kLockstep;
    options.participant_spec = spec;
    return options;
  }
  std::vector<core::DeviceSample> Run(int ticks, core::FilterAction action) {
    std::vector<core::DeviceSample> samples;
    for (; ticks > 0; ticks -= 16) {
      FilterCommand command;
      command.seq = ++seq;
      command.mode = FilterMode::kTrial;
      command.action = action;
      command.ticks_to_advance = static_cast<std::uint32_t>(std::min(16, ticks));
      DeviceSampleBatch reply;
      host.Lockstep(command, &reply);
      samples.insert(samples.end(), reply.samples.begin(), reply.samples.begin() + reply.count);
    }
    return samples;
  }
  DeviceHost host;
  std::uint64_t seq = 0;
};

TEST(HumanInputDevice, TheCartFollowsThePointerThroughTheSpringWhileTheFilterAccepts) {
  HumanRig rig("mouse:spring=200,damping=40");
  ASSERT_EQ(rig.host.Status().mode, DeviceMode::kEnabled);
  rig.host.PostHandleInput(Pointer(0.05, 1));
  const auto samples = rig.Run(1500, core::FilterAction::kAccept);
  ASSERT_EQ(samples.size(), 1500u);
  // The first force is the spring's at the start position (arm noise σ 0.05 N on top).
  EXPECT_NEAR(samples.front().force_n[0], 200.0 * 0.05, 0.3);
  // Every recorded force is the spring's on the handle as it was then (within the noise).
  for (std::size_t i = 1; i < samples.size(); i += 97) {
    const double expected = 200.0 * (0.05 - samples[i - 1].measured_p_m);
    EXPECT_NEAR(samples[i].force_n[0], expected, 40.0 * 0.3 + 0.3) << "tick " << i;
  }
  // The handle settles at the pointer and the cart is k_cart times it.
  EXPECT_NEAR(samples.back().p_m, 0.05, 0.005);
  EXPECT_NEAR(samples.back().cart_pos_m, 10.0 * samples.back().p_m, 1e-9);
}

TEST(HumanInputDevice, ARejectionHoldsTheCartWhileTheSpringStretches) {
  HumanRig rig("mouse:spring=200,damping=40");
  rig.host.PostHandleInput(Pointer(0.0, 1));
  rig.Run(100, core::FilterAction::kAccept);
  // The pointer moves right while the filter rejects: the handle keeps its (zero) velocity.
  rig.host.PostHandleInput(Pointer(0.04, 2));
  const auto held = rig.Run(400, core::FilterAction::kReject);
  for (const core::DeviceSample& s : held) {
    EXPECT_FALSE(s.accepted);
    EXPECT_NEAR(s.v_mps, held.front().v_mps, 1e-12);
  }
  EXPECT_NEAR(held.back().p_m, held.front().p_m, 1e-3);
  // The spring is stretched by the whole pointer move: its force is there, refused.
  EXPECT_NEAR(held.back().force_n[0], 200.0 * (0.04 - held.back().measured_p_m), 0.5);
  EXPECT_GT(held.back().force_n[0], 7.0);
  // Accepted again, the stretched spring moves the cart.
  const auto released = rig.Run(300, core::FilterAction::kAccept);
  EXPECT_GT(released.back().p_m, held.back().p_m + 0.01);
}

TEST(HumanInputDevice, AGamepadAxisPushesTheCartAndTheForceLimitClampsAnAbsurdForce) {
  HumanRig rig("gamepad:force=12,deadzone=0.1");
  rig.host.PostHandleInput(Axis(-1.0, 1));
  const auto samples = rig.Run(300, core::FilterAction::kAccept);
  EXPECT_NEAR(samples[10].force_n[0], -12.0, 0.3);
  EXPECT_LT(samples.back().p_m, -0.02);
  EXPECT_LT(samples.back().cart_pos_m, -0.2);
  // The device's own clamp (limits.max_force_n, 60 N) still holds whatever the pad's scale.
  HumanRig strong("gamepad:force=200,deadzone=0");
  strong.host.PostHandleInput(Axis(1.0, 1));
  const auto clamped = strong.Run(20, core::FilterAction::kAccept);
  EXPECT_LE(clamped.back().force_n[0], 60.0);
  EXPECT_NE(clamped.back().faults & kFaultForceClamp, 0u);
}

TEST(HumanInputDevice, ThePersonsInputDeviceCanBeSetAsTheParticipantModelByControl) {
  DeviceHostOptions options = HumanRig::Options("none");
  DeviceHost host(options, 9);
  DeviceControl set;
  set.command_id = 1;
  set.kind = ControlKind::kSetParticipantModel;
  const std::string spec = "gamepad:force=10,deadzone=0";
  std::copy(spec.begin(), spec.end(), set.participant_spec.begin());
  host.PostControl(set);
  ASSERT_TRUE(host.Status().last_command_ok) << host.Status().last_command_reason.data();
  DeviceControl enable;
  enable.command_id = 2;
  enable.kind = ControlKind::kEnable;
  host.PostControl(enable);
  host.PostHandleInput(Axis(0.5, 1));
  FilterCommand command;
  command.seq = 1;
  command.mode = FilterMode::kTrial;
  command.ticks_to_advance = 16;
  DeviceSampleBatch reply;
  host.Lockstep(command, &reply);
  ASSERT_EQ(reply.count, 16u);
  EXPECT_NEAR(reply.samples[15].force_n[0], 5.0, 0.3);
}

}  // namespace
}  // namespace hsc::device
