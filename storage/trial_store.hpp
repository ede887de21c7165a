#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "hsc/storage/device_chunk_codec.hpp"
#include "hsc/storage/records.hpp"
#include "hsc/storage/sqlite_connection.hpp"

namespace hsc::storage {

/// The SQL of a trial's life on one connection, with its statements prepared once: the row at the
/// start, sample chunks, the end. Used by TrialWriter on its thread and by Database for callers
/// that write synchronously. Not thread-safe; one per connection.
class TrialStore {
 public:
  explicit TrialStore(Connection& connection);

  /// Inserts the trial row with status `running` and returns its id.
  /// @throws std::invalid_argument for a record that is not a new trial (named field and value);
  /// StorageError when the database refuses (e.g. unknown session).
  std::int64_t Begin(const TrialRecord& trial);

  /// Commits, in one transaction, filter samples numbered first_seq, first_seq + 1, … and, when
  /// given, one device chunk numbered `device_chunk_index`. All or nothing.
  /// @throws DiskFullError when the disk or page limit is full (nothing of the chunk is kept).
  void AppendChunk(std::int64_t trial_id, std::int64_t first_seq,
                   std::span<const SampleRecord> samples, const DeviceSampleChunk* device,
                   std::int64_t device_chunk_index);

  /// Sets the status, reason, end time, metrics, timing QC and dropped-sample counts of a running
  /// trial; an abort or an incomplete end is audited in the same transaction.
  /// @throws std::invalid_argument for an outcome that is `running` or lacks a reason;
  /// StorageError when the trial is not running.
  void Finish(std::int64_t trial_id, const TrialOutcome& outcome, std::int64_t samples_dropped,
              std::int64_t device_samples_dropped);

  // Inside the caller's transaction (the import of recovery files).

  /// Inserts one filter sample numbered `seq`.
  void InsertSample(std::int64_t trial_id, std::int64_t seq, const SampleRecord& sample);
  /// Inserts one device chunk numbered `chunk_index`.
  void InsertDeviceChunk(std::int64_t trial_id, std::int64_t chunk_index,
                         const DeviceSampleChunk& chunk);
  /// Like Finish, for a trial that is `running` or was made `incomplete` by recovery (it has no
  /// end time yet); false, with nothing written, for any other trial.
  /// @throws std::invalid_argument as Finish does.
  bool FinishRecovered(std::int64_t trial_id, const TrialOutcome& outcome,
                       std::int64_t samples_dropped, std::int64_t device_samples_dropped);

 private:
  bool Apply(Statement& update, std::int64_t trial_id, const TrialOutcome& outcome,
             std::int64_t samples_dropped, std::int64_t device_samples_dropped);

  Connection& connection_;
  Statement insert_trial_;
  Statement insert_sample_;
  Statement insert_device_;
  Statement finish_trial_;
  Statement finish_recovered_;
};

/// Reads trials with `where` (an SQL condition on table `trials`, binding ?1 to `key`), ordered
/// by start, set, trial and attempt.
std::vector<TrialRecord> ReadTrials(Connection& connection, const char* where, std::int64_t key);

/// All filter samples of a trial in order.
std::vector<SampleRecord> ReadSamples(Connection& connection, std::int64_t trial_id);

/// All device chunks of a trial in order.
std::vector<DeviceSampleChunk> ReadDeviceChunks(Connection& connection, std::int64_t trial_id);

/// All device samples of a trial in order, decoded from its chunks.
std::vector<core::DeviceSample> ReadDeviceSamples(Connection& connection, std::int64_t trial_id);

}  // namespace hsc::storage
