#include <deque>
#include <map>
#include <set>
#include <utility>

#include "hsc/storage/detail/trial_writer_state.hpp"
#include "hsc/storage/recovery_file.hpp"
#include "hsc/storage/storage_error.hpp"
#include "hsc/storage/trial_writer.hpp"

// The trial writer's stop (ARCHITECTURE §5): each row and end still queued gets one more try, and
// what is still not committed goes to a recovery file per trial (or is reported lost).

namespace hsc::storage {

using detail::TrialPosition;

namespace {

std::string TrialName(const RecoveryData& data) {
  if (data.trial_id != 0) return "trial " + std::to_string(data.trial_id);
  return "the trial " +
         TrialPosition(data.session_id, data.set_number, data.trial_number, data.attempt) +
         " whose row was not written";
}

}  // namespace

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
