#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "hsc/base/spsc_ring.hpp"
#include "hsc/core/records/device_sample.hpp"
#include "hsc/storage/records.hpp"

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
  std::chrono::milliseconds poll_period{5};  ///< how often the writer looks at the queues
  /// Called on the writer thread, outside its locks, with a message for the operator when a
  /// trial row waits for room (once per trial), when the database refuses a trial row, and when
  /// data could not be kept at all (`LOST …`). Must not block for long; may be empty.
  std::function<void(const std::string& message)> on_problem = nullptr;
  /// How often the writer thread measures the free space of the database's file system
  /// (free_bytes()).
  std::chrono::milliseconds free_space_period{250};
};

/// Names a trial handed to a TrialWriter from BeginTrial on, whether or not its row exists yet.
/// Not the database id (TrialWriter::row gives that once the row is written).
struct TrialHandle {
  std::uint64_t value = 0;  ///< 1, 2, … in BeginTrial order; 0 names no trial
  friend bool operator==(TrialHandle, TrialHandle) = default;
};

/// Where the row of a trial handed to a TrialWriter stands.
struct TrialRow {
  enum class State {
    kWaiting,  ///< not written yet (queued, or the disk is full and it is retried)
    kWritten,  ///< in the database as `running` (then ended); `id` is its trial id
    kRefused,  ///< the database refused it for good; `error` says why
  };
  State state = State::kWaiting;
  std::int64_t id = 0;
  std::string error;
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
  std::uint64_t rows_waiting = 0;     ///< trials whose row is not written yet (a full disk)
  std::uint64_t rows_refused = 0;     ///< trial rows the database refused (see BeginTrial)
  std::string last_error;             ///< the latest failure, e.g. a full disk
  // What could not be committed, at the stop (Stop or the destructor) and at the end of a trial
  // whose row was refused:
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
/// No call waits for the disk. BeginTrial hands the trial row over and returns a handle at once;
/// the writer thread inserts the row (status `running`) before anything else of the trial, and
/// the samples pushed meanwhile wait for it in memory. A row that finds the disk full is retried
/// like a chunk, with the trial's samples kept; one the database refuses (a bad record, an
/// unknown session, a database still locked by another program after the busy timeout) leaves the
/// trial's samples and end to a recovery file that carries the row itself, written at the trial's
/// end. Either is reported (stats, row(), on_problem). EndTrial is queued behind the trial's
/// samples and returns at once; the part of the outcome that takes time to compute can be left to
/// the writer thread (see EndTrial). Call EndTrial after the trial's last Push returned.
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

  /// Hands the trial row over (written with status `running` on the writer thread, see the
  /// class comment) and returns the trial's handle at once: it never waits for the disk. It
  /// copies the record and takes the writer's queue lock, which the writer thread only ever
  /// holds briefly (pointer moves, short string copies), never across I/O. The record is checked
  /// when the row is written; a refusal is reported through row(), stats() and on_problem.
  /// @throws StorageError after Stop.
  TrialHandle BeginTrial(const TrialRecord& trial);

  /// Hands one filter sample of an open trial to the writer. Real-time safe; false when the
  /// queue is full (counted).
  bool PushSample(TrialHandle trial, const SampleRecord& sample) noexcept;

  /// Whether the queues would take `samples` filter samples and `device_samples` device samples
  /// now (called from the thread that pushes both). Real-time safe. Lockstep runs, which may
  /// outrun the disk, hold the simulation while it is false instead of dropping samples.
  bool HasRoom(std::size_t samples, std::size_t device_samples) noexcept {
    return samples_.Free() >= samples && device_samples_.Free() >= device_samples;
  }

  /// Hands one 1 kHz device sample of an open trial to the writer, its time_s counted from the
  /// trial's start (what is stored as `t_s`; record_fields.hpp, kDeviceSampleFields). Real-time
  /// safe; false when the queue is full (counted). May be called from a different thread than
  /// PushSample.
  bool PushDeviceSample(TrialHandle trial, const core::DeviceSample& sample) noexcept;

  /// Queues the trial's end: its remaining samples are committed, then status and metrics.
  /// `complete`, when given, runs once on the writer thread before the end is written (or kept
  /// in a recovery file) and may fill in the outcome (e.g. compute the trial's metrics); what it
  /// throws is recorded in last_error and the outcome is written as it stands.
  /// @throws StorageError after Stop.
  void EndTrial(TrialHandle trial, const TrialOutcome& outcome,
                std::function<void(TrialOutcome&)> complete = {});

  /// Where the trial's row stands; kWaiting for a handle this writer did not issue.
  TrialRow row(TrialHandle trial) const;

  /// Waits until everything handed over before this call is committed; false when that did not
  /// happen within `timeout` (e.g. the disk is full; the writer keeps retrying). The samples of a
  /// trial whose row was refused are not waited for: they go to a recovery file at its end.
  bool Flush(std::chrono::milliseconds timeout);

  /// Caps the writer connection's file size at `pages` pages (see Database::SetMaxPageCount).
  void SetMaxPageCount(std::int64_t pages);

  TrialWriterStats stats() const;

  /// The bytes an unprivileged program may still write on the database's file system, as the
  /// writer thread last measured them (statvfs, every free_space_period); -1 before the first
  /// measurement or when it failed. Real-time safe: one atomic load.
  std::int64_t free_bytes() const noexcept { return free_bytes_.load(std::memory_order_relaxed); }
  /// True from a commit that found the disk full (or the page cap reached) until one succeeds.
  /// Real-time safe.
  bool disk_full() const noexcept { return disk_full_.load(std::memory_order_relaxed); }

  /// Stops the writer: one last attempt to commit everything handed over and every queued trial
  /// end, then what still failed goes to recovery files (see the class comment) and the thread
  /// ends. Returns the final counters: `recovery_files` and the `…_to_recovery_file` counts say
  /// what was kept for the next open; `…_lost` and last_error what could not be kept at all.
  /// A trial whose row was never written goes to its recovery file with the row.
  /// Afterwards Push* refuse (counted as dropped), BeginTrial, EndTrial and SetMaxPageCount throw
  /// StorageError, Flush returns false. Call it from the thread that owns the writer; a second
  /// call only returns the counters.
  TrialWriterStats Stop();

 private:
  struct QueuedSample {
    std::uint64_t trial;
    SampleRecord sample;
  };
  struct QueuedDeviceSample {
    std::uint64_t trial;
    core::DeviceSample sample;
  };
  struct Command;
  struct OpenTrial;

  void Run();
  void RegisterBegins();
  void DrainQueues();
  bool ProcessCommand(Command& command);
  bool WriteRow(std::uint64_t handle, OpenTrial& trial);
  bool CommitPending(OpenTrial& trial);
  void CommitDue();
  void RecordFailure(const std::exception& error);
  void RecordSuccess();
  void MeasureFreeSpace();
  void Report(const std::string& message, bool is_error = true);
  void SetRow(std::uint64_t handle, const TrialRow& row);
  std::uint64_t Pending() const;
  void Enqueue(std::shared_ptr<Command> command, bool in_front);
  void Shutdown();
  void KeepForRecovery(RecoveryData& data);
  RecoveryData RecoveryOf(OpenTrial& trial, const std::string& reason);

  TrialWriterOptions options_;
  std::filesystem::path path_;
  std::unique_ptr<Connection> connection_;  // used by the writer thread only
  std::unique_ptr<TrialStore> store_;       // used by the writer thread only
  base::SpscRing<QueuedSample> samples_;
  base::SpscRing<QueuedDeviceSample> device_samples_;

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
  std::atomic<std::uint64_t> rows_refused_{0};
  std::atomic<std::uint64_t> handles_issued_{0};
  std::atomic<std::uint64_t> recovery_files_{0};
  std::atomic<std::uint64_t> samples_to_recovery_file_{0};
  std::atomic<std::uint64_t> device_samples_to_recovery_file_{0};
  std::atomic<std::uint64_t> outcomes_to_recovery_file_{0};
  std::atomic<std::uint64_t> samples_lost_{0};
  std::atomic<std::uint64_t> device_samples_lost_{0};
  std::atomic<std::uint64_t> outcomes_lost_{0};
  std::atomic<bool> stopped_{false};  // Push* refuse once set
  std::atomic<std::int64_t> free_bytes_{-1};
  std::atomic<bool> disk_full_{false};

  // Writer-thread state.
  std::map<std::uint64_t, std::unique_ptr<OpenTrial>> open_trials_;  // by handle
  std::uint64_t handles_registered_ = 0;
  std::uint64_t samples_dropped_attributed_ = 0;
  std::uint64_t device_samples_dropped_attributed_ = 0;
  std::chrono::steady_clock::time_point retry_at_{};
  bool due_only_ = false;  // CommitPending stops when what is left is less than a chunk
  bool failing_ = false;   // the latest commit failed (said once through on_problem)
  std::chrono::steady_clock::time_point free_space_at_{};  // when to measure it next

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::shared_ptr<Command>> commands_;  // guarded by mutex_
  std::map<std::uint64_t, TrialRow> rows_;         // guarded by mutex_
  std::uint64_t next_handle_ = 0;                  // guarded by mutex_
  bool stopping_ = false;                          // guarded by mutex_
  std::string last_error_;                         // guarded by mutex_
  std::thread thread_;
};

}  // namespace hsc::storage
