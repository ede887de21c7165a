#include "hsc/core/metrics/trial_metrics.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "hsc/core/metrics/trial_metrics_accumulator.hpp"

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
  TrialMetricsAccumulator accumulator(params);
  for (const MetricSample& sample : samples) accumulator.Add(sample);
  return accumulator.Result();
}

}  // namespace hsc::core
