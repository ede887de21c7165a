#pragma once

// Where the runner's trial data goes (the storage writer in the app; a recorder in tests).
// The runner calls these on its filter thread, and none of them may wait for a disk: Push hands
// the sample to a queue (and counts a full one); Begin and End, at trial boundaries, hand over
// what the runner has and leave the work (rows, metrics) to other threads.

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hsc/core/filter/filter_tick.hpp"
#include "hsc/core/filter/shared_control.hpp"
#include "hsc/core/metrics/trial_metrics.hpp"
#include "hsc/core/records/trial_status.hpp"
#include "hsc/device/messages.hpp"

namespace hsc::app {

/// One filter tick of a trial, as stored.
/// One filter tick of a trial, as the filter tick produced it (ARCHITECTURE §4).
using TickRecord = core::PeriodResult;

struct TrialBegin {
  int plan_index = 0;
  int set_index = 0;     ///< 0-based.
  int trial_in_set = 0;  ///< 0-based.
  int attempt = 1;
  std::string assistance;
  int control_index = 0;  ///< Of `control` in the plan's set_controls.
  const core::SharedControlParams* control = nullptr;
  const core::MetricParams* metrics = nullptr;
  std::uint64_t trial_id = 0;  ///< What the FilterCommands carry.
};

/// Timing quality control of one trial.
struct TrialTiming {
  std::int64_t filter_ticks = 0;
  std::int64_t missed_ticks = 0;    ///< Periods the loop was late by a whole period or more.
  double max_period_error_s = 0.0;  ///< Of the filter loop.
  std::int64_t device_ticks = 0;
  std::int64_t step_timeouts = 0;    ///< Lockstep replies that did not come in time.
  std::int64_t samples_dropped = 0;  ///< Samples the sink could not take (full queue).
};

/// The metric samples of one trial, handed from the runner to its sink at the trial's end so
/// that the metrics are computed off the filter thread. The runner owns a few of these, sized
/// once for a whole trial, and fills one again only after its `in_use` was cleared.
struct TrialSamples {
  std::vector<core::MetricSample> samples;  ///< One per filter tick of the trial.
  core::MetricParams params;
  /// Set by the runner while the buffer is a trial's; cleared (release) by whoever is done with
  /// it after the trial's end, from any thread.
  std::atomic<bool> in_use{false};

  /// The trial's metrics (ComputeTrialMetrics); empty when no sample was taken. Any thread; it
  /// takes time (the ergodic metric), so not the filter thread's.
  std::optional<core::TrialMetrics> ComputeMetrics() const {
    if (samples.empty()) return std::nullopt;
    return core::ComputeTrialMetrics(samples, params);
  }
};

struct TrialEnd {
  /// kComplete or kAborted: a runner ends a trial no other way (running and incomplete are the
  /// database's words for a trial that has not ended, or whose end was never reported).
  core::TrialStatus status = core::TrialStatus::kComplete;
  std::string reason;  ///< Why it was aborted.
  /// The trial's samples (never null): compute the metrics from them off the filter thread, then
  /// clear `in_use`.
  std::shared_ptr<TrialSamples> samples;
  TrialTiming timing;
};

class TrialSink {
 public:
  virtual ~TrialSink() = default;
  virtual void BeginTrial(const TrialBegin& begin) = 0;
  /// Never blocks; false when the sample could not be taken (the runner counts it).
  virtual bool Push(const TickRecord& record) = 0;
  /// The 1 kHz samples of this filter tick (optional; default drops them). Never blocks.
  virtual bool PushDeviceBatch(const device::DeviceSampleBatch& /*batch*/) { return true; }
  virtual void EndTrial(const TrialEnd& end) = 0;
  /// A problem of the sink's storage the operator should see (e.g. a trial row that waits for
  /// room), once each: true and the message in `out` when there is a new one. Never blocks.
  virtual bool TakeProblem(std::array<char, 160>* /*out*/) { return false; }
  /// Whether a trial may start now: false, with why in `out`, when its data could not be kept
  /// (e.g. too little free space for the database). Checked during each countdown. Never blocks.
  virtual bool ReadyForTrial(std::array<char, 160>* /*out*/) { return true; }
  /// Whether the next filter period's sample and `device_samples` 1 kHz samples would be taken
  /// now without waiting. A lockstep runner holds the device (no ticks) while this is false.
  /// Never blocks.
  virtual bool HasRoom(std::uint32_t /*device_samples*/) { return true; }
};

}  // namespace hsc::app
