#pragma once

// The ergodic metric (Mathew & Mezić 2011) of a (θ, θ̇) trajectory against a Dirac delta at
// (0, 0), on the cosine basis of the rectangle [−L_θ, L_θ] × [−L_θ̇, L_θ̇]:
//   F_k(x) = ∏_i cos(k_i π (x_i + L_i) / (2 L_i)) / h_k,  h_k² = ∫ ∏_i cos²(…) dx,
//   Λ_k = (1 + ‖k‖²)^(−3/2),  c_k = mean over samples of F_k,  φ_k = F_k(0, 0),
//   ε = Σ_k Λ_k (c_k − φ_k)²,  k_i = 0 … K − 1.
// θ is wrapped, θ̇ clamped to the domain.
// ε scales as 1/(4 L_θ L_θ̇) (the domain area): on a unit box it would be 4 L_θ L_θ̇ (40π by default)
// times larger (see core/README.md, "Scale of the ergodic metric").

#include <span>
#include <vector>

#include "hsc/core/metrics/trial_metrics.hpp"

namespace hsc::core {

/// h_k (analytic): ∏_i sqrt(2 L_i) for k_i = 0, sqrt(L_i) otherwise.
double ErgodicBasisNorm(const MetricParams& params, int k_theta, int k_theta_dot);

/// F_k at (θ, θ̇) (wrapped, clamped).
double ErgodicBasisFunction(const MetricParams& params, int k_theta, int k_theta_dot,
                            double theta_rad, double theta_dot_radps);

/// c_k for every k, row-major (index k_theta · K + k_theta_dot); coefficients.size() == K².
void ErgodicCoefficients(const MetricParams& params, std::span<const State> states,
                         std::span<double> coefficients);

/// ε. Throws std::invalid_argument for an empty trajectory or bad parameters.
double ErgodicMetric(const MetricParams& params, std::span<const State> states);

/// c_k and ε accumulated one state at a time (the same sums, in the same order, as the
/// functions above). After construction Add, Coefficients and Metric do not allocate.
class ErgodicAccumulator {
 public:
  /// Validates the parameters and sizes the K² sums. Throws std::invalid_argument.
  explicit ErgodicAccumulator(const MetricParams& params);

  void Reset();
  void Add(const State& x);
  int samples() const { return samples_; }

  /// c_k of the states added so far, row-major; coefficients.size() == K².
  void Coefficients(std::span<double> coefficients) const;
  /// ε of the states added so far. Throws std::invalid_argument when there are none.
  double Metric() const;

 private:
  MetricParams params_;
  std::vector<double> sums_;  ///< Σ over states of cos rows, before normalisation.
  int samples_ = 0;
};

}  // namespace hsc::core
