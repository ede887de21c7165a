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

void ErgodicCoefficients(const MetricParams& params, std::span<const State> states,
                         std::span<double> coefficients) {
  const int count = params.ergodic_basis_per_dim;
  assert(coefficients.size() == static_cast<std::size_t>(count * count));
  std::fill(coefficients.begin(), coefficients.end(), 0.0);
  double row_theta[kMaxBasis];
  double row_theta_dot[kMaxBasis];
  for (const State& x : states) {
    CosineRow(ClampedTheta(params, x[kTheta]), params.ergodic_theta_half_range_rad, count,
              row_theta);
    CosineRow(ClampedThetaDot(params, x[kThetaDot]), params.ergodic_theta_dot_half_range_radps,
              count, row_theta_dot);
    for (int i = 0; i < count; ++i) {
      for (int j = 0; j < count; ++j)
        coefficients[i * count + j] += row_theta[i] * row_theta_dot[j];
    }
  }
  const double samples = static_cast<double>(states.size());
  for (int i = 0; i < count; ++i) {
    for (int j = 0; j < count; ++j) {
      coefficients[i * count + j] /= samples * ErgodicBasisNorm(params, i, j);
    }
  }
}

double ErgodicMetric(const MetricParams& params, std::span<const State> states) {
  Validate(params);
  if (states.empty()) {
    throw std::invalid_argument("ergodic metric: the trajectory is empty; expected samples");
  }
  const int count = params.ergodic_basis_per_dim;
  std::vector<double> c(static_cast<std::size_t>(count * count));
  ErgodicCoefficients(params, states, c);
  double metric = 0.0;
  for (int i = 0; i < count; ++i) {
    for (int j = 0; j < count; ++j) {
      const double lambda = std::pow(1.0 + i * i + j * j, -1.5);
      const double phi = ErgodicBasisFunction(params, i, j, 0.0, 0.0);
      const double difference = c[i * count + j] - phi;
      metric += lambda * difference * difference;
    }
  }
  return metric;
}

}  // namespace hsc::core
