#pragma once

// The recovery data of one trial shared by the tests of the recovery file and its import: every
// sample and device sample distinct (storage_fixture.hpp), zlib device encoding.

#include <cstdint>

#include "hsc/storage/recovery_file.hpp"
#include "storage_fixture.hpp"

namespace hsc::storage::testing {

inline RecoveryData MakeData(std::int64_t trial, int samples, int device) {
  RecoveryData data;
  data.trial_id = trial;
  data.session_id = 3;
  data.set_number = 2;
  data.trial_number = 5;
  data.attempt = 2;
  data.first_seq = 120;
  for (int i = 0; i < samples; ++i) data.samples.push_back(MakeSample(trial, 120 + i));
  data.first_device_index = 2000;
  for (int i = 0; i < device; ++i) data.device_samples.push_back(MakeDeviceSample(trial, 2000 + i));
  data.device_encoding = DeviceEncoding::kZlibFloat32;
  data.reason = "database hsc.db: disk full";
  return data;
}

}  // namespace hsc::storage::testing
