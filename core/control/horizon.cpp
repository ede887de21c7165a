#include "hsc/core/control/horizon.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hsc::core {
namespace {

// The model's constant coefficients: θ̈ = g_over_l sin θ + coupling u cos θ − viscous θ̇.
struct Coefficients {
  double g_over_l;
  double coupling;
  double viscous;
};

Coefficients CoefficientsOf(const CartPendulumParams& model) {
  const double l = model.length_m;
  return {model.gravity_mps2 / l, model.coupling == Coupling::kPaper ? 1.0 : -1.0 / l,
          model.damping / (model.mass_kg * l * l)};
}

// sin and cos of θ + d from those of θ: angle addition with Taylor series of sin d and cos d
// (truncation below 1e-19 for |d| ≤ 0.25), std::sin/std::cos for larger steps.
inline void ShiftSinCos(double theta, double s, double c, double d, double* s_out, double* c_out) {
  if (std::abs(d) <= 0.25) {
    const double d2 = d * d;
    const double sin_d =
        d * (1.0 - d2 * (1.0 / 6.0) *
                       (1.0 - d2 * (1.0 / 20.0) *
                                  (1.0 - d2 * (1.0 / 42.0) *
                                             (1.0 - d2 * (1.0 / 72.0) *
                                                        (1.0 - d2 * (1.0 / 110.0) *
                                                                   (1.0 - d2 * (1.0 / 156.0)))))));
    const double cos_d =
        1.0 -
        d2 * 0.5 *
            (1.0 -
             d2 * (1.0 / 12.0) *
                 (1.0 - d2 * (1.0 / 30.0) *
                            (1.0 - d2 * (1.0 / 56.0) *
                                       (1.0 - d2 * (1.0 / 90.0) * (1.0 - d2 * (1.0 / 132.0))))));
    *s_out = s * cos_d + c * sin_d;
    *c_out = c * cos_d - s * sin_d;
  } else {
    *s_out = std::sin(theta + d);
    *c_out = std::cos(theta + d);
  }
}

inline State Rate(const Coefficients& k, const State& x, double s, double c, double u) {
  return State(x[kThetaDot], k.g_over_l * s + k.coupling * u * c - k.viscous * x[kThetaDot],
               x[kCartVel], u);
}

// −∇l(x) − D_x f(x, u)ᵀ ρ, using the sparsity of D_x f.
inline State AdjointRate(const Coefficients& k, const CostParams& cost, const State& x, double s,
                         double c, double u, const State& rho) {
  const double a10 = k.g_over_l * c - k.coupling * u * s;
  const double theta = WrapAngle(x[kTheta]);
  return State(-cost.q_theta * theta - a10 * rho[kThetaDot],
               -cost.q_theta_dot * x[kThetaDot] - rho[kTheta] + k.viscous * rho[kThetaDot],
               -cost.q_cart_pos * x[kCartPos], -cost.q_cart_vel * x[kCartVel] - rho[kCartPos]);
}

inline double RunningStateCost(const CostParams& cost, const State& x) {
  const double theta = WrapAngle(x[kTheta]);
  return 0.5 * (cost.q_theta * theta * theta + cost.q_theta_dot * x[kThetaDot] * x[kThetaDot] +
                cost.q_cart_pos * x[kCartPos] * x[kCartPos] +
                cost.q_cart_vel * x[kCartVel] * x[kCartVel]);
}

// One RK4 step of node i under u; writes node i + 1 and its sin/cos.
inline void Advance(const Coefficients& k, double h, double u, int i, Horizon* hz) {
  const State& x = hz->x[i];
  const double s = hz->sin_theta[i];
  const double c = hz->cos_theta[i];
  const double theta = x[kTheta];
  double s2, c2, s3, c3, s4, c4;
  const State k1 = Rate(k, x, s, c, u);
  ShiftSinCos(theta, s, c, 0.5 * h * k1[kTheta], &s2, &c2);
  const State k2 = Rate(k, x + (0.5 * h) * k1, s2, c2, u);
  ShiftSinCos(theta, s, c, 0.5 * h * k2[kTheta], &s3, &c3);
  const State k3 = Rate(k, x + (0.5 * h) * k2, s3, c3, u);
  ShiftSinCos(theta, s, c, h * k3[kTheta], &s4, &c4);
  const State k4 = Rate(k, x + h * k3, s4, c4, u);
  const State increment = (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  hz->x[i + 1] = x + increment;
  ShiftSinCos(theta, s, c, increment[kTheta], &hz->sin_theta[i + 1], &hz->cos_theta[i + 1]);
}

// The state midway through step i by cubic Hermite interpolation, and its sin/cos.
inline State Midpoint(const Coefficients& k, const Horizon& hz, int i, double* s_mid,
                      double* c_mid) {
  const double u = hz.u[i];
  const State& x0 = hz.x[i];
  const State& x1 = hz.x[i + 1];
  const State f0 = Rate(k, x0, hz.sin_theta[i], hz.cos_theta[i], u);
  const State f1 = Rate(k, x1, hz.sin_theta[i + 1], hz.cos_theta[i + 1], u);
  const State mid = 0.5 * (x0 + x1) + (hz.step_s / 8.0) * (f0 - f1);
  ShiftSinCos(x0[kTheta], hz.sin_theta[i], hz.cos_theta[i], mid[kTheta] - x0[kTheta], s_mid, c_mid);
  return mid;
}

}  // namespace

void ResizeHorizon(int steps, double step_s, Horizon* horizon) {
  horizon->step_s = step_s;
  horizon->steps = steps;
  horizon->x.assign(steps + 1, State::Zero());
  horizon->sin_theta.assign(steps + 1, 0.0);
  horizon->cos_theta.assign(steps + 1, 1.0);
  horizon->u.assign(steps, 0.0);
  horizon->cost_to_node.assign(steps + 1, 0.0);
  horizon->rho.assign(steps + 1, State::Zero());
  horizon->cost = 0.0;
  horizon->adjoint_valid = false;
}

void SetHorizonStart(const State& x0, Horizon* horizon) {
  State start = x0;
  start[kTheta] = WrapAngle(x0[kTheta]);
  horizon->x[0] = start;
  horizon->sin_theta[0] = std::sin(start[kTheta]);
  horizon->cos_theta[0] = std::cos(start[kTheta]);
  horizon->cost_to_node[0] = 0.0;
  horizon->adjoint_valid = false;
}

bool SimulateHorizon(const CartPendulumParams& model, const CostParams& cost, double r_control,
                     int from, double cost_limit, Horizon* horizon) {
  const Coefficients k = CoefficientsOf(model);
  const double h = horizon->step_s;
  const int n = horizon->steps;
  horizon->adjoint_valid = false;
  double accumulated = horizon->cost_to_node[from];
  double stage_before = RunningStateCost(cost, horizon->x[from]);
  for (int i = from; i < n; ++i) {
    const double u = horizon->u[i];
    Advance(k, h, u, i, horizon);
    const double stage_after = RunningStateCost(cost, horizon->x[i + 1]);
    accumulated += 0.5 * h * (stage_before + stage_after) + 0.5 * h * r_control * u * u;
    horizon->cost_to_node[i + 1] = accumulated;
    // The running cost only grows: stop as soon as the limit is reached.
    if (accumulated >= cost_limit) return false;
    stage_before = stage_after;
  }
  accumulated += TerminalCost(cost, horizon->x[n]);
  horizon->cost = accumulated;
  return accumulated < cost_limit;
}

void SimulateLinearFeedback(const CartPendulumParams& model, const CostParams& cost,
                            const Eigen::Matrix<double, 1, 4>& gain, Horizon* horizon) {
  const Coefficients k = CoefficientsOf(model);
  const double h = horizon->step_s;
  const int n = horizon->steps;
  const double u_sat = model.u_sat_mps2;
  horizon->adjoint_valid = false;
  double accumulated = 0.0;
  double stage_before = RunningStateCost(cost, horizon->x[0]);
  for (int i = 0; i < n; ++i) {
    const State error = StateError(horizon->x[i]);
    const double u = std::clamp(-gain.dot(error), -u_sat, u_sat);
    horizon->u[i] = u;
    Advance(k, h, u, i, horizon);
    const double stage_after = RunningStateCost(cost, horizon->x[i + 1]);
    accumulated += 0.5 * h * (stage_before + stage_after) + 0.5 * h * cost.r_control * u * u;
    horizon->cost_to_node[i + 1] = accumulated;
    stage_before = stage_after;
  }
  horizon->cost = accumulated + TerminalCost(cost, horizon->x[n]);
}

void ComputeAdjoint(const CartPendulumParams& model, const CostParams& cost, const Horizon& horizon,
                    std::span<State> rho) {
  const Coefficients k = CoefficientsOf(model);
  const double h = horizon.step_s;
  const int n = horizon.steps;
  rho[n] = TerminalCostGradient(cost, horizon.x[n]);
  for (int i = n - 1; i >= 0; --i) {
    const double u = horizon.u[i];
    double s_mid, c_mid;
    const State mid = Midpoint(k, horizon, i, &s_mid, &c_mid);
    const State& r1 = rho[i + 1];
    const State k1 = AdjointRate(k, cost, horizon.x[i + 1], horizon.sin_theta[i + 1],
                                 horizon.cos_theta[i + 1], u, r1);
    const State k2 = AdjointRate(k, cost, mid, s_mid, c_mid, u, r1 - (0.5 * h) * k1);
    const State k3 = AdjointRate(k, cost, mid, s_mid, c_mid, u, r1 - (0.5 * h) * k2);
    const State k4 = AdjointRate(k, cost, horizon.x[i], horizon.sin_theta[i], horizon.cos_theta[i],
                                 u, r1 - h * k3);
    rho[i] = r1 - (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
}

double InputSensitivityOverStep(const CartPendulumParams& model, const CostParams& cost,
                                const Horizon& horizon, std::span<const State> rho, int i) {
  const Coefficients k = CoefficientsOf(model);
  const double h = horizon.step_s;
  const double u = horizon.u[i];
  double s_mid, c_mid;
  Midpoint(k, horizon, i, &s_mid, &c_mid);
  const State& x0 = horizon.x[i];
  const State& x1 = horizon.x[i + 1];
  const State rate0 =
      AdjointRate(k, cost, x0, horizon.sin_theta[i], horizon.cos_theta[i], u, rho[i]);
  const State rate1 =
      AdjointRate(k, cost, x1, horizon.sin_theta[i + 1], horizon.cos_theta[i + 1], u, rho[i + 1]);
  const State rho_mid = 0.5 * (rho[i] + rho[i + 1]) + (h / 8.0) * (rate0 - rate1);
  // ρᵀ ∂f/∂u with ∂f/∂u = [0, coupling cos θ, 0, 1].
  const double g0 = rho[i][kThetaDot] * k.coupling * horizon.cos_theta[i] + rho[i][kCartVel];
  const double g_mid = rho_mid[kThetaDot] * k.coupling * c_mid + rho_mid[kCartVel];
  const double g1 =
      rho[i + 1][kThetaDot] * k.coupling * horizon.cos_theta[i + 1] + rho[i + 1][kCartVel];
  return h / 6.0 * (g0 + 4.0 * g_mid + g1);
}

}  // namespace hsc::core
