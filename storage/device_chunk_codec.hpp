#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "hsc/core/records/device_sample.hpp"
#include "hsc/storage/records.hpp"

namespace hsc::storage {

/// A batch of 1 kHz device samples as stored in one `device_samples` row. The BLOB holds seven
/// little-endian float32 arrays of `count` values each, one after the other, the columns of
/// kDeviceSampleFields (record_fields.hpp): t − t0_s (s), position (m), velocity (m/s),
/// acceleration (m/s²), force (N), u_user (m/s²), flags (the uint32 bits stored as they are).
/// kZlibFloat32 deflates those bytes (zlib format).
struct DeviceSampleChunk {
  double t0_s = 0.0;  ///< time of the first sample, since trial start
  std::int64_t count = 0;
  DeviceEncoding encoding = DeviceEncoding::kRawFloat32;
  std::vector<std::uint8_t> data;
};

/// Packs the stored members of samples into a chunk (time_s since the trial's start). Times keep
/// about 0.1 µs within a chunk of a few seconds.
DeviceSampleChunk EncodeDeviceChunk(std::span<const core::DeviceSample> samples,
                                    DeviceEncoding encoding);

/// Unpacks a chunk into samples that carry the stored members only (kDeviceSampleFields).
/// @throws StorageError when the data does not hold `count` samples of the encoding.
std::vector<core::DeviceSample> DecodeDeviceChunk(const DeviceSampleChunk& chunk);

/// "f32le" or "zlib-f32le", as in the database.
const char* ToString(DeviceEncoding encoding);
/// @throws StorageError naming the text and the accepted values.
DeviceEncoding ParseDeviceEncoding(const std::string& text);

}  // namespace hsc::storage
