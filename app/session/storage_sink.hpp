#pragma once

// TrialSink onto the storage writer: trial rows, per-tick samples (and optionally the 1 kHz
// device samples) and the trial's outcome with metrics and timing QC.

#include <cstdint>
#include <string>

#include "hsc/app/session/session_runner.hpp"
#include "hsc/app/session/trial_sink.hpp"
#include "hsc/storage/trial_writer.hpp"

namespace hsc::app {

class StorageTrialSink final : public TrialSink {
 public:
  StorageTrialSink(storage::TrialWriter& writer, std::int64_t session_id,
                   const RunnerTimings& timings, const DeviceSetup& setup, std::string actor,
                   bool device_samples, bool wait_when_full = false);

  void BeginTrial(const TrialBegin& begin) override;
  bool Push(const TickRecord& record) override;
  bool PushDeviceBatch(const device::DeviceSampleBatch& batch) override;
  void EndTrial(const TrialEnd& end) override;

  /// The session the trials belong to and the setup the device acknowledged for it, once the
  /// session row exists (after the set-up walk-through; before the first trial).
  void SetSession(std::int64_t session_id, const DeviceSetup& setup) {
    session_id_ = session_id;
    setup_ = setup;
  }

  /// The database id of the open (or last) trial; 0 before the first.
  std::int64_t trial_id() const { return trial_id_; }
  int trials_begun() const { return trials_begun_; }

 private:
  storage::TrialWriter& writer_;
  std::int64_t session_id_;
  RunnerTimings timings_;
  DeviceSetup setup_;
  std::string actor_;
  bool device_samples_;
  /// Lockstep runs go faster than real time and may outrun the disk; there, and only there,
  /// a full queue is waited on (bounded) instead of dropping the sample.
  bool wait_when_full_;
  std::int64_t trial_id_ = 0;
  int trials_begun_ = 0;
  double device_t0_s_ = -1.0;
  bool shadow_ = false;
  bool criterion_ = false;
};

}  // namespace hsc::app
