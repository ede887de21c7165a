#include <sys/statvfs.h>

#include <algorithm>
#include <optional>
#include <span>

#include "hsc/storage/detail/trial_writer_state.hpp"
#include "hsc/storage/device_chunk_codec.hpp"
#include "hsc/storage/recovery_file.hpp"
#include "hsc/storage/sqlite_connection.hpp"
#include "hsc/storage/storage_error.hpp"
#include "hsc/storage/trial_store.hpp"
#include "hsc/storage/trial_writer.hpp"

// The writer thread (ARCHITECTURE §5): its loop, the queued commands, draining the queues into
// the open trials, committing them a chunk per transaction, writing the rows, failures and their
// retries, and measuring the free space.

namespace hsc::storage {

using detail::Clock;
using detail::TrialPosition;
namespace fs = std::filesystem;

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

}  // namespace hsc::storage
