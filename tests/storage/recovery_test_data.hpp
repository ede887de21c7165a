#pragma once

// The recovery data of one trial shared by the tests of the recovery file and its import: every
// sample and device sample distinct (storage_fixture.hpp), zlib device encoding.

#include <cstdint>
#include <string>
#include <vector>

#include "hsc/storage/detail/recovery_codec.hpp"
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

/// A recovery file as the program before schema 3 wrote it, byte for byte: format 1 with
/// hand-written metadata (no shadow_rejected_actions), for a trial whose row was not written
/// (trial id 0, the row carried: session `session_id`, set 2, trial 3, attempt 4), with two
/// filter samples of MakeSample(9, 0…1), no device samples, and its end.
inline std::vector<std::uint8_t> FormatOneFileWithRow(std::int64_t session_id) {
  const std::string meta =
      R"({"device_samples_dropped":6,"outcome":{"actor":{"who":"hsc session run","why":""},)"
      R"("ended_at":"2026-05-28T20:27:10.500Z","metrics":{"actions":900.0,)"
      R"("balance_time_s":0.4,"ergodic_metric":0.25,"pra":0.25,"rejected_actions":225.0,)"
      R"("rms_error":0.626,"shadow_pra":0.125,"success":1.0,"time_to_success_s":7.25},)"
      R"("reason":"","status":"complete","timing":{"device_round_trip_p99_s":null,)"
      R"("overruns":0.0,"tick_jitter_max_s":0.0011,"tick_jitter_p99_s":0.00025,)"
      R"("tick_period_mean_s":0.016666666666666666,"ticks":1800.0}},)"
      R"("reason":"database hsc.db: disk full",)"
      R"("row":{"assistance":"mig","parameters_json":"{\"t_s\": 0.0166667}",)"
      R"("shadow_criterion":"mig","started_at":"2026-05-28T20:26:40.125Z"},)"
      R"("samples_dropped":5,"trial":{"attempt":4,"session_id":)" +
      std::to_string(session_id) +
      R"(,"set_number":2,"trial_number":3},"trial_id":0,"written_at":"2026-05-28T20:30:00.000Z"})";
  std::vector<std::uint8_t> out;
  detail::Writer w(out);
  w.Bytes("HSCREC\r\n");
  w.U32(1);  // format version
  w.U32(1);  // flags: the end is present, device samples f32le
  w.I64(0);  // trial id
  w.I64(0);  // first seq
  w.U64(2);  // filter samples
  w.I64(0);  // first device index
  w.U64(0);  // device samples
  w.U64(meta.size());
  w.Bytes(meta);
  for (int i = 0; i < 2; ++i) detail::PutSample(w, MakeSample(9, i));
  w.U32(detail::Crc32(out));
  return out;
}

}  // namespace hsc::storage::testing
