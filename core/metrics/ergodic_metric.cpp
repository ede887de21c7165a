#include "hsc/core/metrics/ergodic_metric.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

namespace hsc::core {
namespace {

constexpr int kMaxBasis = 64;

// cos(k π (v + L) / (2 L)) for k = 0 … K − 1, by the Chebyshev recurrence.
void CosineRow(double value, double half_range, int count, double* out) {
  const double angle = std::numbers::pi * (value + half_range) / (2.0 * half_range);
  const double c1 = std::cos(angle);
  out[0] = 1.0;
  if (count > 1) out[1] = c1;
  for (int k = 2; k < count; ++k) out[k] = 2.0 * c1 * out[k - 1] - out[k - 2];
}

double ClampedTheta(const MetricParams& params, double theta_rad) {
  const double l = params.ergodic_theta_half_range_rad;
  return std::clamp(WrapAngle(theta_rad), -l, l);
}

double ClampedThetaDot(const MetricParams& params, double theta_dot_radps) {
  const double l = params.ergodic_theta_dot_half_range_radps;
  return std::clamp(theta_dot_radps, -l, l);
}

}  // namespace

double ErgodicBasisNorm(const MetricParams& params, int k_theta, int k_theta_dot) {
  const double l0 = params.ergodic_theta_half_range_rad;
  const double l1 = params.ergodic_theta_dot_half_range_radps;
  return std::sqrt(k_theta == 0 ? 2.0 * l0 : l0) * std::sqrt(k_theta_dot == 0 ? 2.0 * l1 : l1);
}

double ErgodicBasisFunction(const MetricParams& params, int k_theta, int k_theta_dot,
                            double theta_rad, double theta_dot_radps) {
  const double l0 = params.ergodic_theta_half_range_rad;
  const double l1 = params.ergodic_theta_dot_half_range_radps;
  const double theta = ClampedTheta(params, theta_rad);
  const double theta_dot = ClampedThetaDot(params, theta_dot_radps);
  return std::cos(k_theta * std::numbers::pi * (theta + l0) / (2.0 * l0)) *
         std::cos(k_theta_dot * std::numbers::pi * (theta_dot + l1) / (2.0 * l1)) /
         ErgodicBasisNorm(params, k_theta, k_theta_dot);
}

ErgodicAccumulator::ErgodicAccumulator(const MetricParams& params) : params_(params) {
  Validate(params_);
  const int count = params_.ergodic_basis_per_dim;
  sums_.assign(static_cast<std::size_t>(count * count), 0.0);
}

void ErgodicAccumulator::Reset() {
  std::fill(sums_.begin(), sums_.end(), 0.0);
  samples_ = 0;
}

void ErgodicAccumulator::Add(const State& x) {
  const int count = params_.ergodic_basis_per_dim;
  double row_theta[kMaxBasis];
  double row_theta_dot[kMaxBasis];
  CosineRow(ClampedTheta(params_, x[kTheta]), params_.ergodic_theta_half_range_rad, count,
            row_theta);
  CosineRow(ClampedThetaDot(params_, x[kThetaDot]), params_.ergodic_theta_dot_half_range_radps,
            count, row_theta_dot);
  for (int i = 0; i < count; ++i) {
    for (int j = 0; j < count; ++j) sums_[i * count + j] += row_theta[i] * row_theta_dot[j];
  }
  ++samples_;
}

void ErgodicAccumulator::Coefficients(std::span<double> coefficients) const {
  const int count = params_.ergodic_basis_per_dim;
  assert(coefficients.size() == static_cast<std::size_t>(count * count));
  const double samples = static_cast<double>(samples_);
  for (int i = 0; i < count; ++i) {
    for (int j = 0; j < count; ++j) {
      coefficients[i * count + j] =
          sums_[i * count + j] / (samples * ErgodicBasisNorm(params_, i, j));
    }
  }
}

double ErgodicAccumulator::Metric() const {
  if (samples_ == 0) {
    throw std::invalid_argument("ergodic metric: the trajectory is empty; expected samples");
  }
  const int count = params_.ergodic_basis_per_dim;
  const double samples = static_cast<double>(samples_);
  double metric = 0.0;
  for (int i = 0; i < count; ++i) {
    for (int j = 0; j < count; ++j) {
      const double c = sums_[i * count + j] / (samples * ErgodicBasisNorm(params_, i, j));
      const double lambda = std::pow(1.0 + i * i + j * j, -1.5);
      const double phi = ErgodicBasisFunction(params_, i, j, 0.0, 0.0);
      const double difference = c - phi;
      metric += lambda * difference * difference;
    }
  }
  return metric;
}

void ErgodicCoefficients(const MetricParams& params, std::span<const State> states,
                         std::span<double> coefficients) {
  ErgodicAccumulator accumulator(params);
  for (const State& x : states) accumulator.Add(x);
  accumulator.Coefficients(coefficients);
}

double ErgodicMetric(const MetricParams& params, std::span<const State> states) {
  ErgodicAccumulator accumulator(params);
  for (const State& x : states) accumulator.Add(x);
  return accumulator.Metric();
}

}  // namespace hsc::core
