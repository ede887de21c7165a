#include "hsc/storage/detail/recovery_codec.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <limits>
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
  for (std::int64_t i = 0; i < 35; ++i) {  // every combination of absent optionals
    const SampleRecord s = MakeSample(3, i);
    const DeviceSample d = MakeDeviceSample(3, i);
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
    EXPECT_EQ(back.criterion_value, s.criterion_value) << i;
    EXPECT_EQ(back.shadow_accepted, s.shadow_accepted) << i;
    EXPECT_EQ(back.shadow_value, s.shadow_value) << i;
    const DeviceSample device = GetDeviceSample(r);
    EXPECT_EQ(device.t_s, d.t_s) << i;
    EXPECT_EQ(device.force_n, d.force_n) << i;
    EXPECT_EQ(device.flags, d.flags) << i;
  }
}

TEST(RecoveryCodec, OutcomeJsonReadsBackWithAbsentMetrics) {
  TrialOutcome o = MakeOutcome(3);  // no PRA (key divisible by 3)
  o.status = core::TrialStatus::kAborted;
  o.reason = "e-stop";
  o.ended_at = UtcTime(std::chrono::milliseconds(1'780'000'000'250));
  o.actor = {"operator:test", "pressed"};
  const nlohmann::json j = OutcomeJson(o);
  EXPECT_TRUE(j.at("metrics").at("pra").is_null());
  const TrialOutcome back = OutcomeFromJson(j);
  EXPECT_EQ(back.status, core::TrialStatus::kAborted);
  EXPECT_EQ(back.reason, "e-stop");
  EXPECT_EQ(back.ended_at, o.ended_at);
  EXPECT_EQ(back.metrics.pra, std::nullopt);
  EXPECT_EQ(back.metrics.shadow_pra, o.metrics.shadow_pra);
  EXPECT_EQ(back.timing.tick_jitter_p99_s, o.timing.tick_jitter_p99_s);
  EXPECT_EQ(back.actor.who, "operator:test");
  EXPECT_EQ(back.actor.why, "pressed");
  EXPECT_THROW(OutcomeFromJson(nlohmann::json::object()), nlohmann::json::exception);
}

}  // namespace
}  // namespace hsc::storage::detail
