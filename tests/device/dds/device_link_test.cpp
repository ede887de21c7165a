// One suite, two links: every case runs against InProcessDeviceLink and against DdsDeviceLink
// talking to a real nact3d-device process over DDS on loopback.

#include "hsc/device/device_link.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <ostream>
#include <string>

#include "device_process.hpp"
#include "hsc/device/device_config.hpp"
#include "hsc/device/in_process_device_link.hpp"
#include "hsc/tests/support/allocation_counter.hpp"
#include "hsc/tests/support/temp_dir.hpp"
#include "hsc/tests/support/wait.hpp"

namespace hsc::device {
namespace {

using std::chrono::milliseconds;
using namespace test_support;

constexpr milliseconds kAckTimeout(3000);
constexpr milliseconds kStepTimeout(3000);
constexpr const char* kParticipant = "synthetic:skill=0.6,seed=11";

enum class LinkKind { kInProcess, kDds };

struct LinkParam {
  LinkKind kind;
  bool lockstep;
};

std::string Name(const LinkParam& p) {
  return std::string(p.kind == LinkKind::kInProcess ? "InProcess" : "Dds") +
         (p.lockstep ? "Lockstep" : "RealTime");
}

std::string ParamName(const testing::TestParamInfo<LinkParam>& info) {
  return Name(info.param);
}

void PrintTo(const LinkParam& p, std::ostream* os) {
  *os << Name(p);
}

DeviceControl Control(ControlKind kind) {
  DeviceControl control;
  control.kind = kind;
  return control;
}

FilterCommand Command(std::uint64_t seq, std::uint32_t ticks) {
  FilterCommand command;
  command.seq = seq;
  command.mode = FilterMode::kTrial;
  command.trial_id = 1;
  command.action = (seq % 3 != 0) ? core::FilterAction::kAccept : core::FilterAction::kReject;
  command.ticks_to_advance = ticks;
  command.task_state.trial_time_s = static_cast<double>(seq) / 60.0;
  command.task_state.x << 3.0 - 0.01 * static_cast<double>(seq), 0.1, 0.0, 0.0;
  return command;
}

class DeviceLinkTest : public testing::TestWithParam<LinkParam> {
 protected:
  void SetUp() override {
    const LinkParam p = GetParam();
    if (p.kind == LinkKind::kInProcess) {
      link_ = std::make_unique<InProcessDeviceLink>(
          InProcessOptions(p.lockstep, kQuietWatchdog, kParticipant));
    } else {
      const int domain = hsc::test::UniqueDomainId();
      std::string why;
      device_ = StartDevice(p.lockstep ? "lockstep" : "realtime", domain, kQuietWatchdog, &why,
                            {"--participant", kParticipant});
      ASSERT_NE(device_, nullptr) << why;
      link_ = std::make_unique<DdsDeviceLink>(TestLinkOptions(domain, p.lockstep));
    }
    ASSERT_EQ(link_->WaitForDevice(milliseconds(15000)), LinkResult::kOk);
  }

  void TearDown() override {
    link_.reset();
    if (device_) {
      const auto status = device_->Stop();
      EXPECT_TRUE(status.Succeeded()) << status.Describe() << "\n" << device_->Output();
    }
  }

  std::unique_ptr<hsc::test::ChildProcess> device_;
  std::unique_ptr<DeviceLink> link_;
};

class LockstepLinkTest : public DeviceLinkTest {};
class RealTimeLinkTest : public DeviceLinkTest {};

TEST_P(DeviceLinkTest, DeviceStartsDisabledWithAnIncarnationId) {
  EXPECT_EQ(link_->lockstep(), GetParam().lockstep);
  EXPECT_EQ(link_->Status().mode, DeviceMode::kDisabled);
  EXPECT_NE(link_->Status().incarnation_id, 0u);
  const LinkHealth health = link_->Health();
  EXPECT_TRUE(health.connected);
  EXPECT_EQ(health.incarnation_id, link_->Status().incarnation_id);
  EXPECT_EQ(health.incarnations_seen, 1u);
}

TEST_P(DeviceLinkTest, EnableIsAcknowledgedByItsIdAndEnables) {
  const ControlAck ack = link_->SendControl(Control(ControlKind::kEnable), kAckTimeout);
  EXPECT_EQ(ack.result, LinkResult::kOk) << ack.reason.data();
  EXPECT_EQ(link_->Status().last_acked_command_id, ack.command_id);
  EXPECT_TRUE(hsc::test::WaitUntil([&] { return link_->Status().mode == DeviceMode::kEnabled; },
                                   milliseconds(3000)));
  const ControlAck second = link_->SendControl(Control(ControlKind::kDisable), kAckTimeout);
  EXPECT_EQ(second.result, LinkResult::kOk);
  EXPECT_NE(second.command_id, ack.command_id);
  EXPECT_TRUE(hsc::test::WaitUntil([&] { return link_->Status().mode == DeviceMode::kDisabled; },
                                   milliseconds(3000)));
}

TEST_P(DeviceLinkTest, UnknownControlKindIsRefusedWithAReasonAndAcknowledged) {
  const ControlAck ack = link_->SendControl(Control(static_cast<ControlKind>(42)), kAckTimeout);
  EXPECT_EQ(ack.result, LinkResult::kRefused);
  EXPECT_NE(std::string(ack.reason.data()).find("42"), std::string::npos) << ack.reason.data();
  EXPECT_EQ(link_->Status().last_acked_command_id, ack.command_id);
  EXPECT_EQ(link_->Status().mode, DeviceMode::kDisabled);
}

TEST_P(DeviceLinkTest, InvalidInertiaIsRefusedWithAReason) {
  DeviceControl control = Control(ControlKind::kSetInertia);
  control.inertia_kg = -1.0;
  const ControlAck ack = link_->SendControl(control, kAckTimeout);
  EXPECT_EQ(ack.result, LinkResult::kRefused);
  EXPECT_GT(std::strlen(ack.reason.data()), 0u);
}

TEST_P(DeviceLinkTest, ParticipantModelIsReplacedOnlyWhileDisabled) {
  DeviceControl replace = Control(ControlKind::kSetParticipantModel);
  const std::string spec = "synthetic:skill=0.2,seed=5";
  std::memcpy(replace.participant_spec.data(), spec.data(), spec.size());
  EXPECT_EQ(link_->SendControl(replace, kAckTimeout).result, LinkResult::kOk);
  ASSERT_EQ(link_->SendControl(Control(ControlKind::kEnable), kAckTimeout).result, LinkResult::kOk);
  ASSERT_TRUE(hsc::test::WaitUntil([&] { return link_->Status().mode == DeviceMode::kEnabled; },
                                   milliseconds(3000)));
  const ControlAck refused = link_->SendControl(replace, kAckTimeout);
  EXPECT_EQ(refused.result, LinkResult::kRefused);
  EXPECT_GT(std::strlen(refused.reason.data()), 0u);
}

TEST_P(LockstepLinkTest, ReplyHasExactlyTheTicksAskedAndTheSameSeq) {
  ASSERT_EQ(link_->SendControl(Control(ControlKind::kEnable), kAckTimeout).result, LinkResult::kOk);
  DeviceSampleBatch reply;
  std::int64_t next_tick = -1;
  for (std::uint64_t seq = 1; seq <= 30; ++seq) {
    const std::uint32_t ticks = seq % 3 == 0 ? 16 : 17;
    ASSERT_EQ(link_->Step(Command(seq, ticks), &reply, kStepTimeout), LinkResult::kOk)
        << "step " << seq;
    EXPECT_EQ(reply.seq, seq);
    ASSERT_EQ(reply.count, ticks);
    EXPECT_EQ(reply.incarnation_id, link_->Health().incarnation_id);
    // Consecutive ticks, no gap or repeat between steps.
    if (next_tick >= 0) {
      EXPECT_EQ(reply.samples[0].tick, next_tick);
    }
    for (std::uint32_t i = 1; i < reply.count; ++i) {
      EXPECT_EQ(reply.samples[i].tick, reply.samples[i - 1].tick + 1);
    }
    // Every tick of the step ran under its command.
    for (std::uint32_t i = 0; i < reply.count; ++i) EXPECT_EQ(reply.samples[i].command_seq, seq);
    next_tick = reply.samples[reply.count - 1].tick + 1;
  }
}

// The filter's decision, carried out by the device (ARCHITECTURE §4): an accepted force drives the
// cart within ±u_sat (saturated beyond), a rejected one leaves the velocity held, a replaced one
// accelerates the cart at the applied input. Checked on the samples the device sends back.
TEST_P(LockstepLinkTest, EveryFilterActionIsCarriedOutByTheDevice) {
  // A participant who pushes hard (beyond u_sat) and then gently, over and over.
  hsc::test::TempDir dir("hsc-actions");
  const std::filesystem::path trace = dir / "force.csv";
  {
    std::ofstream csv(trace);
    csv << "force_x_n\n";
    for (int tick = 0; tick < 4000; ++tick) csv << ((tick / 100) % 2 == 0 ? 15.0 : -1.5) << "\n";
  }
  DeviceControl participant = Control(ControlKind::kSetParticipantModel);
  const std::string spec = "replay:" + trace.string();
  ASSERT_LT(spec.size(), participant.participant_spec.size());
  std::memcpy(participant.participant_spec.data(), spec.data(), spec.size());
  ASSERT_EQ(link_->SendControl(participant, kAckTimeout).result, LinkResult::kOk);
  ASSERT_EQ(link_->SendControl(Control(ControlKind::kEnable), kAckTimeout).result, LinkResult::kOk);
  const DeviceConfig defaults;
  const double u_sat = defaults.task.u_sat_mps2;
  // Ticks the safety supervisor constrained (a workspace or speed limit) do not move as asked.
  const auto constrained = [](const DeviceSample& s) {
    return (s.faults & (kFaultWorkspace | kFaultVelocity)) != 0;
  };
  DeviceSampleBatch reply;
  std::uint64_t seq = 0;
  int replaced = 0, rejected = 0, accepted_moving = 0, saturated = 0;
  for (int round = 0; round < 40; ++round) {
    for (const core::FilterAction action :
         {core::FilterAction::kAccept, core::FilterAction::kSaturate, core::FilterAction::kReject,
          core::FilterAction::kReplace}) {
      FilterCommand command = Command(++seq, 17);
      command.action = action;
      // Re-centre the cart now and then so that it stays clear of the workspace limits.
      command.u_applied_mps2 =
          action == core::FilterAction::kReplace
              ? (reply.count > 0 && reply.samples[0].cart_pos_m > 0 ? -7.5 : 7.5)
              : 0.0;
      ASSERT_EQ(link_->Step(command, &reply, kStepTimeout), LinkResult::kOk) << "step " << seq;
      ASSERT_EQ(reply.count, 17u);
      for (std::uint32_t i = 0; i < reply.count; ++i) {
        const DeviceSample& s = reply.samples[i];
        if (constrained(s)) continue;
        EXPECT_EQ(s.accepted, core::Accepted(action)) << "step " << seq << " tick " << i;
        switch (action) {
          case core::FilterAction::kReplace:
            ASSERT_NEAR(s.cart_acc_mps2, command.u_applied_mps2, 1e-6) << "step " << seq;
            ++replaced;
            break;
          case core::FilterAction::kReject:
            ASSERT_NEAR(s.cart_acc_mps2, 0.0, 1e-6) << "step " << seq;
            ++rejected;
            break;
          default:
            ASSERT_LE(std::abs(s.cart_acc_mps2), u_sat + 1e-6) << "step " << seq;
            if (std::abs(s.cart_acc_mps2) > 0.1) ++accepted_moving;
            if (std::abs(s.cart_acc_mps2) > u_sat - 1e-6) ++saturated;
        }
      }
    }
  }
  EXPECT_GT(replaced, 300);
  EXPECT_GT(rejected, 300);
  EXPECT_GT(accepted_moving, 100);  // the participant's force moved the cart
  EXPECT_GT(saturated, 0);          // and sometimes beyond u_sat: held at ±u_sat
}

TEST_P(LockstepLinkTest, AnAppliedInputBeyondUSatMakesTheCommandInvalid) {
  ASSERT_EQ(link_->SendControl(Control(ControlKind::kEnable), kAckTimeout).result, LinkResult::kOk);
  DeviceSampleBatch reply;
  ASSERT_EQ(link_->Step(Command(1, 17), &reply, kStepTimeout), LinkResult::kOk);
  const std::uint64_t ignored_before = link_->Status().commands_ignored;
  FilterCommand command = Command(2, 17);
  command.action = core::FilterAction::kReplace;
  command.u_applied_mps2 = 2.0 * DeviceConfig{}.task.u_sat_mps2;
  const LinkResult r = link_->Step(command, &reply, milliseconds(300));
  EXPECT_TRUE(r == LinkResult::kIgnored || r == LinkResult::kTimeout) << Describe(r);
  EXPECT_TRUE(hsc::test::WaitUntil(
      [&] { return link_->Status().commands_ignored == ignored_before + 1; }, milliseconds(3000)));
}

TEST_P(LockstepLinkTest, StaleDuplicateAndOutOfOrderCommandsAreIgnoredAndCounted) {
  ASSERT_EQ(link_->SendControl(Control(ControlKind::kEnable), kAckTimeout).result, LinkResult::kOk);
  DeviceSampleBatch reply;
  ASSERT_EQ(link_->Step(Command(10, 17), &reply, kStepTimeout), LinkResult::kOk);
  const std::uint64_t ignored_before = link_->Status().commands_ignored;
  const std::int64_t tick_after_10 = reply.samples[reply.count - 1].tick;
  // Over DDS an ignored command has no reply: a short bound is enough to see the silence.
  for (std::uint64_t seq : {10u, 9u, 3u}) {
    const LinkResult r = link_->Step(Command(seq, 17), &reply, milliseconds(300));
    EXPECT_TRUE(r == LinkResult::kIgnored || r == LinkResult::kTimeout) << Describe(r);
  }
  EXPECT_TRUE(hsc::test::WaitUntil(
      [&] { return link_->Status().commands_ignored == ignored_before + 3; }, milliseconds(3000)))
      << link_->Status().commands_ignored;
  // No tick ran for them: the next valid step continues right after seq 10's ticks.
  ASSERT_EQ(link_->Step(Command(11, 17), &reply, kStepTimeout), LinkResult::kOk);
  EXPECT_EQ(reply.samples[0].tick, tick_after_10 + 1);
}

TEST_P(RealTimeLinkTest, SamplesArriveInOrderWhileCommandsFeedTheWatchdog) {
  ASSERT_EQ(link_->SendControl(Control(ControlKind::kEnable), kAckTimeout).result, LinkResult::kOk);
  DeviceSampleBatch batch;
  std::int64_t last_tick = -1;
  int samples = 0;
  bool in_order = true;
  const auto end = std::chrono::steady_clock::now() + milliseconds(500);
  for (std::uint64_t seq = 1; std::chrono::steady_clock::now() < end; ++seq) {
    EXPECT_EQ(link_->SendCommand(Command(seq, 0)), LinkResult::kOk);
    std::this_thread::sleep_for(milliseconds(16));
    const std::uint32_t n = link_->TakeSamples(&batch);
    for (std::uint32_t i = 0; i < n; ++i) {
      in_order = in_order && batch.samples[i].tick > last_tick;
      last_tick = batch.samples[i].tick;
    }
    samples += static_cast<int>(n);
  }
  EXPECT_TRUE(in_order);
  EXPECT_GT(samples, 100) << "a 1 kHz loop over 0.5 s";
  EXPECT_EQ(link_->Status().mode, DeviceMode::kEnabled)
      << "fed every 16 ms, the watchdog must not trip: " << link_->Status().fault_reason.data();
}

TEST_P(RealTimeLinkTest, StaleDuplicateAndOutOfOrderCommandsAreIgnoredAndCounted) {
  ASSERT_EQ(link_->SendControl(Control(ControlKind::kEnable), kAckTimeout).result, LinkResult::kOk);
  // In order, one per period: all applied.
  for (std::uint64_t seq = 1; seq <= 10; ++seq) {
    ASSERT_EQ(link_->SendCommand(Command(seq, 0)), LinkResult::kOk);
    std::this_thread::sleep_for(milliseconds(16));
  }
  ASSERT_TRUE(hsc::test::WaitUntil([&] { return link_->Status().commands_ignored == 0; },
                                   milliseconds(1000)));
  // A duplicate, an older one and a much older one.
  for (std::uint64_t seq : {10u, 7u, 2u}) {
    ASSERT_EQ(link_->SendCommand(Command(seq, 0)), LinkResult::kOk);
    std::this_thread::sleep_for(milliseconds(16));
  }
  EXPECT_TRUE(hsc::test::WaitUntil([&] { return link_->Status().commands_ignored == 3; },
                                   milliseconds(3000)))
      << link_->Status().commands_ignored;
  // And the next in-order one is applied again (the count stays).
  ASSERT_EQ(link_->SendCommand(Command(11, 0)), LinkResult::kOk);
  std::this_thread::sleep_for(milliseconds(200));
  EXPECT_EQ(link_->Status().commands_ignored, 3u);
}

// The app's filter thread calls these every period: no heap allocation on it.
TEST_P(RealTimeLinkTest, SendingCommandsAndTakingSamplesAllocateNothing) {
  ASSERT_EQ(link_->SendControl(Control(ControlKind::kEnable), kAckTimeout).result, LinkResult::kOk);
  DeviceSampleBatch batch;
  std::uint64_t seq = 0;
  for (int i = 0; i < 10; ++i) {  // warm-up: first writes may size pools
    link_->SendCommand(Command(++seq, 0));
    link_->SendTaskState(Command(seq, 0).task_state);
    link_->TakeSamples(&batch);
    std::this_thread::sleep_for(milliseconds(16));
  }
  std::uint64_t allocations = 0;
  std::uint32_t taken = 0;
  for (int i = 0; i < 30; ++i) {
    const FilterCommand command = Command(++seq, 0);
    hsc::test::ScopedAllocationCounter counter;
    link_->SendCommand(command);
    link_->SendTaskState(command.task_state);
    taken += link_->TakeSamples(&batch);
    allocations += counter.allocations();
    std::this_thread::sleep_for(milliseconds(16));
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_GT(taken, 0u);
}

INSTANTIATE_TEST_SUITE_P(BothLinks, DeviceLinkTest,
                         testing::Values(LinkParam{LinkKind::kInProcess, true},
                                         LinkParam{LinkKind::kDds, true},
                                         LinkParam{LinkKind::kInProcess, false},
                                         LinkParam{LinkKind::kDds, false}),
                         ParamName);
INSTANTIATE_TEST_SUITE_P(BothLinks, LockstepLinkTest,
                         testing::Values(LinkParam{LinkKind::kInProcess, true},
                                         LinkParam{LinkKind::kDds, true}),
                         ParamName);
INSTANTIATE_TEST_SUITE_P(BothLinks, RealTimeLinkTest,
                         testing::Values(LinkParam{LinkKind::kInProcess, false},
                                         LinkParam{LinkKind::kDds, false}),
                         ParamName);

// Same configuration, seeds and commands: the DDS device and the in-process one produce the
// same samples, bit for bit (ARCHITECTURE §2).
TEST(DeviceLinks, InProcessAndDdsLockstepRunsAreBitIdentical) {
  const int domain = hsc::test::UniqueDomainId();
  std::string why;
  auto device =
      StartDevice("lockstep", domain, kQuietWatchdog, &why, {"--participant", kParticipant});
  ASSERT_NE(device, nullptr) << why;
  DdsDeviceLink dds(TestLinkOptions(domain, true));
  ASSERT_EQ(dds.WaitForDevice(milliseconds(15000)), LinkResult::kOk);
  InProcessDeviceLink in_process(InProcessOptions(true, kQuietWatchdog, kParticipant));

  for (DeviceLink* link : {static_cast<DeviceLink*>(&dds), static_cast<DeviceLink*>(&in_process)}) {
    ASSERT_EQ(link->SendControl(Control(ControlKind::kEnable), kAckTimeout).result,
              LinkResult::kOk);
  }
  DeviceSampleBatch a;
  DeviceSampleBatch b;
  int compared = 0;
  double force_seen = 0.0;
  for (std::uint64_t seq = 1; seq <= 120; ++seq) {
    const FilterCommand command = Command(seq, seq % 3 == 0 ? 16 : 17);
    ASSERT_EQ(dds.Step(command, &a, kStepTimeout), LinkResult::kOk) << seq;
    ASSERT_EQ(in_process.Step(command, &b, kStepTimeout), LinkResult::kOk) << seq;
    ASSERT_EQ(a.count, b.count);
    for (std::uint32_t i = 0; i < a.count; ++i) {
      const DeviceSample& x = a.samples[i];
      const DeviceSample& y = b.samples[i];
      ASSERT_EQ(x.tick, y.tick);
      ASSERT_EQ(std::memcmp(&x.time_s, &y.time_s, sizeof x.time_s), 0);
      ASSERT_EQ(std::memcmp(&x.p_m, &y.p_m, sizeof x.p_m), 0) << "tick " << x.tick;
      ASSERT_EQ(std::memcmp(&x.v_mps, &y.v_mps, sizeof x.v_mps), 0) << "tick " << x.tick;
      ASSERT_EQ(std::memcmp(&x.a_mps2, &y.a_mps2, sizeof x.a_mps2), 0) << "tick " << x.tick;
      ASSERT_EQ(std::memcmp(&x.measured_p_m, &y.measured_p_m, sizeof x.measured_p_m), 0);
      ASSERT_EQ(std::memcmp(x.force_n.data(), y.force_n.data(), sizeof x.force_n), 0)
          << "tick " << x.tick;
      ASSERT_EQ(std::memcmp(&x.u_user_mps2, &y.u_user_mps2, sizeof x.u_user_mps2), 0);
      ASSERT_EQ(x.accepted, y.accepted);
      ASSERT_EQ(x.mode, y.mode);
      ASSERT_EQ(x.faults, y.faults);
      force_seen = std::max(force_seen, std::abs(x.force_n[0]));
      ++compared;
    }
  }
  EXPECT_EQ(compared, 40 * 16 + 80 * 17);
  EXPECT_GT(force_seen, 0.0) << "the participant never pushed: the comparison proves little";
  const auto status = device->Stop();
  EXPECT_TRUE(status.Succeeded()) << status.Describe();
}

}  // namespace
}  // namespace hsc::device
