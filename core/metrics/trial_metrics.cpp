#include "hsc/core/metrics/trial_metrics.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "hsc/core/metrics/ergodic_metric.hpp"

namespace hsc::core {
namespace {

void RequirePositive(const char* field, double value) {
  if (!std::isfinite(value) || value <= 0.0) {
    throw std::invalid_argument(std::string("metric parameter ") + field + " = " +
                                std::to_string(value) + ": expected a finite value > 0");
  }
}

}  // namespace

std::string_view ToString(RmsVariant variant) {
  return variant == RmsVariant::kAngleOnly ? "angle-only" : "full-state";
}

RmsVariant ParseRmsVariant(std::string_view text) {
  if (text == "angle-only") return RmsVariant::kAngleOnly;
  if (text == "full-state") return RmsVariant::kFullState;
  throw std::invalid_argument("RMS variant: '" + std::string(text) +
                              "' is not a variant; expected 'angle-only' or 'full-state'");
}

void Validate(const MetricParams& params) {
  RequirePositive("sample_period_s", params.sample_period_s);
  RequirePositive("region_theta_rad", params.region_theta_rad);
  RequirePositive("region_theta_dot_radps", params.region_theta_dot_radps);
  RequirePositive("ergodic_theta_half_range_rad", params.ergodic_theta_half_range_rad);
  RequirePositive("ergodic_theta_dot_half_range_radps", params.ergodic_theta_dot_half_range_radps);
  if (params.ergodic_basis_per_dim < 1 || params.ergodic_basis_per_dim > 64) {
    throw std::invalid_argument(
        "metric parameter ergodic_basis_per_dim = " + std::to_string(params.ergodic_basis_per_dim) +
        ": expected an integer in [1, 64]");
  }
  if (!std::isfinite(params.pra_deadband_mps2) || params.pra_deadband_mps2 < 0.0) {
    throw std::invalid_argument(
        "metric parameter pra_deadband_mps2 = " + std::to_string(params.pra_deadband_mps2) +
        ": expected a finite value >= 0");
  }
}

bool InSuccessRegion(const MetricParams& params, const State& x) {
  return std::abs(WrapAngle(x[kTheta])) <= params.region_theta_rad &&
         std::abs(x[kThetaDot]) <= params.region_theta_dot_radps;
}

TrialMetrics ComputeTrialMetrics(std::span<const MetricSample> samples,
                                 const MetricParams& params) {
  Validate(params);
  if (samples.empty()) {
    throw std::invalid_argument("trial metrics: the trial has no samples; expected at least one");
  }
  const double period = params.sample_period_s;
  const double n = static_cast<double>(samples.size());
  TrialMetrics metrics;
  metrics.duration_s = n * period;
  metrics.time_to_success_s = metrics.duration_s;

  double squares = 0.0;
  int in_region = 0;
  bool criterion = false;
  bool shadow = false;
  std::vector<State> states;
  states.reserve(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const MetricSample& sample = samples[i];
    const State error = [&] {
      State e = sample.x;
      e[kTheta] = WrapAngle(e[kTheta]);
      return e;
    }();
    if (InSuccessRegion(params, sample.x)) {
      if (!metrics.success) metrics.time_to_success_s = static_cast<double>(i) * period;
      metrics.success = true;
      ++in_region;
    }
    squares += params.rms_variant == RmsVariant::kAngleOnly ? error[kTheta] * error[kTheta]
                                                            : error.squaredNorm();
    states.push_back(sample.x);
    const bool action = std::abs(sample.u_user) > params.pra_deadband_mps2;
    if (sample.criterion_evaluated) {
      criterion = true;
      if (action) {
        ++metrics.actions;
        if (!sample.accepted) ++metrics.rejected_actions;
      }
    }
    if (sample.shadow_evaluated) {
      shadow = true;
      if (action && !sample.shadow_accepted) ++metrics.shadow_rejected_actions;
    }
  }
  metrics.balance_time_s = in_region * period;
  metrics.rms_error = std::sqrt(squares / n) / std::numbers::pi;
  metrics.ergodic_metric = ErgodicMetric(params, states);

  // Actions are counted over the samples a criterion judged; the shadow's share the same inputs.
  int shadow_actions = 0;
  for (const MetricSample& sample : samples) {
    if (sample.shadow_evaluated && std::abs(sample.u_user) > params.pra_deadband_mps2) {
      ++shadow_actions;
    }
  }
  if (criterion) {
    metrics.pra =
        metrics.actions > 0 ? static_cast<double>(metrics.rejected_actions) / metrics.actions : 0.0;
  }
  if (shadow) {
    metrics.shadow_pra = shadow_actions > 0
                             ? static_cast<double>(metrics.shadow_rejected_actions) / shadow_actions
                             : 0.0;
  }
  return metrics;
}

}  // namespace hsc::core
