#pragma once

// State cost l(x) = ½ x̃ᵀ Q x̃ with the angle wrapped (ARCHITECTURE §3), its gradient, the optional
// quadratic terminal cost m(x) = ½ x̃ᵀ P x̃, and the control weight R of SAC's objective
// J_sac = ∫ l(x) + ½ R u² dt + m. The goal x_d is the upright at rest over the track's centre
// (x_d = 0), so x̃ = [wrap(θ), θ̇, x_c, ẋ_c]. Every function is real-time safe.

#include "hsc/core/model/cart_pendulum.hpp"

namespace hsc::core {

/// Weights of the costs. Stored with each trial. Defaults: Q = diag(200, 0, 50, 10), R = 0.3,
/// no terminal cost.
struct CostParams {
  double q_theta = 200.0;    ///< Q on wrap(θ), 1/rad².
  double q_theta_dot = 0.0;  ///< Q on θ̇, s²/rad².
  double q_cart_pos = 50.0;  ///< Q on x_c, 1/m².
  double q_cart_vel = 10.0;  ///< Q on ẋ_c, s²/m².
  double r_control = 0.3;    ///< R on u in SAC's objective, s⁴/m².
  double p_theta = 0.0;      ///< Terminal weight on wrap(θ) (P), 1/rad².
  double p_theta_dot = 0.0;  ///< Terminal weight on θ̇.
  double p_cart_pos = 0.0;   ///< Terminal weight on x_c.
  double p_cart_vel = 0.0;   ///< Terminal weight on ẋ_c.
  bool operator==(const CostParams&) const = default;
};

/// Throws std::invalid_argument naming the field when a weight is negative or not finite, or
/// when r_control is not positive.
void Validate(const CostParams& params);

/// x̃ = x − x_d with θ wrapped to (−π, π].
State StateError(const State& x);

/// l(x) = ½ x̃ᵀ Q x̃.
double StateCost(const CostParams& params, const State& x);

/// ∇l(x) = Q x̃ (with the wrapped angle; the gradient jumps at θ = ±π).
State StateCostGradient(const CostParams& params, const State& x);

/// m(x) = ½ x̃ᵀ P x̃.
double TerminalCost(const CostParams& params, const State& x);

/// ∇m(x) = P x̃.
State TerminalCostGradient(const CostParams& params, const State& x);

/// SAC's running cost l(x) + ½ R u².
double SacRunningCost(const CostParams& params, const State& x, double u);

}  // namespace hsc::core
