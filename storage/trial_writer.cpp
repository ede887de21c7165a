#include "hsc/storage/trial_writer.hpp"

#include <algorithm>
#include <future>

#include "hsc/base/utc_time.hpp"
#include "hsc/storage/database.hpp"
#include "hsc/storage/detail/trial_writer_state.hpp"
#include "hsc/storage/recovery_file.hpp"
#include "hsc/storage/sqlite_connection.hpp"
#include "hsc/storage/storage_error.hpp"
#include "hsc/storage/trial_store.hpp"

// The trial writer's hand-off (ARCHITECTURE §5): the lock-free pushes of the filter and device
// threads, the commands queued for the writer thread (begin, end, flush, page limit), the rows
// and the statistics. The thread itself is trial_writer_thread.cpp, its stop
// trial_writer_recovery.cpp.

namespace hsc::storage {

TrialWriter::TrialWriter(Database& database, const TrialWriterOptions& options)
    : options_(options),
      path_(database.path()),
      connection_(std::make_unique<Connection>(database.path(), false)),
      samples_(options.filter_queue_capacity),
      device_samples_(options.device_queue_capacity) {
  ConfigureConnection(*connection_);
  store_ = std::make_unique<TrialStore>(*connection_);
  thread_ = std::thread([this] { Run(); });
}

TrialWriter::~TrialWriter() {
  Stop();
}

TrialWriterStats TrialWriter::Stop() {
  stopped_.store(true);
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
  return stats();
}

void TrialWriter::Enqueue(std::shared_ptr<Command> command, bool in_front) {
  {
    std::lock_guard lock(mutex_);
    if (stopping_) {
      throw StorageError("database " + path_.string() + ": the trial writer is stopped");
    }
    if (in_front) {
      commands_.push_front(std::move(command));
    } else {
      commands_.push_back(std::move(command));
    }
  }
  wake_.notify_all();
}

TrialHandle TrialWriter::BeginTrial(const TrialRecord& trial) {
  auto command = std::make_shared<Command>();
  command->kind = Command::Kind::kBegin;
  command->trial = std::make_unique<OpenTrial>();
  command->trial->record = trial;
  // The trial starts now, whenever its row is written.
  if (trial.started_at == UtcTime{}) command->trial->record.started_at = base::NowUtc();
  {
    std::lock_guard lock(mutex_);
    if (stopping_) {
      throw StorageError("database " + path_.string() + ": the trial writer is stopped");
    }
    // Numbered under the lock, so handles follow the queue's order.
    command->handle = ++next_handle_;
    rows_[command->handle] = {};
    commands_.push_back(command);
    handles_issued_.store(command->handle, std::memory_order_release);
  }
  wake_.notify_all();
  return TrialHandle{command->handle};
}

bool TrialWriter::PushSample(TrialHandle trial, const SampleRecord& sample) noexcept {
  if (stopped_.load(std::memory_order_relaxed) ||
      !samples_.TryPush(QueuedSample{trial.value, sample})) {
    samples_dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  samples_handed_over_.fetch_add(1, std::memory_order_relaxed);
  return true;
}

bool TrialWriter::PushDeviceSample(TrialHandle trial, const core::DeviceSample& sample) noexcept {
  if (stopped_.load(std::memory_order_relaxed) ||
      !device_samples_.TryPush(QueuedDeviceSample{trial.value, sample})) {
    device_samples_dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  device_samples_handed_over_.fetch_add(1, std::memory_order_relaxed);
  return true;
}

void TrialWriter::EndTrial(TrialHandle trial, const TrialOutcome& outcome,
                           std::function<void(TrialOutcome&)> complete) {
  auto command = std::make_shared<Command>();
  command->kind = Command::Kind::kEnd;
  command->handle = trial.value;
  command->outcome = outcome;
  command->complete = std::move(complete);
  Enqueue(std::move(command), false);
}

TrialRow TrialWriter::row(TrialHandle trial) const {
  std::lock_guard lock(mutex_);
  const auto it = rows_.find(trial.value);
  return it == rows_.end() ? TrialRow{} : it->second;
}

void TrialWriter::SetRow(std::uint64_t handle, const TrialRow& row) {
  std::lock_guard lock(mutex_);
  rows_[handle] = row;
}

bool TrialWriter::Flush(std::chrono::milliseconds timeout) {
  auto command = std::make_shared<Command>();
  command->kind = Command::Kind::kFlush;
  auto result = command->done.get_future();
  try {
    Enqueue(command, false);
  } catch (const StorageError&) {
    return false;  // stopped
  }
  if (result.wait_for(timeout) != std::future_status::ready) return false;
  try {
    result.get();
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

void TrialWriter::SetMaxPageCount(std::int64_t pages) {
  auto command = std::make_shared<Command>();
  command->kind = Command::Kind::kMaxPageCount;
  command->pages = pages;
  auto result = command->done.get_future();
  // Ahead of everything else: it is how a full disk gets room again.
  Enqueue(command, true);
  result.get();
}

TrialWriterStats TrialWriter::stats() const {
  TrialWriterStats s;
  s.samples_handed_over = samples_handed_over_.load();
  s.device_samples_handed_over = device_samples_handed_over_.load();
  s.samples_dropped = samples_dropped_.load();
  s.device_samples_dropped = device_samples_dropped_.load();
  s.samples_committed = samples_committed_.load();
  s.device_samples_committed = device_samples_committed_.load();
  s.chunks_committed = chunks_committed_.load();
  s.commit_failures = commit_failures_.load();
  s.samples_pending = samples_pending_.load();
  s.orphan_samples = orphan_samples_.load();
  s.rows_refused = rows_refused_.load();
  s.recovery_files = recovery_files_.load();
  s.samples_to_recovery_file = samples_to_recovery_file_.load();
  s.device_samples_to_recovery_file = device_samples_to_recovery_file_.load();
  s.outcomes_to_recovery_file = outcomes_to_recovery_file_.load();
  s.samples_lost = samples_lost_.load();
  s.device_samples_lost = device_samples_lost_.load();
  s.outcomes_lost = outcomes_lost_.load();
  std::lock_guard lock(mutex_);
  s.last_error = last_error_;
  s.rows_waiting =
      static_cast<std::uint64_t>(std::count_if(rows_.begin(), rows_.end(), [](const auto& row) {
        return row.second.state == TrialRow::State::kWaiting;
      }));
  return s;
}

}  // namespace hsc::storage
