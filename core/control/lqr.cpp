#include "hsc/core/control/lqr.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/QR>
#include <cmath>
#include <stdexcept>
#include <string>

namespace hsc::core {
namespace {

void RequireLqrWeight(const char* field, double value) {
  if (!std::isfinite(value) || value < 0.0) {
    throw std::invalid_argument(std::string("LQR parameter ") + field + " = " +
                                std::to_string(value) + ": expected a finite weight >= 0");
  }
}

void RequireBand(const char* enter_name, double enter, const char* exit_name, double exit) {
  if (!std::isfinite(enter) || !std::isfinite(exit) || enter <= 0.0 || exit < enter) {
    throw std::invalid_argument(std::string("handover parameters ") + enter_name + " = " +
                                std::to_string(enter) + ", " + exit_name + " = " +
                                std::to_string(exit) + ": expected 0 < " + enter_name +
                                " <= " + exit_name);
  }
}

bool IsHurwitz(const Eigen::MatrixXd& m) {
  const Eigen::VectorXcd eigenvalues = m.eigenvalues();
  for (Eigen::Index i = 0; i < eigenvalues.size(); ++i) {
    if (!(eigenvalues[i].real() < 0.0)) return false;
  }
  return true;
}

// Solves Mᵀ X + X M = −C by the Kronecker form (small n only).
Eigen::MatrixXd SolveLyapunov(const Eigen::MatrixXd& m, const Eigen::MatrixXd& c) {
  const Eigen::Index n = m.rows();
  Eigen::MatrixXd kron = Eigen::MatrixXd::Zero(n * n, n * n);
  const Eigen::MatrixXd mt = m.transpose();
  for (Eigen::Index j = 0; j < n; ++j) {
    // Column block j of vec(Mᵀ X) is Mᵀ X(:, j); of vec(X M) it is Σ_i M(i, j) X(:, i).
    kron.block(j * n, j * n, n, n) += mt;
    for (Eigen::Index i = 0; i < n; ++i) {
      kron.block(j * n, i * n, n, n) += m(i, j) * Eigen::MatrixXd::Identity(n, n);
    }
  }
  const Eigen::VectorXd rhs = -Eigen::Map<const Eigen::VectorXd>(c.data(), n * n);
  const Eigen::VectorXd solution = kron.fullPivLu().solve(rhs);
  Eigen::MatrixXd x = Eigen::Map<const Eigen::MatrixXd>(solution.data(), n, n);
  return 0.5 * (x + x.transpose());
}

}  // namespace

void Validate(const LqrParams& params) {
  RequireLqrWeight("q_theta", params.q_theta);
  RequireLqrWeight("q_theta_dot", params.q_theta_dot);
  RequireLqrWeight("q_cart_pos", params.q_cart_pos);
  RequireLqrWeight("q_cart_vel", params.q_cart_vel);
  if (!std::isfinite(params.r_control) || params.r_control <= 0.0) {
    throw std::invalid_argument("LQR parameter r_control = " + std::to_string(params.r_control) +
                                ": expected a finite weight > 0");
  }
}

void Validate(const HandoverParams& params) {
  RequireBand("enter_theta_rad", params.enter_theta_rad, "exit_theta_rad", params.exit_theta_rad);
  RequireBand("enter_theta_dot_radps", params.enter_theta_dot_radps, "exit_theta_dot_radps",
              params.exit_theta_dot_radps);
}

double CareRelativeResidual(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                            const Eigen::MatrixXd& q, const Eigen::MatrixXd& r,
                            const Eigen::MatrixXd& s) {
  const Eigen::MatrixXd quadratic = s * b * r.llt().solve(b.transpose()) * s;
  const Eigen::MatrixXd residual = a.transpose() * s + s * a - quadratic + q;
  const double scale = (a.transpose() * s).norm() + (s * a).norm() + quadratic.norm() + q.norm();
  return scale > 0.0 ? residual.norm() / scale : residual.norm();
}

LqrResult SolveContinuousLqr(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                             const Eigen::MatrixXd& q, const Eigen::MatrixXd& r) {
  const Eigen::Index n = a.rows();
  const Eigen::Index m = b.cols();
  if (a.cols() != n || b.rows() != n || q.rows() != n || q.cols() != n || r.rows() != m ||
      r.cols() != m || n == 0 || m == 0) {
    throw std::invalid_argument("LQR: inconsistent dimensions A " + std::to_string(a.rows()) + "x" +
                                std::to_string(a.cols()) + ", B " + std::to_string(b.rows()) + "x" +
                                std::to_string(b.cols()) + ", Q " + std::to_string(q.rows()) + "x" +
                                std::to_string(q.cols()) + ", R " + std::to_string(r.rows()) + "x" +
                                std::to_string(r.cols()) + ": expected A n×n, B n×m, Q n×n, R m×m");
  }
  const Eigen::LLT<Eigen::MatrixXd> r_llt(r);
  if (r_llt.info() != Eigen::Success) {
    throw std::invalid_argument("LQR: R is not positive definite");
  }
  const Eigen::MatrixXd g = b * r_llt.solve(b.transpose());

  // Matrix sign function of the Hamiltonian (Newton iteration with determinant scaling).
  Eigen::MatrixXd z(2 * n, 2 * n);
  z << a, -g, -q, -a.transpose();
  for (int iteration = 0; iteration < 100; ++iteration) {
    const Eigen::FullPivLU<Eigen::MatrixXd> lu(z);
    if (!lu.isInvertible()) {
      throw std::invalid_argument(
          "LQR: the Hamiltonian has eigenvalues on the imaginary axis; expected (A, B) "
          "stabilisable and (A, Q) detectable");
    }
    const double scale = std::pow(std::abs(lu.determinant()), -1.0 / static_cast<double>(2 * n));
    const Eigen::MatrixXd next = 0.5 * (scale * z + lu.inverse() / scale);
    const double change = (next - z).norm();
    z = next;
    if (change <= 1e-13 * z.norm()) break;
  }
  // The stable invariant subspace is the null space of sign(H) + I, spanned by [I; S].
  const Eigen::MatrixXd w11 = z.topLeftCorner(n, n);
  const Eigen::MatrixXd w12 = z.topRightCorner(n, n);
  const Eigen::MatrixXd w21 = z.bottomLeftCorner(n, n);
  const Eigen::MatrixXd w22 = z.bottomRightCorner(n, n);
  Eigen::MatrixXd lhs(2 * n, n);
  lhs << w12, w22 + Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd rhs(2 * n, n);
  rhs << w11 + Eigen::MatrixXd::Identity(n, n), w21;
  Eigen::MatrixXd s = lhs.colPivHouseholderQr().solve(-rhs);
  s = 0.5 * (s + s.transpose());

  // Newton–Kleinman refinement from the (stabilising) sign-function solution.
  Eigen::MatrixXd k = r_llt.solve(b.transpose() * s);
  if (!s.allFinite() || !IsHurwitz(a - b * k)) {
    throw std::invalid_argument(
        "LQR: no stabilising solution of the Riccati equation; expected (A, B) stabilisable");
  }
  for (int iteration = 0; iteration < 8; ++iteration) {
    const Eigen::MatrixXd closed = a - b * k;
    const Eigen::MatrixXd next = SolveLyapunov(closed, q + k.transpose() * r * k);
    const double change = (next - s).norm();
    s = next;
    k = r_llt.solve(b.transpose() * s);
    if (change <= 1e-15 * s.norm()) break;
  }
  if (!IsHurwitz(a - b * k)) {
    throw std::invalid_argument("LQR: the refined gain does not stabilise (A, B)");
  }
  return {k, s};
}

LqrResult UprightLqr(const CartPendulumParams& model, const LqrParams& params) {
  StateJacobian a;
  InputJacobian b;
  DynamicsJacobians(model, State::Zero(), 0.0, &a, &b);
  const Eigen::Vector4d weights(params.q_theta, params.q_theta_dot, params.q_cart_pos,
                                params.q_cart_vel);
  const Eigen::MatrixXd q = weights.asDiagonal();
  const Eigen::MatrixXd r = Eigen::MatrixXd::Constant(1, 1, params.r_control);
  return SolveContinuousLqr(a, b, q, r);
}

}  // namespace hsc::core
