#pragma once

// Continuous-time LQR: solves the algebraic Riccati equation
//   Aᵀ S + S A − S B R⁻¹ Bᵀ S + Q = 0
// with Eigen (the matrix sign function of the Hamiltonian for a first stabilising solution, then
// Newton–Kleinman refinement), returning the gain K = R⁻¹ Bᵀ S and S. Setup-time code: it
// allocates and may throw.

#include <Eigen/Core>

#include "hsc/core/model/cart_pendulum.hpp"

namespace hsc::core {

/// Weights of the LQR at upright (on the linearisation at x = 0, u = 0). Defaults equal the
/// state cost's Q and R so the two controllers pursue the same goal.
struct LqrParams {
  double q_theta = 200.0;
  double q_theta_dot = 0.0;
  double q_cart_pos = 50.0;
  double q_cart_vel = 10.0;
  double r_control = 0.3;
  bool operator==(const LqrParams&) const = default;
};

/// When the composite controller hands over between SAC and LQR (hysteresis): LQR takes over
/// when |θ| < enter_theta_rad and |θ̇| < enter_theta_dot_radps, and hands back when
/// |θ| > exit_theta_rad or |θ̇| > exit_theta_dot_radps.
struct HandoverParams {
  double enter_theta_rad = 0.15;
  double enter_theta_dot_radps = 0.6;
  double exit_theta_rad = 0.25;
  double exit_theta_dot_radps = 1.0;
  bool operator==(const HandoverParams&) const = default;
};

/// Throws std::invalid_argument naming the field for a negative/non-finite weight or R ≤ 0.
void Validate(const LqrParams& params);
/// Throws std::invalid_argument unless 0 < enter ≤ exit for both the angle and the rate.
void Validate(const HandoverParams& params);

/// {K, S}: u = −K x, S the stabilising solution of the CARE.
struct LqrResult {
  Eigen::MatrixXd K;  ///< m × n.
  Eigen::MatrixXd S;  ///< n × n, symmetric positive semi-definite.
};

/// Solves the CARE for (A, B, Q, R). Throws std::invalid_argument when the dimensions disagree,
/// R is not positive definite, or no stabilising solution is found (e.g. (A, B) not
/// stabilisable).
LqrResult SolveContinuousLqr(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                             const Eigen::MatrixXd& q, const Eigen::MatrixXd& r);

/// ‖Aᵀ S + S A − S B R⁻¹ Bᵀ S + Q‖_F divided by the sum of the norms of its terms.
double CareRelativeResidual(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                            const Eigen::MatrixXd& q, const Eigen::MatrixXd& r,
                            const Eigen::MatrixXd& s);

/// The cart-pendulum's LQR at upright: linearisation of `model` at x = 0, u = 0, weights from
/// `params`. K is 1 × 4.
LqrResult UprightLqr(const CartPendulumParams& model, const LqrParams& params);

}  // namespace hsc::core
