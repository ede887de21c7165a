#include "hsc/storage/detail/recovery_codec.hpp"

#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "../storage_fixture.hpp"

namespace hsc::storage::detail {
namespace {

using namespace hsc::storage::testing;

TEST(RecoveryCodec, NumbersAreLittleEndianAndReadBackExactly) {
  std::vector<std::uint8_t> bytes;
  Writer w(bytes);
  w.U32(0x01020304U);
  w.U8(0xAB);
  w.U64(0x0102030405060708ULL);
  w.I64(-2);
  w.F64(-0.1);
  w.F32(std::numeric_limits<float>::denorm_min());
  w.Bytes("hsc");
  ASSERT_EQ(bytes.size(), 4u + 1u + 8u + 8u + 8u + 4u + 3u);
  EXPECT_EQ(std::vector<std::uint8_t>(bytes.begin(), bytes.begin() + 4),
            (std::vector<std::uint8_t>{0x04, 0x03, 0x02, 0x01}));
  EXPECT_EQ(bytes[5], 0x08);
  Reader r(bytes);
  EXPECT_EQ(r.U32(), 0x01020304U);
  EXPECT_EQ(r.U8(), 0xAB);
  EXPECT_EQ(r.U64(), 0x0102030405060708ULL);
  EXPECT_EQ(r.I64(), -2);
  EXPECT_EQ(r.F64(), -0.1);
  EXPECT_EQ(r.F32(), std::numeric_limits<float>::denorm_min());
  EXPECT_EQ(r.Text(3), "hsc");
}

TEST(RecoveryCodec, Crc32IsTheStandardCheckValue) {
  const std::string text = "123456789";
  const std::vector<std::uint8_t> bytes(text.begin(), text.end());
  EXPECT_EQ(Crc32(bytes), 0xCBF43926U);  // CRC-32/ISO-HDLC check value
  EXPECT_EQ(Crc32({}), 0U);
}

TEST(RecoveryCodec, SamplesTakeTheirLayoutsBytesAndReadBackWithAbsentOptionals) {
  for (std::int64_t i = 0; i < 5 * 7 * 11; ++i) {  // every combination of absent optionals
    const SampleRecord s = MakeSample(3, i);
    const core::DeviceSample d = MakeDeviceSample(3, i);
    std::vector<std::uint8_t> bytes;
    Writer w(bytes);
    PutSample(w, s);
    ASSERT_EQ(bytes.size(), kSampleBytes);
    PutDeviceSample(w, d);
    ASSERT_EQ(bytes.size(), kSampleBytes + kDeviceBytes);
    Reader r(bytes);
    const SampleRecord back = GetSample(r);
    EXPECT_EQ(back.theta_rad, s.theta_rad) << i;
    EXPECT_EQ(back.handle_force_n, s.handle_force_n) << i;
    EXPECT_EQ(back.accepted, s.accepted) << i;
    EXPECT_EQ(back.u_c_m_s2, s.u_c_m_s2) << i;
    EXPECT_EQ(back.criterion_value, s.criterion_value) << i;
    EXPECT_EQ(back.shadow_accepted, s.shadow_accepted) << i;
    EXPECT_EQ(back.shadow_value, s.shadow_value) << i;
    const core::DeviceSample device = GetDeviceSample(r);
    EXPECT_EQ(device.time_s, d.time_s) << i;
    EXPECT_EQ(device.force_n[0], d.force_n[0]) << i;
    EXPECT_EQ(device.mode, d.mode) << i;
    EXPECT_EQ(device.faults, d.faults) << i;
  }
}

// Format 2's one new bit: u_c absent is bit 5 of the flag byte, after format 1's five, so the 0
// every format-1 file has there reads as present; its f64 slot (the seventh) holds 0 then.
TEST(RecoveryCodec, AnAbsentControllerInputIsBitFiveAndAFormatOneSampleHasItsValue) {
  SampleRecord s = MakeSample(3, 1);
  ASSERT_TRUE(s.u_c_m_s2);
  std::vector<std::uint8_t> present;
  Writer wp(present);
  PutSample(wp, s);
  s.u_c_m_s2.reset();
  std::vector<std::uint8_t> absent;
  Writer wa(absent);
  PutSample(wa, s);
  ASSERT_EQ(absent.size(), kSampleBytes);
  EXPECT_EQ(present.back() & 0x20, 0);
  EXPECT_EQ(absent.back(), present.back() | 0x20);
  for (std::size_t b = 6 * 8; b < 7 * 8; ++b) EXPECT_EQ(absent[b], 0) << b;
  Reader ra(absent);
  EXPECT_FALSE(GetSample(ra).u_c_m_s2);
  // The bytes of a format-1 program: bit 5 was never set.
  Reader rp(present);
  EXPECT_EQ(GetSample(rp).u_c_m_s2, MakeSample(3, 1).u_c_m_s2);
}

// Format version 1's device sample, written out by hand (storage/README.md, "Recovery files"):
// f64 t_s, f32 position, velocity, acceleration, force, u_user, u32 flags (mode << 24 | faults).
// Files written before the device sample was core's record hold these bytes, and read back.
TEST(RecoveryCodec, DeviceSampleIsVersionOnesThirtyTwoBytes) {
  const std::vector<std::uint8_t> bytes = {
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xE0, 0x3F,  // t_s 0.5
      0x00, 0x00, 0x80, 0x3F,                          // position_m 1.0
      0x00, 0x00, 0x00, 0xC0,                          // velocity_m_s -2.0
      0x00, 0x00, 0x00, 0x3F,                          // acceleration_m_s2 0.5
      0x00, 0x00, 0x80, 0x40,                          // force_n 4.0
      0x00, 0x00, 0x80, 0xBE,                          // u_user_m_s2 -0.25
      0x01, 0x01, 0x00, 0x01,                          // flags: enabled; watchdog, stopping
  };
  ASSERT_EQ(bytes.size(), kDeviceBytes);
  Reader r(bytes);
  const core::DeviceSample d = GetDeviceSample(r);
  EXPECT_EQ(d.time_s, 0.5);
  EXPECT_EQ(d.p_m, 1.0);
  EXPECT_EQ(d.v_mps, -2.0);
  EXPECT_EQ(d.a_mps2, 0.5);
  EXPECT_EQ(d.force_n, (std::array<double, 3>{4.0, 0.0, 0.0}));
  EXPECT_EQ(d.u_user_mps2, -0.25);
  EXPECT_EQ(d.mode, core::DeviceMode::kEnabled);
  EXPECT_EQ(d.faults, core::kFaultWatchdog | core::kFaultShutdown);

  core::DeviceSample live = d;  // members that are not stored change nothing
  live.tick = 500;
  live.measured_p_m = 0.98;
  live.force_n[1] = 3.0;
  live.cart_pos_m = 4.0;
  live.accepted = false;
  live.filter_mode = core::FilterMode::kTrial;
  live.command_seq = 30;
  std::vector<std::uint8_t> out;
  Writer w(out);
  PutDeviceSample(w, live);
  EXPECT_EQ(out, bytes);
}

TEST(RecoveryCodec, OutcomeJsonReadsBackWithAbsentMetrics) {
  TrialOutcome o = MakeOutcome(3);  // no PRA (key divisible by 3)
  o.status = core::TrialStatus::kAborted;
  o.reason = "e-stop";
  o.ended_at = UtcTime(std::chrono::milliseconds(1'780'000'000'250));
  o.actor = {"operator:test", "pressed"};
  const nlohmann::json j = OutcomeJson(o);
  EXPECT_TRUE(j.at("metrics").at("pra").is_null());
  EXPECT_TRUE(j.at("metrics").at("rejected_actions").is_null());
  // A flag and a count are numbers, as the columns hold them.
  EXPECT_TRUE(j.at("metrics").at("success").is_number_float());
  EXPECT_EQ(j.at("metrics").at("success").get<double>(), 0.0);
  EXPECT_EQ(j.at("metrics").at("actions").get<double>(), 900.0);
  EXPECT_EQ(j.at("metrics").at("shadow_rejected_actions").get<double>(), 115.0);
  const TrialOutcome back = OutcomeFromJson(j);
  EXPECT_EQ(back.status, core::TrialStatus::kAborted);
  EXPECT_EQ(back.reason, "e-stop");
  EXPECT_EQ(back.ended_at, o.ended_at);
  ASSERT_TRUE(back.metrics);
  EXPECT_FALSE(back.metrics->success);
  EXPECT_EQ(back.metrics->actions, 900);
  EXPECT_EQ(back.metrics->pra, std::nullopt);
  EXPECT_EQ(back.metrics->rejected_actions, std::nullopt);
  EXPECT_EQ(back.metrics->shadow_pra, o.metrics->shadow_pra);
  EXPECT_EQ(back.metrics->shadow_rejected_actions, 115);
  EXPECT_EQ(back.metrics->ergodic_metric, o.metrics->ergodic_metric);
  EXPECT_EQ(back.timing.tick_jitter_p99_s, o.timing.tick_jitter_p99_s);
  EXPECT_EQ(back.actor.who, "operator:test");
  EXPECT_EQ(back.actor.why, "pressed");
  EXPECT_THROW(OutcomeFromJson(nlohmann::json::object()), nlohmann::json::exception);
}

TEST(RecoveryCodec, AnEndWithoutMetricsHasEveryMetricNullAndReadsBackWithout) {
  TrialOutcome o = MakeOutcome(4);
  o.metrics.reset();
  const nlohmann::json j = OutcomeJson(o);
  ASSERT_EQ(j.at("metrics").size(), kTrialMetricsFields.size());
  for (const auto& [name, value] : j.at("metrics").items()) EXPECT_TRUE(value.is_null()) << name;
  EXPECT_FALSE(OutcomeFromJson(j).metrics);
}

// The end as the program before schema 3 wrote it: no shadow_rejected_actions, which reads as
// not recorded; everything else as it was.
TEST(RecoveryCodec, AnEndOfAnEarlierFileReadsWithTheShadowCountEmpty) {
  const nlohmann::json j = nlohmann::json::parse(R"({
    "actor": {"who": "hsc session run", "why": ""},
    "ended_at": "2026-05-28T20:27:10.500Z",
    "metrics": {"actions": 900.0, "balance_time_s": 0.4, "ergodic_metric": 0.25, "pra": 0.25,
                "rejected_actions": 225.0, "rms_error": 0.626, "shadow_pra": 0.125,
                "success": 1.0, "time_to_success_s": 7.25},
    "reason": "", "status": "complete",
    "timing": {"device_round_trip_p99_s": null, "overruns": 0.0, "tick_jitter_max_s": 0.0011,
               "tick_jitter_p99_s": 0.00025, "tick_period_mean_s": 0.016666666666666666,
               "ticks": 1800.0}})");
  const TrialOutcome o = OutcomeFromJson(j);
  EXPECT_EQ(o.status, core::TrialStatus::kComplete);
  EXPECT_EQ(o.ended_at, base::ParseUtc("2026-05-28T20:27:10.500Z"));
  ASSERT_TRUE(o.metrics);
  EXPECT_TRUE(o.metrics->success);
  EXPECT_EQ(o.metrics->time_to_success_s, 7.25);
  EXPECT_EQ(o.metrics->balance_time_s, 0.4);
  EXPECT_EQ(o.metrics->rms_error, 0.626);
  EXPECT_EQ(o.metrics->ergodic_metric, 0.25);
  EXPECT_EQ(o.metrics->pra, 0.25);
  EXPECT_EQ(o.metrics->shadow_pra, 0.125);
  EXPECT_EQ(o.metrics->actions, 900);
  EXPECT_EQ(o.metrics->rejected_actions, 225);
  EXPECT_FALSE(o.metrics->shadow_rejected_actions);
  EXPECT_EQ(o.timing.ticks, 1800.0);
  EXPECT_FALSE(o.timing.device_round_trip_p99_s);
}

TEST(RecoveryCodec, MetricsThatAreNotWholeOrAFieldOfFormatOneThatIsMissingAreRefused) {
  nlohmann::json j = OutcomeJson(MakeOutcome(4));
  j["metrics"]["rms_error"] = nullptr;  // the others are there: not a whole record
  try {
    OutcomeFromJson(j);
    ADD_FAILURE() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("field rms_error is empty"), std::string::npos)
        << e.what();
  }
  nlohmann::json missing = OutcomeJson(MakeOutcome(4));
  missing["timing"].erase("overruns");  // of schema 1: every format-1 file has it
  EXPECT_THROW(OutcomeFromJson(missing), nlohmann::json::exception);
}

// The trial's key and row as the hand-written metadata of format 1 had them: the same keys and
// value types, so that files of either program read in the other.
TEST(RecoveryCodec, TheTrialKeyAndRowHaveTheKeysAndTypesFormatOneWrote) {
  TrialRecord t = MakeTrial(3, 2, 5, 2);
  t.started_at = UtcTime(std::chrono::milliseconds(1'780'000'000'125));
  EXPECT_EQ(TrialFieldsJson(kTrialKeyFields, t),
            nlohmann::json::parse(
                R"({"session_id": 3, "set_number": 2, "trial_number": 5, "attempt": 2})"));
  EXPECT_EQ(TrialFieldsJson(kRowFields, t),
            nlohmann::json::parse(R"({"assistance": "mig", "shadow_criterion": "mig",
              "parameters_json": "{\"t_s\": 0.0166667, \"duration_s\": 30, \"dead_band_m_s2\": 0.5}",
              "started_at": "2026-05-28T20:26:40.125Z"})"));
  TrialRecord back;
  TrialFieldsFromJson(kTrialKeyFields, TrialFieldsJson(kTrialKeyFields, t), back);
  TrialFieldsFromJson(kRowFields, TrialFieldsJson(kRowFields, t), back);
  EXPECT_EQ(back.session_id, 3);
  EXPECT_EQ(back.set_number, 2);
  EXPECT_EQ(back.trial_number, 5);
  EXPECT_EQ(back.attempt, 2);
  EXPECT_EQ(back.assistance, "mig");
  EXPECT_EQ(back.shadow_criterion, "mig");
  EXPECT_EQ(back.parameters_json, t.parameters_json);
  EXPECT_EQ(back.started_at, t.started_at);
  EXPECT_THROW(
      TrialFieldsFromJson(kTrialKeyFields, nlohmann::json::parse(R"({"session_id": 3})"), back),
      nlohmann::json::exception);
}

}  // namespace
}  // namespace hsc::storage::detail
