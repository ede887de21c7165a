#include "hsc/storage/device_chunk_codec.hpp"

#include <gtest/gtest.h>

#include <cstring>

#include "hsc/storage/storage_error.hpp"
#include "storage_fixture.hpp"

namespace hsc::storage {
namespace {

using namespace hsc::storage::testing;

std::vector<DeviceSample> Samples(std::int64_t first, std::int64_t n) {
  std::vector<DeviceSample> samples;
  for (std::int64_t i = first; i < first + n; ++i) samples.push_back(MakeDeviceSample(3, i));
  return samples;
}

void ExpectSame(const std::vector<DeviceSample>& a, const std::vector<DeviceSample>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(a[i].t_s, b[i].t_s, 1e-6) << i;  // float32 offsets within a chunk
    EXPECT_EQ(a[i].position_m, b[i].position_m) << i;
    EXPECT_EQ(a[i].velocity_m_s, b[i].velocity_m_s) << i;
    EXPECT_EQ(a[i].acceleration_m_s2, b[i].acceleration_m_s2) << i;
    EXPECT_EQ(a[i].force_n, b[i].force_n) << i;
    EXPECT_EQ(a[i].u_user_m_s2, b[i].u_user_m_s2) << i;
    EXPECT_EQ(a[i].flags, b[i].flags) << i;
  }
}

TEST(DeviceChunkCodec, RawChunkFollowsTheDocumentedColumnLayout) {
  const auto samples = Samples(29000, 1000);
  const DeviceSampleChunk chunk = EncodeDeviceChunk(samples, DeviceEncoding::kRawFloat32);
  ASSERT_EQ(chunk.data.size(), 1000u * 7 * 4);
  EXPECT_EQ(chunk.t0_s, samples.front().t_s);
  // Sample 10's force is the 11th float of the fifth column; its flags the 11th of the seventh.
  float force = 0;
  std::memcpy(&force, chunk.data.data() + (4 * 1000 + 10) * 4, 4);
  EXPECT_EQ(force, samples[10].force_n);
  std::uint32_t flags = 0;
  std::memcpy(&flags, chunk.data.data() + (6 * 1000 + 10) * 4, 4);
  EXPECT_EQ(flags, samples[10].flags);
  ExpectSame(DecodeDeviceChunk(chunk), samples);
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
