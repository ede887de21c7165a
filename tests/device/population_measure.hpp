#pragma once

// Shared by the calibration test and the calibration measurement tool: unassisted trials of
// a protocol's task for synthetic participants, summarised as the paper's unassisted column.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "hsc/core/metrics/trial_metrics.hpp"
#include "hsc/device/participant_spec.hpp"
#include "hsc/device/synthetic_participant.hpp"
#include "hsc/device/unassisted_trials.hpp"
#include "hsc/protocols/protocol_loader.hpp"

namespace hsc::device::test {

struct Measured {
  int trials = 0;
  double success_rate = 0.0;
  double balance_time_s = 0.0;
  double time_to_success_s = 0.0;
  double rms_error = 0.0;
};

/// The harness options and metric parameters of a protocol file (its task, timing and
/// metrics).
struct ProtocolSetup {
  UnassistedTrialsOptions options;
  core::MetricParams metrics;
};

inline ProtocolSetup SetupFromProtocol(const std::string& path) {
  const protocols::Protocol protocol = protocols::LoadProtocolFile(path);
  ProtocolSetup setup;
  setup.options.config.task = protocol.controller.model;
  setup.options.config.k_cart = protocol.task.cart_per_arm;
  setup.options.filter_period_s = protocol.controller.period_s;
  setup.options.trial_s = protocol.timing.trial_duration_s;
  setup.options.countdown_s = protocol.timing.countdown_s;
  setup.options.rest_s = protocol.timing.rest_between_trials_s;
  setup.options.initial_theta_rad = protocol.task.initial_theta_rad;
  setup.metrics = protocol.metrics;
  return setup;
}

/// `trials` unassisted trials of one synthetic participant, added to *sum.
inline void MeasureParticipant(const ProtocolSetup& setup, double skill, std::uint64_t seed,
                               int trials, Measured* sum) {
  UnassistedTrials run(setup.options,
                       std::make_unique<SyntheticParticipant>(
                           ParticipantContextFor(setup.options.config), skill, seed));
  for (int t = 0; t < trials; ++t) {
    const core::TrialMetrics m = core::ComputeTrialMetrics(run.RunTrial(), setup.metrics);
    ++sum->trials;
    sum->success_rate += m.success ? 1.0 : 0.0;
    sum->balance_time_s += m.balance_time_s;
    sum->time_to_success_s += m.time_to_success_s;
    sum->rms_error += m.rms_error;
  }
}

/// Sums to means.
inline Measured Mean(Measured sum) {
  if (sum.trials == 0) return sum;
  const double n = sum.trials;
  sum.success_rate /= n;
  sum.balance_time_s /= n;
  sum.time_to_success_s /= n;
  sum.rms_error /= n;
  return sum;
}

}  // namespace hsc::device::test
