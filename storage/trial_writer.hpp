#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "hsc/storage/records.hpp"
#include "hsc/storage/spsc_queue.hpp"

namespace hsc::storage {

class Connection;
class Database;
class TrialStore;
struct RecoveryData;

/// Tuning of a TrialWriter; the defaults fit 60 Hz filter ticks and 1 kHz device samples.
struct TrialWriterOptions {
  std::size_t filter_queue_capacity = 1024;      ///< ≈ 17 s of 60 Hz ticks
  std::size_t device_queue_capacity = 16384;     ///< ≈ 16 s of 1 kHz samples
  std::chrono::milliseconds chunk_period{1000};  ///< commit at least this often while samples wait
  std::size_t chunk_filter_samples = 60;         ///< … or when this many filter samples wait
  std::size_t chunk_device_samples = 1000;       ///< … or this many device samples
  DeviceEncoding device_encoding = DeviceEncoding::kRawFloat32;
  std::chrono::milliseconds poll_period{5};        ///< how often the writer looks at the queues
  std::chrono::milliseconds begin_timeout{10000};  ///< BeginTrial gives up after this
};

/// Counters of a TrialWriter since it started.
struct TrialWriterStats {
  std::uint64_t samples_handed_over = 0;         ///< PushSample calls that were accepted
  std::uint64_t device_samples_handed_over = 0;  ///< PushDeviceSample calls that were accepted
  std::uint64_t samples_dropped = 0;             ///< refused by a full queue
  std::uint64_t device_samples_dropped = 0;
  std::uint64_t samples_committed = 0;
  std::uint64_t device_samples_committed = 0;
  std::uint64_t chunks_committed = 0;
  std::uint64_t commit_failures = 0;  ///< chunk or trial-end commits that failed (then retried)
  std::uint64_t samples_pending = 0;  ///< taken from the queues, not yet committed
  std::uint64_t orphan_samples = 0;   ///< for a trial that was not open (a caller error)
  std::string last_error;             ///< the latest failure, e.g. a full disk
  // At the stop (Stop or the destructor), what could not be committed:
  std::uint64_t recovery_files = 0;                   ///< recovery files written
  std::uint64_t samples_to_recovery_file = 0;         ///< filter samples kept in them
  std::uint64_t device_samples_to_recovery_file = 0;  ///< device samples kept in them
  std::uint64_t outcomes_to_recovery_file = 0;        ///< trial ends kept in them
  /// Neither committed nor kept in a recovery file (writing it failed too): lost, and said so
  /// in last_error.
  std::uint64_t samples_lost = 0;
  std::uint64_t device_samples_lost = 0;
  std::uint64_t outcomes_lost = 0;
};

/// Writes trials from the session runner to the database on its own thread.
///
/// The control thread hands samples over with PushSample/PushDeviceSample, which never wait,
/// lock or allocate: each goes into a bounded lock-free SPSC queue (one producer thread per
/// queue). A full queue refuses the sample; it is counted and written into the trial's
/// `samples_dropped` / `device_samples_dropped` at its end. The writer thread commits about one
/// second of samples per transaction. When a commit fails (e.g. the disk is full) the samples
/// stay in memory, the failure is counted and the commit is retried every chunk period; nothing
/// committed before is touched. What is still not committed when the writer stops (samples and
/// trial ends) is written to a recovery file per trial beside the database
/// (`<db>.recovery/<trial>-<n>.hscrec`), which the next Database::Open imports.
///
/// BeginTrial writes the trial row (status `running`) and waits for it; EndTrial is queued behind
/// the trial's samples and returns at once. Call EndTrial after the trial's last Push returned.
class TrialWriter {
 public:
  /// Opens the writer's own connection to `database`'s file (the Database keeps the session lock)
  /// and starts the writer thread.
  /// @throws StorageError when the connection cannot be opened.
  explicit TrialWriter(Database& database, const TrialWriterOptions& options = {});
  /// Stop(), when it was not called.
  ~TrialWriter();
  TrialWriter(const TrialWriter&) = delete;
  TrialWriter& operator=(const TrialWriter&) = delete;

  /// Writes the trial row with status `running` and returns its id. Not for the control thread.
  /// @throws what storing throws (std::invalid_argument, StorageError), or StorageError when the
  /// writer is still retrying earlier commits after begin_timeout.
  std::int64_t BeginTrial(const TrialRecord& trial);

  /// Hands one filter sample of an open trial to the writer. Real-time safe; false when the
  /// queue is full (counted).
  bool PushSample(std::int64_t trial_id, const SampleRecord& sample) noexcept;

  /// Hands one 1 kHz device sample of an open trial to the writer. Real-time safe; false when
  /// the queue is full (counted). May be called from a different thread than PushSample.
  bool PushDeviceSample(std::int64_t trial_id, const DeviceSample& sample) noexcept;

  /// Queues the trial's end: its remaining samples are committed, then status and metrics.
  /// @throws StorageError after Stop.
  void EndTrial(std::int64_t trial_id, const TrialOutcome& outcome);

  /// Waits until everything handed over before this call is committed; false when that did not
  /// happen within `timeout` (e.g. the disk is full; the writer keeps retrying).
  bool Flush(std::chrono::milliseconds timeout);

  /// Caps the writer connection's file size at `pages` pages (see Database::SetMaxPageCount).
  void SetMaxPageCount(std::int64_t pages);

  TrialWriterStats stats() const;

  /// Stops the writer: one last attempt to commit everything handed over and every queued trial
  /// end, then what still failed goes to recovery files (see the class comment) and the thread
  /// ends. Returns the final counters: `recovery_files` and the `…_to_recovery_file` counts say
  /// what was kept for the next open; `…_lost` and last_error what could not be kept at all.
  /// Afterwards Push* refuse (counted as dropped), BeginTrial, EndTrial and SetMaxPageCount throw
  /// StorageError, Flush returns false. Call it from the thread that owns the writer; a second
  /// call only returns the counters.
  TrialWriterStats Stop();

 private:
  struct QueuedSample {
    std::int64_t trial_id;
    SampleRecord sample;
  };
  struct QueuedDeviceSample {
    std::int64_t trial_id;
    DeviceSample sample;
  };
  struct Command;
  struct OpenTrial;

  void Run();
  void DrainQueues();
  bool ProcessCommand(Command& command);
  bool CommitPending(std::int64_t trial_id, OpenTrial& trial);
  void CommitDue();
  void RecordFailure(const std::exception& error);
  std::uint64_t Pending() const;
  void Enqueue(std::shared_ptr<Command> command, bool in_front);
  void Shutdown();
  void KeepForRecovery(RecoveryData& data);

  TrialWriterOptions options_;
  std::filesystem::path path_;
  std::unique_ptr<Connection> connection_;  // used by the writer thread only
  std::unique_ptr<TrialStore> store_;       // used by the writer thread only
  SpscQueue<QueuedSample> samples_;
  SpscQueue<QueuedDeviceSample> device_samples_;

  std::atomic<std::uint64_t> samples_handed_over_{0};
  std::atomic<std::uint64_t> device_samples_handed_over_{0};
  std::atomic<std::uint64_t> samples_dropped_{0};
  std::atomic<std::uint64_t> device_samples_dropped_{0};
  std::atomic<std::uint64_t> samples_committed_{0};
  std::atomic<std::uint64_t> device_samples_committed_{0};
  std::atomic<std::uint64_t> chunks_committed_{0};
  std::atomic<std::uint64_t> commit_failures_{0};
  std::atomic<std::uint64_t> samples_pending_{0};
  std::atomic<std::uint64_t> orphan_samples_{0};
  std::atomic<std::uint64_t> recovery_files_{0};
  std::atomic<std::uint64_t> samples_to_recovery_file_{0};
  std::atomic<std::uint64_t> device_samples_to_recovery_file_{0};
  std::atomic<std::uint64_t> outcomes_to_recovery_file_{0};
  std::atomic<std::uint64_t> samples_lost_{0};
  std::atomic<std::uint64_t> device_samples_lost_{0};
  std::atomic<std::uint64_t> outcomes_lost_{0};
  std::atomic<bool> stopped_{false};  // Push* refuse once set

  // Writer-thread state.
  std::map<std::int64_t, std::unique_ptr<OpenTrial>> open_trials_;
  std::uint64_t samples_dropped_attributed_ = 0;
  std::uint64_t device_samples_dropped_attributed_ = 0;
  std::chrono::steady_clock::time_point retry_at_{};
  bool due_only_ = false;  // CommitPending stops when what is left is less than a chunk

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::shared_ptr<Command>> commands_;  // guarded by mutex_
  bool stopping_ = false;                          // guarded by mutex_
  std::string last_error_;                         // guarded by mutex_
  std::thread thread_;
};

}  // namespace hsc::storage
