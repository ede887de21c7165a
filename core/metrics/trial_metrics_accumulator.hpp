#pragma once

// The trial metrics (ARCHITECTURE §3) accumulated one filter period at a time. ComputeTrialMetrics
// runs a trial's samples through it, and the session runner adds each period as it happens, so
// the live figures on the operator's console and the metrics stored with the trial come from the
// same rules by construction. After construction Add and Result do not allocate: both are
// real-time safe.

#include "hsc/core/metrics/ergodic_metric.hpp"
#include "hsc/core/metrics/trial_metrics.hpp"

namespace hsc::core {

/// What one sample added to the counts.
struct MetricIncrement {
  bool in_region = false;  ///< The state is in the success region.
  bool action = false;     ///< |u_user| above the dead-band and an applied criterion judged it.
  bool rejected_action = false;  ///< An action the applied criterion rejected.
};

class TrialMetricsAccumulator {
 public:
  /// Validates the parameters and sizes the ergodic sums. Throws std::invalid_argument.
  explicit TrialMetricsAccumulator(const MetricParams& params);

  /// Start of a trial: no samples.
  void Reset();

  /// Adds the next sample of the trial (samples are t_s apart, in order).
  MetricIncrement Add(const MetricSample& sample);

  int samples() const { return samples_; }
  bool success() const { return first_in_region_ >= 0; }
  double balance_time_s() const { return in_region_ * params_.sample_period_s; }
  int actions() const { return actions_; }
  int rejected_actions() const { return rejected_actions_; }
  const MetricParams& params() const { return params_; }

  /// The metrics of the samples added so far. Throws std::invalid_argument when there are none.
  TrialMetrics Result() const;

 private:
  MetricParams params_;
  ErgodicAccumulator ergodic_;
  int samples_ = 0;
  int first_in_region_ = -1;
  int in_region_ = 0;
  double squares_ = 0.0;
  int actions_ = 0;
  int rejected_actions_ = 0;
  bool criterion_ = false;
  bool shadow_ = false;
  int shadow_actions_ = 0;
  int shadow_rejected_actions_ = 0;
};

}  // namespace hsc::core
