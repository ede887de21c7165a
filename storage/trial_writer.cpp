#include "hsc/storage/trial_writer.hpp"

#include <sys/statvfs.h>

#include <algorithm>
#include <future>
#include <optional>
#include <set>
#include <span>

#include "hsc/base/utc_time.hpp"
#include "hsc/storage/database.hpp"
#include "hsc/storage/device_chunk_codec.hpp"
#include "hsc/storage/recovery_file.hpp"
#include "hsc/storage/sqlite_connection.hpp"
#include "hsc/storage/storage_error.hpp"
#include "hsc/storage/trial_store.hpp"

namespace hsc::storage {

using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

namespace {

// "(session S, set N, trial T, attempt A)": a trial before its row has an id.
std::string TrialPosition(std::int64_t session_id, int set_number, int trial_number, int attempt) {
  return "(session " + std::to_string(session_id) + ", set " + std::to_string(set_number) +
         ", trial " + std::to_string(trial_number) + ", attempt " + std::to_string(attempt) + ")";
}

std::string TrialName(const RecoveryData& data) {
  if (data.trial_id != 0) return "trial " + std::to_string(data.trial_id);
  return "the trial " +
         TrialPosition(data.session_id, data.set_number, data.trial_number, data.attempt) +
         " whose row was not written";
}

}  // namespace

struct TrialWriter::OpenTrial {
  std::int64_t id = 0;    // the row's trial id once written
  bool refused = false;   // the database refused the row: the trial goes to a recovery file
  std::string refusal;    // why
  bool reported = false;  // that the row waits for room was said
  std::vector<SampleRecord> pending;
  std::vector<DeviceSample> device_pending;
  std::int64_t next_seq = 0;
  std::int64_t next_device_chunk = 0;
  std::int64_t next_device_index = 0;       // position of device_pending[0] in the trial's samples
  TrialRecord record;                       // as begun: names the trial in a recovery file
  std::optional<Clock::time_point> oldest;  // when the oldest pending sample was taken
};

struct TrialWriter::Command {
  enum class Kind { kBegin, kEnd, kFlush, kMaxPageCount } kind;
  std::uint64_t handle = 0;
  std::unique_ptr<OpenTrial> trial;  // kBegin: moved to open_trials_ when registered
  TrialOutcome outcome;
  std::function<void(TrialOutcome&)> complete;  // kEnd: run once, then cleared
  std::int64_t pages = 0;
  std::promise<std::int64_t> done;
};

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

bool TrialWriter::PushDeviceSample(TrialHandle trial, const DeviceSample& sample) noexcept {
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

void TrialWriter::RecordFailure(const std::exception& error) {
  commit_failures_.fetch_add(1);
  retry_at_ = Clock::now() + options_.chunk_period;
  if (dynamic_cast<const DiskFullError*>(&error) != nullptr) {
    disk_full_.store(true, std::memory_order_relaxed);
  }
  {
    std::lock_guard lock(mutex_);
    last_error_ = error.what();
  }
  // The operator hears of the first failure of a run of them, not only at the session's end.
  if (!failing_) {
    failing_ = true;
    Report(std::string("storage: a commit failed (") + error.what() +
           "); what is not committed is kept in memory and retried");
  }
}

void TrialWriter::RecordSuccess() {
  disk_full_.store(false, std::memory_order_relaxed);
  if (!failing_) return;
  failing_ = false;
  Report("storage: commits succeed again", false);
}

void TrialWriter::MeasureFreeSpace() {
  const Clock::time_point now = Clock::now();
  if (now < free_space_at_) return;
  free_space_at_ = now + options_.free_space_period;
  struct statvfs fs {};
  const fs::path folder = path_.has_parent_path() ? path_.parent_path() : fs::path(".");
  if (statvfs(folder.c_str(), &fs) != 0) {
    free_bytes_.store(-1, std::memory_order_relaxed);
    return;
  }
  free_bytes_.store(static_cast<std::int64_t>(fs.f_bavail) * static_cast<std::int64_t>(fs.f_frsize),
                    std::memory_order_relaxed);
}

void TrialWriter::Report(const std::string& message, bool is_error) {
  if (is_error) {
    std::lock_guard lock(mutex_);
    last_error_ = message;
  }
  if (options_.on_problem) options_.on_problem(message);
}

std::uint64_t TrialWriter::Pending() const {
  std::uint64_t pending = 0;
  for (const auto& [id, trial] : open_trials_) {
    pending += trial->pending.size() + trial->device_pending.size();
  }
  return pending;
}

// The trials begun since the last look become open before their samples are drained: a handle
// is issued only once its begin is queued, so every sample pushed for it finds its trial here.
void TrialWriter::RegisterBegins() {
  if (handles_registered_ == handles_issued_.load(std::memory_order_acquire)) return;
  std::lock_guard lock(mutex_);
  for (const auto& command : commands_) {
    if (command->kind != Command::Kind::kBegin || command->handle <= handles_registered_) continue;
    open_trials_[command->handle] = std::move(command->trial);
    handles_registered_ = command->handle;
  }
}

void TrialWriter::DrainQueues() {
  RegisterBegins();
  const Clock::time_point now = Clock::now();
  OpenTrial* cached = nullptr;
  std::uint64_t cached_id = 0;
  auto find = [&](std::uint64_t id) -> OpenTrial* {
    if (cached != nullptr && cached_id == id) return cached;
    // A trial begun after the registration above: its handle is issued (and its begin queued)
    // before BeginTrial returns, so before its first sample is pushed. Register it now; its
    // samples are not orphans.
    if (id > handles_registered_) RegisterBegins();
    const auto it = open_trials_.find(id);
    cached = it == open_trials_.end() ? nullptr : it->second.get();
    cached_id = id;
    return cached;
  };
  QueuedSample sample{};
  while (samples_.TryPop(&sample)) {
    OpenTrial* trial = find(sample.trial);
    if (trial == nullptr) {
      orphan_samples_.fetch_add(1);
      continue;
    }
    if (!trial->oldest) trial->oldest = now;
    trial->pending.push_back(sample.sample);
  }
  QueuedDeviceSample device{};
  while (device_samples_.TryPop(&device)) {
    OpenTrial* trial = find(device.trial);
    if (trial == nullptr) {
      orphan_samples_.fetch_add(1);
      continue;
    }
    if (!trial->oldest) trial->oldest = now;
    trial->device_pending.push_back(device.sample);
  }
  samples_pending_.store(Pending());
}

bool TrialWriter::CommitPending(OpenTrial& trial) {
  // Without a row there is nothing to commit to: a waiting row is written first, a refused
  // one's samples go to a recovery file at the trial's end.
  if (trial.id == 0) return true;
  // One chunk per transaction, oldest first, so a crash loses at most the chunk in flight.
  while (!trial.pending.empty() || !trial.device_pending.empty()) {
    const std::size_t filter = std::min(trial.pending.size(), options_.chunk_filter_samples);
    const std::size_t device = std::min(trial.device_pending.size(), options_.chunk_device_samples);
    try {
      std::optional<DeviceSampleChunk> chunk;
      if (device > 0) {
        chunk = EncodeDeviceChunk(std::span(trial.device_pending).first(device),
                                  options_.device_encoding);
      }
      store_->AppendChunk(trial.id, trial.next_seq, std::span(trial.pending).first(filter),
                          chunk ? &*chunk : nullptr, trial.next_device_chunk);
    } catch (const StorageError& error) {
      RecordFailure(error);
      return false;
    }
    RecordSuccess();
    trial.next_seq += static_cast<std::int64_t>(filter);
    if (device > 0) ++trial.next_device_chunk;
    trial.next_device_index += static_cast<std::int64_t>(device);
    samples_committed_.fetch_add(filter);
    device_samples_committed_.fetch_add(device);
    chunks_committed_.fetch_add(1);
    trial.pending.erase(trial.pending.begin(),
                        trial.pending.begin() + static_cast<std::ptrdiff_t>(filter));
    trial.device_pending.erase(trial.device_pending.begin(),
                               trial.device_pending.begin() + static_cast<std::ptrdiff_t>(device));
    samples_pending_.store(Pending());
    if (trial.pending.empty() && trial.device_pending.empty()) trial.oldest.reset();
    if (!due_only_) continue;
    const bool still_due = trial.pending.size() >= options_.chunk_filter_samples ||
                           trial.device_pending.size() >= options_.chunk_device_samples;
    if (!still_due) break;
  }
  return true;
}

void TrialWriter::CommitDue() {
  const Clock::time_point now = Clock::now();
  if (now < retry_at_) return;
  for (auto& [handle, trial] : open_trials_) {
    const bool due = trial->pending.size() >= options_.chunk_filter_samples ||
                     trial->device_pending.size() >= options_.chunk_device_samples ||
                     (trial->oldest && now - *trial->oldest >= options_.chunk_period);
    if (!due) continue;
    // A chunk that is due by age goes in whole; by count, only the full chunks go.
    due_only_ = !(trial->oldest && now - *trial->oldest >= options_.chunk_period);
    const bool ok = CommitPending(*trial);
    due_only_ = false;
    if (!ok) return;
  }
}

// Writes the trial's row; false while the disk is full (retried like a chunk).
bool TrialWriter::WriteRow(std::uint64_t handle, OpenTrial& trial) {
  const TrialRecord& r = trial.record;
  const std::string which =
      "trial " + TrialPosition(r.session_id, r.set_number, r.trial_number, r.attempt);
  try {
    trial.id = store_->Begin(r);
  } catch (const DiskFullError& error) {
    RecordFailure(error);
    if (!trial.reported) {
      trial.reported = true;
      Report("the row of " + which + " waits for room (" + error.what() +
             "); its samples are kept in memory and the write is retried");
    }
    return false;
  } catch (const std::exception& error) {
    trial.refused = true;
    trial.refusal = "the database refused the row of " + which + ": " + error.what();
    rows_refused_.fetch_add(1);
    SetRow(handle, {TrialRow::State::kRefused, 0, error.what()});
    Report(trial.refusal + "; its samples and end go to a recovery file with the row");
    return true;
  }
  RecordSuccess();
  SetRow(handle, {TrialRow::State::kWritten, trial.id, {}});
  if (trial.reported)
    Report("the row of " + which + " is written after all (trial " + std::to_string(trial.id) +
           ")");
  return true;
}

bool TrialWriter::ProcessCommand(Command& command) {
  switch (command.kind) {
    case Command::Kind::kBegin: {
      if (Clock::now() < retry_at_) return false;
      RegisterBegins();
      const auto it = open_trials_.find(command.handle);
      return it == open_trials_.end() || WriteRow(command.handle, *it->second);
    }
    case Command::Kind::kEnd: {
      // The caller's part of the outcome first: it needs no disk.
      if (command.complete) {
        try {
          command.complete(command.outcome);
        } catch (const std::exception& error) {
          std::lock_guard lock(mutex_);
          last_error_ = std::string("completing the end of a trial failed: ") + error.what();
        }
        command.complete = nullptr;
      }
      if (Clock::now() < retry_at_) return false;
      DrainQueues();
      const auto it = open_trials_.find(command.handle);
      if (it == open_trials_.end()) {
        // Not a passing condition (a trial that was never begun or is over): recorded.
        RecordFailure(StorageError("database " + path_.string() + ": EndTrial for trial handle " +
                                   std::to_string(command.handle) + ", which is not open"));
        retry_at_ = {};
        return true;
      }
      OpenTrial& trial = *it->second;
      if (trial.id == 0 && !trial.refused) return false;  // its row is still to be written
      if (!CommitPending(trial)) return false;
      const std::uint64_t dropped_total = samples_dropped_.load();
      const std::uint64_t device_dropped_total = device_samples_dropped_.load();
      const auto dropped = static_cast<std::int64_t>(dropped_total - samples_dropped_attributed_);
      const auto device_dropped =
          static_cast<std::int64_t>(device_dropped_total - device_samples_dropped_attributed_);
      if (trial.refused) {
        // No row to end: everything of the trial, with the row, goes to a recovery file now.
        RecoveryData data = RecoveryOf(trial, trial.refusal);
        data.outcome = command.outcome;
        data.samples_dropped = dropped;
        data.device_samples_dropped = device_dropped;
        KeepForRecovery(data);
      } else {
        try {
          store_->Finish(trial.id, command.outcome, dropped, device_dropped);
          RecordSuccess();
        } catch (const DiskFullError& error) {
          RecordFailure(error);
          return false;
        } catch (const std::exception& error) {
          // Not a passing condition (e.g. the trial was ended already): recorded, not retried.
          RecordFailure(error);
          retry_at_ = {};
        }
      }
      samples_dropped_attributed_ = dropped_total;
      device_samples_dropped_attributed_ = device_dropped_total;
      open_trials_.erase(it);
      samples_pending_.store(Pending());
      return true;
    }
    case Command::Kind::kFlush: {
      if (Clock::now() < retry_at_) return false;
      DrainQueues();
      // A trial without a row here was begun after this flush (its row is queued behind it).
      for (auto& [handle, trial] : open_trials_) {
        if (!CommitPending(*trial)) return false;
      }
      command.done.set_value(0);
      return true;
    }
    case Command::Kind::kMaxPageCount:
      try {
        connection_->QueryTexts("PRAGMA max_page_count = " + std::to_string(command.pages));
        retry_at_ = {};
        command.done.set_value(command.pages);
      } catch (...) {
        command.done.set_exception(std::current_exception());
      }
      return true;
  }
  return true;
}

void TrialWriter::Run() {
  bool last_pass = false;
  while (true) {
    MeasureFreeSpace();
    DrainQueues();
    bool blocked = false;
    while (true) {
      std::shared_ptr<Command> command;
      {
        std::lock_guard lock(mutex_);
        if (commands_.empty()) break;
        command = commands_.front();
      }
      if (!ProcessCommand(*command)) {
        blocked = true;
        break;
      }
      // By identity: SetMaxPageCount may have gone in front of it meanwhile.
      std::lock_guard lock(mutex_);
      const auto done = std::find(commands_.begin(), commands_.end(), command);
      if (done != commands_.end()) commands_.erase(done);
    }
    CommitDue();
    if (last_pass) break;
    std::unique_lock lock(mutex_);
    if (stopping_) {
      // One more pass that ignores the retry back-off, then stop whatever its outcome.
      last_pass = true;
      retry_at_ = {};
      continue;
    }
    wake_.wait_for(lock, options_.poll_period,
                   [&] { return stopping_ || (!blocked && !commands_.empty()); });
  }
  Shutdown();
}

void TrialWriter::Shutdown() {
  DrainQueues();
  std::deque<std::shared_ptr<Command>> left;
  {
    std::lock_guard lock(mutex_);
    left.swap(commands_);
  }
  // Each row and trial end still queued gets one more try; the ends that fail go to the
  // recovery files, with the dropped counts they would have been written with (and the rows that
  // fail, with their trials).
  struct PendingEnd {
    TrialOutcome outcome;
    std::int64_t dropped = 0;
    std::int64_t device_dropped = 0;
  };
  std::map<std::uint64_t, PendingEnd> ends;
  for (const auto& command : left) {
    if (command->kind == Command::Kind::kBegin) {
      retry_at_ = {};
      ProcessCommand(*command);
      continue;
    }
    if (command->kind != Command::Kind::kEnd) {
      command->done.set_exception(std::make_exception_ptr(
          StorageError("database " + path_.string() + ": the trial writer stopped")));
      continue;
    }
    retry_at_ = {};
    if (ProcessCommand(*command)) continue;
    const std::uint64_t dropped_total = samples_dropped_.load();
    const std::uint64_t device_dropped_total = device_samples_dropped_.load();
    ends[command->handle] = {
        command->outcome, static_cast<std::int64_t>(dropped_total - samples_dropped_attributed_),
        static_cast<std::int64_t>(device_dropped_total - device_samples_dropped_attributed_)};
    samples_dropped_attributed_ = dropped_total;
    device_samples_dropped_attributed_ = device_dropped_total;
  }
  std::set<std::uint64_t> handles;
  for (auto& [handle, trial] : open_trials_) {
    retry_at_ = {};
    CommitPending(*trial);
    const bool no_row = trial->id == 0;
    if (no_row || !trial->pending.empty() || !trial->device_pending.empty()) {
      handles.insert(handle);
    }
  }
  for (const auto& [handle, end] : ends) handles.insert(handle);
  std::string reason;
  {
    std::lock_guard lock(mutex_);
    reason = last_error_;
  }
  for (const std::uint64_t handle : handles) {
    RecoveryData data;
    data.device_encoding = options_.device_encoding;
    data.reason = reason;
    const auto open = open_trials_.find(handle);
    if (open != open_trials_.end()) {
      OpenTrial& trial = *open->second;
      data = RecoveryOf(trial, trial.refused ? trial.refusal : reason);
    }
    const auto end = ends.find(handle);
    if (end != ends.end()) {
      data.outcome = end->second.outcome;
      data.samples_dropped = end->second.dropped;
      data.device_samples_dropped = end->second.device_dropped;
    }
    KeepForRecovery(data);
  }
}

// What is left of a trial in memory, for its recovery file: the row too when it was not written.
RecoveryData TrialWriter::RecoveryOf(OpenTrial& trial, const std::string& reason) {
  RecoveryData data;
  data.trial_id = trial.id;
  data.device_encoding = options_.device_encoding;
  data.reason = reason;
  data.session_id = trial.record.session_id;
  data.set_number = trial.record.set_number;
  data.trial_number = trial.record.trial_number;
  data.attempt = trial.record.attempt;
  if (trial.id == 0) data.row = trial.record;
  data.first_seq = trial.next_seq;
  data.samples = std::move(trial.pending);
  data.first_device_index = trial.next_device_index;
  data.device_samples = std::move(trial.device_pending);
  trial.pending.clear();
  trial.device_pending.clear();
  trial.oldest.reset();
  return data;
}

void TrialWriter::KeepForRecovery(RecoveryData& data) {
  const std::filesystem::path directory = RecoveryDirectory(path_);
  const std::uint64_t samples = data.samples.size();
  const std::uint64_t device = data.device_samples.size();
  const std::uint64_t outcome = data.outcome ? 1 : 0;
  std::string first_error;
  try {
    WriteRecoveryFile(directory, data);
    recovery_files_.fetch_add(1);
    samples_to_recovery_file_.fetch_add(samples);
    device_samples_to_recovery_file_.fetch_add(device);
    outcomes_to_recovery_file_.fetch_add(outcome);
    return;
  } catch (const std::exception& e) {
    first_error = e.what();
  }
  // Less room than the whole needs: the filter samples and the end are far smaller than the
  // 1 kHz device samples and are what replay and analysis need first.
  std::string kept;
  if (device > 0) {
    data.device_samples.clear();
    try {
      WriteRecoveryFile(directory, data);
      recovery_files_.fetch_add(1);
      samples_to_recovery_file_.fetch_add(samples);
      outcomes_to_recovery_file_.fetch_add(outcome);
      device_samples_lost_.fetch_add(device);
      kept = "; its " + std::to_string(samples) + " samples" + (outcome ? " and its end" : "") +
             " were kept in a recovery file";
      Report("LOST " + std::to_string(device) + " device samples of " + TrialName(data) +
             ": neither committed nor kept in a recovery file in " + directory.string() + " (" +
             first_error + ")" + kept);
      return;
    } catch (const std::exception&) {
      // Nothing could be kept; reported below with the first reason.
    }
  }
  samples_lost_.fetch_add(samples);
  device_samples_lost_.fetch_add(device);
  outcomes_lost_.fetch_add(outcome);
  Report("LOST " + std::to_string(samples) + " samples, " + std::to_string(device) +
         " device samples" + (outcome ? " and the end" : "") + " of " + TrialName(data) +
         ": neither committed nor kept in a recovery file in " + directory.string() + " (" +
         first_error + ")");
}

}  // namespace hsc::storage
