#include "hsc/storage/device_chunk_codec.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <vector>

#include "hsc/storage/storage_error.hpp"
#include "storage_fixture.hpp"

namespace hsc::storage {
namespace {

using namespace hsc::storage::testing;

std::vector<core::DeviceSample> Samples(std::int64_t first, std::int64_t n) {
  std::vector<core::DeviceSample> samples;
  for (std::int64_t i = first; i < first + n; ++i) samples.push_back(MakeDeviceSample(3, i));
  return samples;
}

void ExpectSame(const std::vector<core::DeviceSample>& a,
                const std::vector<core::DeviceSample>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(a[i].time_s, b[i].time_s, 1e-6) << i;  // float32 offsets within a chunk
    EXPECT_EQ(a[i].p_m, b[i].p_m) << i;
    EXPECT_EQ(a[i].v_mps, b[i].v_mps) << i;
    EXPECT_EQ(a[i].a_mps2, b[i].a_mps2) << i;
    EXPECT_EQ(a[i].force_n, b[i].force_n) << i;
    EXPECT_EQ(a[i].u_user_mps2, b[i].u_user_mps2) << i;
    EXPECT_EQ(a[i].mode, b[i].mode) << i;
    EXPECT_EQ(a[i].faults, b[i].faults) << i;
  }
}

float FloatAt(const DeviceSampleChunk& chunk, std::size_t column, std::size_t i) {
  float value = 0;
  std::memcpy(&value, chunk.data.data() + (column * static_cast<std::size_t>(chunk.count) + i) * 4,
              4);
  return value;
}

TEST(DeviceChunkCodec, RawChunkFollowsTheDocumentedColumnLayout) {
  const auto samples = Samples(29000, 1000);
  const DeviceSampleChunk chunk = EncodeDeviceChunk(samples, DeviceEncoding::kRawFloat32);
  ASSERT_EQ(chunk.data.size(), 1000u * 7 * 4);
  EXPECT_EQ(chunk.t0_s, samples.front().time_s);
  // Sample 10's force is the 11th float of the fifth column; its flags the 11th of the seventh.
  EXPECT_EQ(FloatAt(chunk, 4, 10), samples[10].force_n[0]);
  std::uint32_t flags = 0;
  std::memcpy(&flags, chunk.data.data() + (6 * 1000 + 10) * 4, 4);
  EXPECT_EQ(flags, (static_cast<std::uint32_t>(samples[10].mode) << 24) | samples[10].faults);
  ExpectSame(DecodeDeviceChunk(chunk), samples);
}

// storage/README.md's layout, member by member, from a sample with every member set: the time
// as its offset from t0_s, the doubles narrowed to float32, the force along x, mode and faults
// in one u32; the members not stored are not in the chunk and come back at their defaults.
TEST(DeviceChunkCodec, EachColumnHoldsItsMemberAsStoredAndOnlyThoseComeBack) {
  core::DeviceSample a;
  a.tick = 41;
  a.time_s = 12.5;
  a.p_m = 0.1;  // not a float32: narrowed
  a.v_mps = -0.2;
  a.a_mps2 = 3.0;
  a.measured_p_m = 0.099;
  a.force_n = {-7.25, 1.5, 2.5};
  a.cart_pos_m = 0.4;
  a.cart_vel_mps = -0.8;
  a.cart_acc_mps2 = 12.0;
  a.u_user_mps2 = 0.3;
  a.accepted = false;
  a.mode = core::DeviceMode::kSafeHold;
  a.filter_mode = core::FilterMode::kTrial;
  a.rehome_done = true;
  a.faults = core::kFaultWatchdog | core::kFaultShutdown | 0xAB000000U;  // bits 24-31 not kept
  a.command_seq = 9;
  core::DeviceSample b = a;
  b.time_s = 12.75;
  const DeviceSampleChunk chunk =
      EncodeDeviceChunk(std::vector<core::DeviceSample>{a, b}, DeviceEncoding::kRawFloat32);
  ASSERT_EQ(chunk.data.size(), 2u * 7 * 4);
  EXPECT_EQ(chunk.t0_s, 12.5);
  EXPECT_EQ(FloatAt(chunk, 0, 0), 0.0F);
  EXPECT_EQ(FloatAt(chunk, 0, 1), 0.25F);
  EXPECT_EQ(FloatAt(chunk, 1, 1), 0.1F);
  EXPECT_EQ(FloatAt(chunk, 2, 1), -0.2F);
  EXPECT_EQ(FloatAt(chunk, 3, 1), 3.0F);
  EXPECT_EQ(FloatAt(chunk, 4, 1), -7.25F);
  EXPECT_EQ(FloatAt(chunk, 5, 1), 0.3F);
  std::uint32_t flags = 0;
  std::memcpy(&flags, chunk.data.data() + (6 * 2 + 1) * 4, 4);
  EXPECT_EQ(flags, 0x02000101U);

  const std::vector<core::DeviceSample> back = DecodeDeviceChunk(chunk);
  ASSERT_EQ(back.size(), 2u);
  const core::DeviceSample& got = back[1];
  const core::DeviceSample none;
  EXPECT_EQ(got.time_s, 12.75);
  EXPECT_EQ(got.p_m, static_cast<double>(0.1F));
  EXPECT_EQ(got.v_mps, static_cast<double>(-0.2F));
  EXPECT_EQ(got.a_mps2, 3.0);
  EXPECT_EQ(got.force_n, (std::array<double, 3>{-7.25, 0.0, 0.0}));
  EXPECT_EQ(got.u_user_mps2, static_cast<double>(0.3F));
  EXPECT_EQ(got.mode, core::DeviceMode::kSafeHold);
  EXPECT_EQ(got.faults, core::kFaultWatchdog | core::kFaultShutdown);
  EXPECT_EQ(got.tick, none.tick);
  EXPECT_EQ(got.measured_p_m, none.measured_p_m);
  EXPECT_EQ(got.cart_pos_m, none.cart_pos_m);
  EXPECT_EQ(got.cart_vel_mps, none.cart_vel_mps);
  EXPECT_EQ(got.cart_acc_mps2, none.cart_acc_mps2);
  EXPECT_EQ(got.accepted, none.accepted);
  EXPECT_EQ(got.filter_mode, none.filter_mode);
  EXPECT_EQ(got.rehome_done, none.rehome_done);
  EXPECT_EQ(got.command_seq, none.command_seq);
}

TEST(DeviceChunkCodec, ZlibChunkDecodesToTheSameSamples) {
  const auto samples = Samples(0, 1000);
  const DeviceSampleChunk chunk = EncodeDeviceChunk(samples, DeviceEncoding::kZlibFloat32);
  EXPECT_EQ(chunk.encoding, DeviceEncoding::kZlibFloat32);
  ExpectSame(DecodeDeviceChunk(chunk), samples);
}

TEST(DeviceChunkCodec, DamagedChunkIsRefused) {
  DeviceSampleChunk chunk = EncodeDeviceChunk(Samples(0, 100), DeviceEncoding::kZlibFloat32);
  chunk.data.resize(chunk.data.size() / 2);
  EXPECT_THROW(DecodeDeviceChunk(chunk), StorageError);
  DeviceSampleChunk raw = EncodeDeviceChunk(Samples(0, 100), DeviceEncoding::kRawFloat32);
  raw.count = 101;
  EXPECT_THROW(DecodeDeviceChunk(raw), StorageError);
  EXPECT_THROW(ParseDeviceEncoding("f64"), StorageError);
  EXPECT_EQ(ParseDeviceEncoding(ToString(DeviceEncoding::kZlibFloat32)),
            DeviceEncoding::kZlibFloat32);
}

TEST(DeviceChunkCodec, EmptyChunkRoundTrips) {
  const DeviceSampleChunk chunk = EncodeDeviceChunk({}, DeviceEncoding::kRawFloat32);
  EXPECT_EQ(chunk.count, 0);
  EXPECT_TRUE(DecodeDeviceChunk(chunk).empty());
}

}  // namespace
}  // namespace hsc::storage
