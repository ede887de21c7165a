#pragma once

// What the trial writer's files (trial_writer.cpp: the hand-off; trial_writer_thread.cpp: the
// writer thread; trial_writer_recovery.cpp: the stop and the recovery files) share: a trial the
// writer holds open and a command queued for its thread. Internal to storage.

#include <chrono>
#include <cstdint>
#include <functional>
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hsc/core/records/device_sample.hpp"
#include "hsc/storage/records.hpp"
#include "hsc/storage/trial_writer.hpp"

namespace hsc::storage {

namespace detail {

using Clock = std::chrono::steady_clock;

// "(session S, set N, trial T, attempt A)": a trial before its row has an id.
inline std::string TrialPosition(std::int64_t session_id, int set_number, int trial_number,
                                 int attempt) {
  return "(session " + std::to_string(session_id) + ", set " + std::to_string(set_number) +
         ", trial " + std::to_string(trial_number) + ", attempt " + std::to_string(attempt) + ")";
}

}  // namespace detail

struct TrialWriter::OpenTrial {
  std::int64_t id = 0;    // the row's trial id once written
  bool refused = false;   // the database refused the row: the trial goes to a recovery file
  std::string refusal;    // why
  bool reported = false;  // that the row waits for room was said
  std::vector<SampleRecord> pending;
  std::vector<core::DeviceSample> device_pending;
  std::int64_t next_seq = 0;
  std::int64_t next_device_chunk = 0;
  std::int64_t next_device_index = 0;  // position of device_pending[0] in the trial's samples
  TrialRecord record;                  // as begun: names the trial in a recovery file
  std::optional<detail::Clock::time_point> oldest;  // when the oldest pending sample was taken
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

}  // namespace hsc::storage
