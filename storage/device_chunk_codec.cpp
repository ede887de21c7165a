#include "hsc/storage/device_chunk_codec.hpp"

#include <zlib.h>

#include <bit>
#include <cstring>
#include <type_traits>

#include "hsc/storage/record_fields.hpp"
#include "hsc/storage/storage_error.hpp"

namespace hsc::storage {

namespace {

// One float32 column per field of the device sample's table (ARCHITECTURE §5,
// record_fields.hpp), in table order: the double (the time) as its offset from the chunk's t0_s,
// a float as it is, an integer's bits as they are (never through a float register).
constexpr std::size_t kColumns = kDeviceSampleFields.size();
static_assert(std::endian::native == std::endian::little, "the BLOB layout is little-endian");

void PutFloat(std::uint8_t* at, float value) {
  std::memcpy(at, &value, sizeof value);
}

float GetFloat(const std::uint8_t* at) {
  float value = 0.0F;
  std::memcpy(&value, at, sizeof value);
  return value;
}

}  // namespace

const char* ToString(DeviceEncoding encoding) {
  return encoding == DeviceEncoding::kZlibFloat32 ? "zlib-f32le" : "f32le";
}

DeviceEncoding ParseDeviceEncoding(const std::string& text) {
  if (text == "f32le") return DeviceEncoding::kRawFloat32;
  if (text == "zlib-f32le") return DeviceEncoding::kZlibFloat32;
  throw StorageError("device sample encoding \"" + text +
                     "\" is unknown; expected f32le or zlib-f32le");
}

DeviceSampleChunk EncodeDeviceChunk(std::span<const core::DeviceSample> samples,
                                    DeviceEncoding encoding) {
  DeviceSampleChunk chunk;
  chunk.encoding = encoding;
  chunk.count = static_cast<std::int64_t>(samples.size());
  chunk.t0_s = samples.empty() ? 0.0 : samples.front().time_s;
  const std::size_t n = samples.size();
  std::vector<std::uint8_t> raw(n * kColumns * sizeof(float));
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t c = 0; c < kColumns; ++c) {
      std::uint8_t* at = raw.data() + (c * n + i) * sizeof(float);
      VisitField(kDeviceSampleFields[c], samples[i], [&](const auto& v) {
        using T = std::remove_cvref_t<decltype(v)>;
        if constexpr (std::is_same_v<T, double>) {
          PutFloat(at, static_cast<float>(v - chunk.t0_s));
        } else if constexpr (std::is_same_v<T, float>) {
          PutFloat(at, v);
        } else if constexpr (std::is_same_v<T, std::uint32_t>) {
          std::memcpy(at, &v, sizeof v);
        }
      });
    }
  }
  if (encoding == DeviceEncoding::kRawFloat32) {
    chunk.data = std::move(raw);
    return chunk;
  }
  uLongf size = compressBound(static_cast<uLong>(raw.size()));
  chunk.data.resize(size);
  // Level 1: the 1 kHz stream is mostly smooth; speed matters more than the last few percent.
  const int rc = compress2(chunk.data.data(), &size, raw.data(), static_cast<uLong>(raw.size()), 1);
  if (rc != Z_OK)
    throw StorageError("zlib could not compress a device sample chunk (code " + std::to_string(rc) +
                       ")");
  chunk.data.resize(size);
  return chunk;
}

std::vector<core::DeviceSample> DecodeDeviceChunk(const DeviceSampleChunk& chunk) {
  if (chunk.count < 0) {
    throw StorageError("device sample chunk has a negative count " + std::to_string(chunk.count));
  }
  const auto n = static_cast<std::size_t>(chunk.count);
  const std::size_t expected = n * kColumns * sizeof(float);
  std::vector<std::uint8_t> inflated;
  const std::vector<std::uint8_t>* raw = &chunk.data;
  if (chunk.encoding == DeviceEncoding::kZlibFloat32) {
    inflated.resize(expected);
    uLongf size = static_cast<uLongf>(expected);
    const int rc = uncompress(inflated.data(), &size, chunk.data.data(),
                              static_cast<uLong>(chunk.data.size()));
    if (rc != Z_OK || size != expected) {
      throw StorageError("device sample chunk at t0 " + std::to_string(chunk.t0_s) +
                         " s does not inflate to " + std::to_string(chunk.count) +
                         " samples (zlib code " + std::to_string(rc) + ")");
    }
    raw = &inflated;
  }
  if (raw->size() != expected) {
    throw StorageError("device sample chunk at t0 " + std::to_string(chunk.t0_s) + " s holds " +
                       std::to_string(raw->size()) + " bytes; expected " +
                       std::to_string(expected) + " for " + std::to_string(chunk.count) +
                       " samples");
  }
  std::vector<core::DeviceSample> samples(n);
  const std::uint8_t* data = raw->data();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t c = 0; c < kColumns; ++c) {
      const std::uint8_t* at = data + (c * n + i) * sizeof(float);
      VisitField(kDeviceSampleFields[c], samples[i], [&](auto& v) {
        using T = std::remove_cvref_t<decltype(v)>;
        if constexpr (std::is_same_v<T, double>) {
          v = chunk.t0_s + static_cast<double>(GetFloat(at));
        } else if constexpr (std::is_same_v<T, float>) {
          v = GetFloat(at);
        } else if constexpr (std::is_same_v<T, std::uint32_t>) {
          std::memcpy(&v, at, sizeof v);
        }
      });
    }
  }
  return samples;
}

}  // namespace hsc::storage
