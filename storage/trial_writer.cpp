#include "hsc/storage/trial_writer.hpp"

#include <algorithm>
#include <future>
#include <optional>
#include <set>
#include <span>

#include "hsc/storage/database.hpp"
#include "hsc/storage/device_chunk_codec.hpp"
#include "hsc/storage/recovery_file.hpp"
#include "hsc/storage/sqlite_connection.hpp"
#include "hsc/storage/storage_error.hpp"
#include "hsc/storage/trial_store.hpp"

namespace hsc::storage {

using Clock = std::chrono::steady_clock;

struct TrialWriter::Command {
  enum class Kind { kBegin, kEnd, kFlush, kMaxPageCount } kind;
  TrialRecord trial;
  std::int64_t trial_id = 0;
  TrialOutcome outcome;
  std::int64_t pages = 0;
  std::promise<std::int64_t> done;
};

struct TrialWriter::OpenTrial {
  std::vector<SampleRecord> pending;
  std::vector<DeviceSample> device_pending;
  std::int64_t next_seq = 0;
  std::int64_t next_device_chunk = 0;
  std::int64_t next_device_index = 0;       // position of device_pending[0] in the trial's samples
  TrialRecord record;                       // as begun: names the trial in a recovery file
  std::optional<Clock::time_point> oldest;  // when the oldest pending sample was taken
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

std::int64_t TrialWriter::BeginTrial(const TrialRecord& trial) {
  auto command = std::make_shared<Command>();
  command->kind = Command::Kind::kBegin;
  command->trial = trial;
  auto result = command->done.get_future();
  Enqueue(command, false);
  if (result.wait_for(options_.begin_timeout) != std::future_status::ready) {
    throw StorageError("database " + path_.string() +
                       ": the trial row could not be written within " +
                       std::to_string(options_.begin_timeout.count()) +
                       " ms; the writer is retrying earlier commits (" + stats().last_error + ")");
  }
  return result.get();
}

bool TrialWriter::PushSample(std::int64_t trial_id, const SampleRecord& sample) noexcept {
  if (stopped_.load(std::memory_order_relaxed) ||
      !samples_.TryPush(QueuedSample{trial_id, sample})) {
    samples_dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  samples_handed_over_.fetch_add(1, std::memory_order_relaxed);
  return true;
}

bool TrialWriter::PushDeviceSample(std::int64_t trial_id, const DeviceSample& sample) noexcept {
  if (stopped_.load(std::memory_order_relaxed) ||
      !device_samples_.TryPush(QueuedDeviceSample{trial_id, sample})) {
    device_samples_dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  device_samples_handed_over_.fetch_add(1, std::memory_order_relaxed);
  return true;
}

void TrialWriter::EndTrial(std::int64_t trial_id, const TrialOutcome& outcome) {
  auto command = std::make_shared<Command>();
  command->kind = Command::Kind::kEnd;
  command->trial_id = trial_id;
  command->outcome = outcome;
  Enqueue(std::move(command), false);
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
  s.recovery_files = recovery_files_.load();
  s.samples_to_recovery_file = samples_to_recovery_file_.load();
  s.device_samples_to_recovery_file = device_samples_to_recovery_file_.load();
  s.outcomes_to_recovery_file = outcomes_to_recovery_file_.load();
  s.samples_lost = samples_lost_.load();
  s.device_samples_lost = device_samples_lost_.load();
  s.outcomes_lost = outcomes_lost_.load();
  std::lock_guard lock(mutex_);
  s.last_error = last_error_;
  return s;
}

void TrialWriter::RecordFailure(const std::exception& error) {
  commit_failures_.fetch_add(1);
  retry_at_ = Clock::now() + options_.chunk_period;
  std::lock_guard lock(mutex_);
  last_error_ = error.what();
}

std::uint64_t TrialWriter::Pending() const {
  std::uint64_t pending = 0;
  for (const auto& [id, trial] : open_trials_) {
    pending += trial->pending.size() + trial->device_pending.size();
  }
  return pending;
}

void TrialWriter::DrainQueues() {
  const Clock::time_point now = Clock::now();
  OpenTrial* cached = nullptr;
  std::int64_t cached_id = 0;
  auto find = [&](std::int64_t id) -> OpenTrial* {
    if (cached != nullptr && cached_id == id) return cached;
    const auto it = open_trials_.find(id);
    cached = it == open_trials_.end() ? nullptr : it->second.get();
    cached_id = id;
    return cached;
  };
  QueuedSample sample{};
  while (samples_.TryPop(sample)) {
    OpenTrial* trial = find(sample.trial_id);
    if (trial == nullptr) {
      orphan_samples_.fetch_add(1);
      continue;
    }
    if (!trial->oldest) trial->oldest = now;
    trial->pending.push_back(sample.sample);
  }
  QueuedDeviceSample device{};
  while (device_samples_.TryPop(device)) {
    OpenTrial* trial = find(device.trial_id);
    if (trial == nullptr) {
      orphan_samples_.fetch_add(1);
      continue;
    }
    if (!trial->oldest) trial->oldest = now;
    trial->device_pending.push_back(device.sample);
  }
  samples_pending_.store(Pending());
}

bool TrialWriter::CommitPending(std::int64_t trial_id, OpenTrial& trial) {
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
      store_->AppendChunk(trial_id, trial.next_seq, std::span(trial.pending).first(filter),
                          chunk ? &*chunk : nullptr, trial.next_device_chunk);
    } catch (const StorageError& error) {
      RecordFailure(error);
      return false;
    }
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
  for (auto& [id, trial] : open_trials_) {
    const bool due = trial->pending.size() >= options_.chunk_filter_samples ||
                     trial->device_pending.size() >= options_.chunk_device_samples ||
                     (trial->oldest && now - *trial->oldest >= options_.chunk_period);
    if (!due) continue;
    // A chunk that is due by age goes in whole; by count, only the full chunks go.
    due_only_ = !(trial->oldest && now - *trial->oldest >= options_.chunk_period);
    const bool ok = CommitPending(id, *trial);
    due_only_ = false;
    if (!ok) return;
  }
}

bool TrialWriter::ProcessCommand(Command& command) {
  switch (command.kind) {
    case Command::Kind::kBegin:
      try {
        const std::int64_t id = store_->Begin(command.trial);
        auto open = std::make_unique<OpenTrial>();
        open->record = command.trial;
        open_trials_[id] = std::move(open);
        command.done.set_value(id);
      } catch (...) {
        command.done.set_exception(std::current_exception());
      }
      return true;
    case Command::Kind::kEnd: {
      if (Clock::now() < retry_at_) return false;
      DrainQueues();
      const auto it = open_trials_.find(command.trial_id);
      std::int64_t dropped = 0;
      std::int64_t device_dropped = 0;
      if (it != open_trials_.end()) {
        if (!CommitPending(command.trial_id, *it->second)) return false;
      }
      const std::uint64_t dropped_total = samples_dropped_.load();
      const std::uint64_t device_dropped_total = device_samples_dropped_.load();
      dropped = static_cast<std::int64_t>(dropped_total - samples_dropped_attributed_);
      device_dropped =
          static_cast<std::int64_t>(device_dropped_total - device_samples_dropped_attributed_);
      try {
        store_->Finish(command.trial_id, command.outcome, dropped, device_dropped);
      } catch (const DiskFullError& error) {
        RecordFailure(error);
        return false;
      } catch (const std::exception& error) {
        // Not a passing condition (e.g. the trial was never begun): recorded, not retried.
        RecordFailure(error);
        retry_at_ = {};
      }
      samples_dropped_attributed_ = dropped_total;
      device_samples_dropped_attributed_ = device_dropped_total;
      if (it != open_trials_.end()) open_trials_.erase(it);
      samples_pending_.store(Pending());
      return true;
    }
    case Command::Kind::kFlush: {
      if (Clock::now() < retry_at_) return false;
      DrainQueues();
      for (auto& [id, trial] : open_trials_) {
        if (!CommitPending(id, *trial)) return false;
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
  // Each trial end still queued gets one more try; those that fail go to the recovery files,
  // with the dropped counts they would have been written with.
  struct PendingEnd {
    TrialOutcome outcome;
    std::int64_t dropped = 0;
    std::int64_t device_dropped = 0;
  };
  std::map<std::int64_t, PendingEnd> ends;
  for (const auto& command : left) {
    if (command->kind != Command::Kind::kEnd) {
      command->done.set_exception(std::make_exception_ptr(
          StorageError("database " + path_.string() + ": the trial writer stopped")));
      continue;
    }
    retry_at_ = {};
    if (ProcessCommand(*command)) continue;
    const std::uint64_t dropped_total = samples_dropped_.load();
    const std::uint64_t device_dropped_total = device_samples_dropped_.load();
    ends[command->trial_id] = {
        command->outcome, static_cast<std::int64_t>(dropped_total - samples_dropped_attributed_),
        static_cast<std::int64_t>(device_dropped_total - device_samples_dropped_attributed_)};
    samples_dropped_attributed_ = dropped_total;
    device_samples_dropped_attributed_ = device_dropped_total;
  }
  std::set<std::int64_t> ids;
  for (auto& [id, trial] : open_trials_) {
    retry_at_ = {};
    CommitPending(id, *trial);
    if (!trial->pending.empty() || !trial->device_pending.empty()) ids.insert(id);
  }
  for (const auto& [id, end] : ends) ids.insert(id);
  std::string reason;
  {
    std::lock_guard lock(mutex_);
    reason = last_error_;
  }
  for (const std::int64_t id : ids) {
    RecoveryData data;
    data.trial_id = id;
    data.device_encoding = options_.device_encoding;
    data.reason = reason;
    const auto open = open_trials_.find(id);
    if (open != open_trials_.end()) {
      OpenTrial& trial = *open->second;
      data.session_id = trial.record.session_id;
      data.set_number = trial.record.set_number;
      data.trial_number = trial.record.trial_number;
      data.attempt = trial.record.attempt;
      data.first_seq = trial.next_seq;
      data.samples = std::move(trial.pending);
      data.first_device_index = trial.next_device_index;
      data.device_samples = std::move(trial.device_pending);
      trial.pending.clear();
      trial.device_pending.clear();
    }
    const auto end = ends.find(id);
    if (end != ends.end()) {
      data.outcome = end->second.outcome;
      data.samples_dropped = end->second.dropped;
      data.device_samples_dropped = end->second.device_dropped;
    }
    KeepForRecovery(data);
  }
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
      std::lock_guard lock(mutex_);
      last_error_ = "LOST " + std::to_string(device) + " device samples of trial " +
                    std::to_string(data.trial_id) +
                    ": neither committed nor kept in a recovery file in " + directory.string() +
                    " (" + first_error + ")" + kept;
      return;
    } catch (const std::exception&) {
      // Nothing could be kept; reported below with the first reason.
    }
  }
  samples_lost_.fetch_add(samples);
  device_samples_lost_.fetch_add(device);
  outcomes_lost_.fetch_add(outcome);
  std::lock_guard lock(mutex_);
  last_error_ = "LOST " + std::to_string(samples) + " samples, " + std::to_string(device) +
                " device samples" + (outcome ? " and the end" : "") + " of trial " +
                std::to_string(data.trial_id) +
                ": neither committed nor kept in a recovery file in " + directory.string() + " (" +
                first_error + ")";
}

}  // namespace hsc::storage
