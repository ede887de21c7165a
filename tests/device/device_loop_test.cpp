#include "hsc/device/device_loop.hpp"

#include <gtest/gtest.h>

#include <cmath>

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

}  // namespace
}  // namespace hsc::device
