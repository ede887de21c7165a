#include "hsc/device/dds/idl_conversions.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <random>
#include <string>

#include "device_topicsPubSubTypes.h"

namespace hsc::device {
namespace {

// Sends `in` through the generated CDR serializer and back, as the wire does.
template <class PubSubType, class Idl>
Idl ThroughCdr(Idl& in) {
  PubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&in)());
  EXPECT_TRUE(type.serialize(&in, &payload));
  Idl out;
  EXPECT_TRUE(type.deserialize(&payload, &out));
  return out;
}

bool SameBits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

DeviceSample RandomSample(std::mt19937_64& rng, std::int64_t tick) {
  std::uniform_real_distribution<double> value(-1e3, 1e3);
  DeviceSample s;
  s.tick = tick;
  s.time_s = value(rng);
  s.p_m = value(rng);
  s.v_mps = value(rng);
  s.a_mps2 = value(rng);
  s.measured_p_m = value(rng);
  s.force_n = {value(rng), value(rng), value(rng)};
  s.cart_pos_m = value(rng);
  s.cart_vel_mps = value(rng);
  s.cart_acc_mps2 = value(rng);
  s.u_user_mps2 = value(rng);
  s.accepted = (rng() & 1u) != 0;
  s.mode = static_cast<DeviceMode>(rng() % 3);
  s.filter_mode = static_cast<FilterMode>(rng() % 3);
  s.rehome_done = (rng() & 1u) != 0;
  s.faults = static_cast<std::uint32_t>(rng());
  s.command_seq = (static_cast<std::uint64_t>(rng()) << 32) | rng();
  return s;
}

void ExpectSameSample(const DeviceSample& a, const DeviceSample& b) {
  EXPECT_EQ(a.tick, b.tick);
  for (auto [x, y] : {std::pair{a.time_s, b.time_s},
                      {a.p_m, b.p_m},
                      {a.v_mps, b.v_mps},
                      {a.a_mps2, b.a_mps2},
                      {a.measured_p_m, b.measured_p_m},
                      {a.force_n[0], b.force_n[0]},
                      {a.force_n[1], b.force_n[1]},
                      {a.force_n[2], b.force_n[2]},
                      {a.cart_pos_m, b.cart_pos_m},
                      {a.cart_vel_mps, b.cart_vel_mps},
                      {a.cart_acc_mps2, b.cart_acc_mps2},
                      {a.u_user_mps2, b.u_user_mps2}}) {
    EXPECT_TRUE(SameBits(x, y)) << x << " vs " << y;
  }
  EXPECT_EQ(a.accepted, b.accepted);
  EXPECT_EQ(a.mode, b.mode);
  EXPECT_EQ(a.filter_mode, b.filter_mode);
  EXPECT_EQ(a.rehome_done, b.rehome_done);
  EXPECT_EQ(a.command_seq, b.command_seq);
  EXPECT_EQ(a.faults, b.faults);
}

TEST(IdlConversions, SampleBatchSurvivesTheWireBitForBit) {
  std::mt19937_64 rng(7);
  DeviceSampleBatch in;
  in.seq = 0xfedcba9876543210ull;
  in.incarnation_id = 0x0123456789abcdefull;
  in.count = 17;
  for (std::uint32_t i = 0; i < in.count; ++i) in.samples[i] = RandomSample(rng, 1000 + i);

  idl::DeviceSamples wire;
  ToIdl(in, wire);
  ASSERT_EQ(wire.samples().size(), 17u);
  const idl::DeviceSamples received = ThroughCdr<idl::DeviceSamplesPubSubType>(wire);
  DeviceSampleBatch out;
  ASSERT_EQ(FromIdl(received, out), WireError::kOk);
  EXPECT_EQ(out.seq, in.seq);
  EXPECT_EQ(out.incarnation_id, in.incarnation_id);
  ASSERT_EQ(out.count, in.count);
  for (std::uint32_t i = 0; i < in.count; ++i) ExpectSameSample(out.samples[i], in.samples[i]);
}

TEST(IdlConversions, ABatchShorterThanTheLastOneShrinksTheWireSequence) {
  DeviceSampleBatch in;
  in.count = 17;
  idl::DeviceSamples wire;
  ToIdl(in, wire);
  in.count = 16;
  ToIdl(in, wire);
  EXPECT_EQ(wire.samples().size(), 16u);
}

TEST(IdlConversions, FilterCommandSurvivesTheWire) {
  FilterCommand in;
  in.seq = 42;
  in.mode = FilterMode::kRehome;
  in.trial_id = 9;
  in.action = core::FilterAction::kReplace;
  in.u_applied_mps2 = -7.25;
  in.ticks_to_advance = 17;
  in.task_state.trial_time_s = 12.5;
  in.task_state.x << 3.0, -0.25, 4.5, 1.0 / 3.0;
  idl::FilterCommand wire;
  ToIdl(in, wire);
  const idl::FilterCommand received = ThroughCdr<idl::FilterCommandPubSubType>(wire);
  FilterCommand out;
  ASSERT_EQ(FromIdl(received, out), WireError::kOk);
  EXPECT_EQ(out.seq, 42u);
  EXPECT_EQ(out.mode, FilterMode::kRehome);
  EXPECT_EQ(out.trial_id, 9u);
  EXPECT_EQ(out.action, core::FilterAction::kReplace);
  EXPECT_EQ(out.u_applied_mps2, -7.25);
  EXPECT_EQ(out.ticks_to_advance, 17u);
  EXPECT_EQ(out.task_state.trial_time_s, 12.5);
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(SameBits(out.task_state.x(i), in.task_state.x(i)));
}

TEST(IdlConversions, FilterCommandWithAnUnknownDecisionIsRefused) {
  FilterCommand in;
  idl::FilterCommand wire;
  ToIdl(in, wire);
  wire.action(4);
  FilterCommand out;
  EXPECT_EQ(FromIdl(wire, out), WireError::kBadEnum);
  wire.action(3);
  EXPECT_EQ(FromIdl(wire, out), WireError::kOk);
  EXPECT_EQ(out.action, core::FilterAction::kReplace);
}

TEST(IdlConversions, DeviceControlKeepsItsParticipantSpecAndLimits) {
  DeviceControl in;
  in.command_id = 77;
  in.kind = ControlKind::kSetParticipantModel;
  in.inertia_kg = 2.5;
  in.limits = {-0.4, 0.3, 0.8, 50.0};
  in.arm_mass_kg = 3.25;
  in.shoulder_m = {0.02, -0.27, 0.01};
  const std::string spec = "synthetic:skill=0.7,seed=12";
  std::memcpy(in.participant_spec.data(), spec.data(), spec.size());
  idl::DeviceControl wire;
  ToIdl(in, wire);
  const idl::DeviceControl received = ThroughCdr<idl::DeviceControlPubSubType>(wire);
  DeviceControl out;
  ASSERT_EQ(FromIdl(received, out), WireError::kOk);
  EXPECT_EQ(out.command_id, 77u);
  EXPECT_EQ(out.kind, ControlKind::kSetParticipantModel);
  EXPECT_EQ(out.inertia_kg, 2.5);
  EXPECT_EQ(out.limits.x_min_m, -0.4);
  EXPECT_EQ(out.limits.x_max_m, 0.3);
  EXPECT_EQ(out.limits.max_speed_mps, 0.8);
  EXPECT_EQ(out.limits.max_force_n, 50.0);
  EXPECT_EQ(std::string(out.participant_spec.data()), spec);
  EXPECT_EQ(out.arm_mass_kg, 3.25);
  EXPECT_EQ(out.shoulder_m, in.shoulder_m);
}

TEST(IdlConversions, AFullLengthParticipantSpecStaysTerminated) {
  DeviceControl in;
  in.participant_spec.fill('a');  // no terminator: the plain array is full
  idl::DeviceControl wire;
  ToIdl(in, wire);
  EXPECT_EQ(wire.participant_spec().size(), 255u);
  DeviceControl out;
  ASSERT_EQ(FromIdl(wire, out), WireError::kOk);
  EXPECT_EQ(std::string(out.participant_spec.data()), std::string(255, 'a'));
}

TEST(IdlConversions, DeviceStatusSurvivesTheWire) {
  DeviceStatus in;
  in.incarnation_id = 5;
  in.mode = DeviceMode::kSafeHold;
  in.latched_faults = kFaultWatchdog | kFaultEStop;
  in.last_acked_command_id = 11;
  in.last_command_ok = false;
  const std::string reason = "unknown DeviceControl kind 42";
  std::memcpy(in.last_command_reason.data(), reason.data(), reason.size());
  in.ticks = 123456;
  in.overruns = 3;
  in.period_error_p50_s = 1e-5;
  in.period_error_p99_s = 2e-4;
  in.period_error_max_s = 1e-3;
  in.sched_fifo_granted = true;
  in.mlockall_granted = false;
  in.commands_ignored = 4;
  in.sensor_faults = 6;
  const std::string fault = "watchdog: no valid command for 100 ms";
  std::memcpy(in.fault_reason.data(), fault.data(), fault.size());
  in.samples_dropped = 8;
  in.arm_mass_kg = 3.5;
  in.inertia_kg = 6.0;
  in.shoulder_m = {0.01, -0.28, 0.03};
  in.limits = {-0.35, 0.4, 0.9, 55.0};
  in.zero_count = 2;
  in.zero_ticks_left = 37;
  in.force_offset_n = {0.4, -0.2, 1.5};
  idl::DeviceStatus wire;
  ToIdl(in, wire);
  const idl::DeviceStatus received = ThroughCdr<idl::DeviceStatusPubSubType>(wire);
  DeviceStatus out;
  ASSERT_EQ(FromIdl(received, out), WireError::kOk);
  EXPECT_EQ(out.incarnation_id, 5u);
  EXPECT_EQ(out.mode, DeviceMode::kSafeHold);
  EXPECT_EQ(out.latched_faults, kFaultWatchdog | kFaultEStop);
  EXPECT_EQ(out.last_acked_command_id, 11u);
  EXPECT_FALSE(out.last_command_ok);
  EXPECT_EQ(std::string(out.last_command_reason.data()), reason);
  EXPECT_EQ(out.ticks, 123456u);
  EXPECT_EQ(out.overruns, 3u);
  EXPECT_EQ(out.period_error_p50_s, 1e-5);
  EXPECT_EQ(out.period_error_p99_s, 2e-4);
  EXPECT_EQ(out.period_error_max_s, 1e-3);
  EXPECT_TRUE(out.sched_fifo_granted);
  EXPECT_FALSE(out.mlockall_granted);
  EXPECT_EQ(out.commands_ignored, 4u);
  EXPECT_EQ(out.arm_mass_kg, 3.5);
  EXPECT_EQ(out.inertia_kg, 6.0);
  EXPECT_EQ(out.shoulder_m, in.shoulder_m);
  EXPECT_EQ(out.limits.x_min_m, -0.35);
  EXPECT_EQ(out.limits.x_max_m, 0.4);
  EXPECT_EQ(out.limits.max_speed_mps, 0.9);
  EXPECT_EQ(out.limits.max_force_n, 55.0);
  EXPECT_EQ(out.zero_count, 2u);
  EXPECT_EQ(out.zero_ticks_left, 37u);
  EXPECT_EQ(out.force_offset_n, in.force_offset_n);
  EXPECT_EQ(out.sensor_faults, 6u);
  EXPECT_EQ(std::string(out.fault_reason.data()), fault);
  EXPECT_EQ(out.samples_dropped, 8u);
}

// The device reuses one wire object: a later, shorter (here empty) reason must replace an
// earlier one on the wire, not leave its text behind (a successful Enable once carried an earlier
// refusal's reason).
TEST(IdlConversionsFaults, AShorterReasonReplacesTheLongerOneBeforeItOnTheWire) {
  idl::DeviceStatus wire;
  DeviceStatus refused;
  const std::string reason = "set shoulder: expected finite values";
  std::memcpy(refused.last_command_reason.data(), reason.data(), reason.size());
  ToIdl(refused, wire);
  DeviceStatus accepted;
  accepted.last_command_ok = true;
  ToIdl(accepted, wire);
  const idl::DeviceStatus received = ThroughCdr<idl::DeviceStatusPubSubType>(wire);
  DeviceStatus out;
  ASSERT_EQ(FromIdl(received, out), WireError::kOk);
  EXPECT_TRUE(out.last_command_ok);
  EXPECT_STREQ(out.last_command_reason.data(), "");
  DeviceStatus shorter;
  std::memcpy(shorter.fault_reason.data(), "e-stop", 6);
  refused.fault_reason = refused.last_command_reason;
  ToIdl(refused, wire);
  ToIdl(shorter, wire);
  ASSERT_EQ(FromIdl(ThroughCdr<idl::DeviceStatusPubSubType>(wire), out), WireError::kOk);
  EXPECT_STREQ(out.fault_reason.data(), "e-stop");
}

// Every struct of the IDL is @final: the wire representation (plain CDR, XCDR1) is pinned for
// other vendors' IDL compilers, whose default may be appendable.
TEST(IdlFile, EveryStructIsMarkedFinal) {
  std::ifstream in(std::string(HSC_SOURCE_DIR) + "/device/dds/device_topics.idl");
  ASSERT_TRUE(in) << "device_topics.idl not found";
  std::string line;
  std::string previous;
  int structs = 0;
  while (std::getline(in, line)) {
    if (line.rfind("struct ", 0) == 0) {
      ++structs;
      EXPECT_EQ(previous, "@final") << line;
    }
    previous = line;
  }
  EXPECT_EQ(structs, 8);
}

TEST(IdlConversions, UnknownModeOctetsAreRefused) {
  idl::FilterCommand command;
  command.mode(3);
  FilterCommand plain_command;
  EXPECT_EQ(FromIdl(command, plain_command), WireError::kBadEnum);

  idl::DeviceStatus status;
  status.mode(200);
  DeviceStatus plain_status;
  EXPECT_EQ(FromIdl(status, plain_status), WireError::kBadEnum);

  idl::DeviceSamples samples;
  samples.samples().resize(2);
  samples.samples()[1].filter_mode(9);
  DeviceSampleBatch batch;
  EXPECT_EQ(FromIdl(samples, batch), WireError::kBadEnum);
}

TEST(IdlConversions, AnOverlongBatchIsRefused) {
  idl::DeviceSamples samples;
  samples.samples().resize(kMaxSamplesPerBatch + 1);
  DeviceSampleBatch batch;
  EXPECT_EQ(FromIdl(samples, batch), WireError::kTooManySamples);
}

TEST(IdlConversions, UnknownControlKindsPassThroughForTheDeviceToRefuse) {
  idl::DeviceControl wire;
  wire.command_id(3);
  wire.kind(42);
  DeviceControl out;
  ASSERT_EQ(FromIdl(wire, out), WireError::kOk);
  EXPECT_EQ(static_cast<int>(out.kind), 42);
  EXPECT_FALSE(IsKnownControlKind(42));
  EXPECT_FALSE(IsKnownControlKind(11));
  for (int kind = 0; kind <= 10; ++kind)
    EXPECT_TRUE(IsKnownControlKind(static_cast<std::uint8_t>(kind)));
}

}  // namespace
}  // namespace hsc::device
