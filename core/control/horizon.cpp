#include "hsc/core/control/horizon.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <type_traits>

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

// The same arithmetic, operation for operation, in N SIMD lanes (one horizon each). Eigen's
// coefficient-wise array operations are IEEE operations on each lane, so a lane computes the
// bits the scalar functions above compute; the parenthesisation below is theirs.
template <int N>
using Lanes = Eigen::Array<double, N, 1>;

// An argument that takes N from the other arguments (and so accepts an expression).
template <int N>
using LanesArg = std::type_identity_t<Lanes<N>>;

// A state per lane, the components apart (θ, θ̇, x_c, ẋ_c).
template <int N>
struct StateLanes {
  Lanes<N> theta, theta_dot, cart_pos, cart_vel;
};

template <int N>
inline void ShiftSinCosLanes(const Lanes<N>& theta, const Lanes<N>& s, const Lanes<N>& c,
                             const LanesArg<N>& d, Lanes<N>* s_out, Lanes<N>* c_out) {
  const Lanes<N> d2 = d * d;
  const Lanes<N> sin_d =
      d * (1.0 - d2 * (1.0 / 6.0) *
                     (1.0 - d2 * (1.0 / 20.0) *
                                (1.0 - d2 * (1.0 / 42.0) *
                                           (1.0 - d2 * (1.0 / 72.0) *
                                                      (1.0 - d2 * (1.0 / 110.0) *
                                                                 (1.0 - d2 * (1.0 / 156.0)))))));
  const Lanes<N> cos_d =
      1.0 -
      d2 * 0.5 *
          (1.0 -
           d2 * (1.0 / 12.0) *
               (1.0 - d2 * (1.0 / 30.0) *
                          (1.0 - d2 * (1.0 / 56.0) *
                                     (1.0 - d2 * (1.0 / 90.0) * (1.0 - d2 * (1.0 / 132.0))))));
  *s_out = s * cos_d + c * sin_d;
  *c_out = c * cos_d - s * sin_d;
  // A lane whose increment is beyond the series' range (or not a number) takes ShiftSinCos's
  // other branch.
  if (!(d.abs() <= 0.25).all()) {
    for (int j = 0; j < N; ++j) {
      if (!(std::abs(d[j]) <= 0.25)) {
        (*s_out)[j] = std::sin(theta[j] + d[j]);
        (*c_out)[j] = std::cos(theta[j] + d[j]);
      }
    }
  }
}

// Rate's θ̈ in every lane.
template <int N>
inline Lanes<N> AngularAccelerationLanes(const Coefficients& k, const Lanes<N>& theta_dot,
                                         const Lanes<N>& s, const Lanes<N>& c, const Lanes<N>& u) {
  return k.g_over_l * s + k.coupling * u * c - k.viscous * theta_dot;
}

template <int N>
inline Lanes<N> RunningStateCostLanes(const CostParams& cost, const StateLanes<N>& x) {
  Lanes<N> theta = x.theta;
  if (!((x.theta > -std::numbers::pi) && (x.theta <= std::numbers::pi)).all()) {
    for (int j = 0; j < N; ++j) theta[j] = WrapAngle(x.theta[j]);
  }
  return 0.5 *
         (cost.q_theta * theta * theta + cost.q_theta_dot * x.theta_dot * x.theta_dot +
          cost.q_cart_pos * x.cart_pos * x.cart_pos + cost.q_cart_vel * x.cart_vel * x.cart_vel);
}

// Advance in every lane: one RK4 step of x (with its sin/cos s, c) under u, in place. Rate's
// first, third and fourth components are θ̇, ẋ_c and u; the stage states' angles are never used.
template <int N>
inline void AdvanceLanes(const Coefficients& k, double h, const Lanes<N>& u, StateLanes<N>* x,
                         Lanes<N>* s, Lanes<N>* c) {
  const double half_h = 0.5 * h;
  const Lanes<N> k1_0 = x->theta_dot;
  const Lanes<N> k1_1 = AngularAccelerationLanes(k, x->theta_dot, *s, *c, u);
  const Lanes<N> k1_2 = x->cart_vel;
  Lanes<N> s2, c2, s3, c3, s4, c4;
  ShiftSinCosLanes(x->theta, *s, *c, half_h * k1_0, &s2, &c2);
  const Lanes<N> k2_0 = x->theta_dot + half_h * k1_1;
  const Lanes<N> k2_1 = AngularAccelerationLanes(k, k2_0, s2, c2, u);
  const Lanes<N> k2_2 = x->cart_vel + half_h * u;
  ShiftSinCosLanes(x->theta, *s, *c, half_h * k2_0, &s3, &c3);
  const Lanes<N> k3_0 = x->theta_dot + half_h * k2_1;
  const Lanes<N> k3_1 = AngularAccelerationLanes(k, k3_0, s3, c3, u);
  const Lanes<N> k3_2 = x->cart_vel + half_h * u;
  ShiftSinCosLanes(x->theta, *s, *c, h * k3_0, &s4, &c4);
  const Lanes<N> k4_0 = x->theta_dot + h * k3_1;
  const Lanes<N> k4_1 = AngularAccelerationLanes(k, k4_0, s4, c4, u);
  const Lanes<N> k4_2 = x->cart_vel + h * u;
  const double sixth_h = h / 6.0;
  const Lanes<N> increment_0 = sixth_h * (k1_0 + 2.0 * k2_0 + 2.0 * k3_0 + k4_0);
  const Lanes<N> increment_1 = sixth_h * (k1_1 + 2.0 * k2_1 + 2.0 * k3_1 + k4_1);
  const Lanes<N> increment_2 = sixth_h * (k1_2 + 2.0 * k2_2 + 2.0 * k3_2 + k4_2);
  const Lanes<N> increment_3 = sixth_h * (u + 2.0 * u + 2.0 * u + u);
  const Lanes<N> theta = x->theta;
  const Lanes<N> s0 = *s;
  const Lanes<N> c0 = *c;
  x->theta = theta + increment_0;
  x->theta_dot += increment_1;
  x->cart_pos += increment_2;
  x->cart_vel += increment_3;
  ShiftSinCosLanes(theta, s0, c0, increment_0, s, c);
}

// AdjointRate in every lane; x and rho as components.
template <int N>
inline void AdjointRateLanes(const Coefficients& k, const CostParams& cost, const StateLanes<N>& x,
                             const Lanes<N>& s, const Lanes<N>& c, const Lanes<N>& u,
                             const StateLanes<N>& rho, StateLanes<N>* rate) {
  const Lanes<N> a10 = k.g_over_l * c - k.coupling * u * s;
  Lanes<N> theta = x.theta;
  if (!((x.theta > -std::numbers::pi) && (x.theta <= std::numbers::pi)).all()) {
    for (int j = 0; j < N; ++j) theta[j] = WrapAngle(x.theta[j]);
  }
  rate->theta = -cost.q_theta * theta - a10 * rho.theta_dot;
  rate->theta_dot = -cost.q_theta_dot * x.theta_dot - rho.theta + k.viscous * rho.theta_dot;
  rate->cart_pos = -cost.q_cart_pos * x.cart_pos;
  rate->cart_vel = -cost.q_cart_vel * x.cart_vel - rho.cart_pos;
}

// rho − a · rate, component by component.
template <int N>
inline StateLanes<N> StepBack(const StateLanes<N>& rho, double a, const StateLanes<N>& rate) {
  return {rho.theta - a * rate.theta, rho.theta_dot - a * rate.theta_dot,
          rho.cart_pos - a * rate.cart_pos, rho.cart_vel - a * rate.cart_vel};
}

// Lane j of the states: component by component.
template <int N>
inline void SetLane(const State& x, int j, StateLanes<N>* lanes) {
  lanes->theta[j] = x[kTheta];
  lanes->theta_dot[j] = x[kThetaDot];
  lanes->cart_pos[j] = x[kCartPos];
  lanes->cart_vel[j] = x[kCartVel];
}

template <int N>
inline State Lane(const StateLanes<N>& lanes, int j) {
  return State(lanes.theta[j], lanes.theta_dot[j], lanes.cart_pos[j], lanes.cart_vel[j]);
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

int SimulateCandidates(const CartPendulumParams& model, const CostParams& cost, double r_control,
                       const Horizon& nominal, std::span<const CandidateSchedule> candidates,
                       double cost_limit, std::span<Horizon* const> out) {
  using L = Lanes<kCandidateLanes>;
  const Coefficients k = CoefficientsOf(model);
  const double h = nominal.step_s;
  const int n = nominal.steps;
  const int count = std::min(static_cast<int>(candidates.size()), kCandidateLanes);
  // Every lane starts at the earliest begin; before its own begin a lane follows the nominal's
  // schedule and so recomputes the nominal's nodes and partial costs bit for bit.
  int first = n;
  for (int j = 0; j < count; ++j) first = std::min(first, candidates[j].begin);
  if (count == 0) return -1;
  first = std::max(first, 0);
  const State& start = nominal.x[first];
  StateLanes<kCandidateLanes> x{L::Constant(start[kTheta]), L::Constant(start[kThetaDot]),
                                L::Constant(start[kCartPos]), L::Constant(start[kCartVel])};
  L s = L::Constant(nominal.sin_theta[first]);
  L c = L::Constant(nominal.cos_theta[first]);
  L accumulated = L::Constant(nominal.cost_to_node[first]);
  L stage_before = L::Constant(RunningStateCost(cost, start));
  bool alive[kCandidateLanes] = {};
  for (int j = 0; j < count; ++j) alive[j] = true;
  const double half_h = 0.5 * h;
  const double half_h_r = 0.5 * h * r_control;
  L u;
  for (int i = first; i < n; ++i) {
    for (int j = 0; j < kCandidateLanes; ++j) {
      const bool inserted = j < count && i >= candidates[j].begin && i < candidates[j].end;
      u[j] = inserted ? candidates[j].action : nominal.u[i];
    }
    AdvanceLanes(k, h, u, &x, &s, &c);
    const L stage_after = RunningStateCostLanes(cost, x);
    accumulated += half_h * (stage_before + stage_after) + half_h_r * u * u;
    stage_before = stage_after;
    bool any_alive = false;
    for (int j = 0; j < count; ++j) {
      if (!alive[j]) continue;
      Horizon& lane = *out[j];
      lane.x[i + 1] = State(x.theta[j], x.theta_dot[j], x.cart_pos[j], x.cart_vel[j]);
      lane.sin_theta[i + 1] = s[j];
      lane.cos_theta[i + 1] = c[j];
      lane.cost_to_node[i + 1] = accumulated[j];
      // The running cost only grows: a lane stops once it reaches the limit (from its begin on,
      // where SimulateHorizon starts checking).
      if (i >= candidates[j].begin && accumulated[j] >= cost_limit) alive[j] = false;
      any_alive = any_alive || alive[j];
    }
    if (!any_alive) return -1;
  }
  for (int j = 0; j < count; ++j) {
    if (!alive[j]) continue;
    Horizon& lane = *out[j];
    lane.cost = accumulated[j] + TerminalCost(cost, lane.x[n]);
    if (!(lane.cost < cost_limit)) continue;
    // The winner's nodes up to the lanes' start are the nominal's; its schedule is the
    // nominal's with the action inserted.
    std::copy(nominal.x.begin(), nominal.x.begin() + first + 1, lane.x.begin());
    std::copy(nominal.sin_theta.begin(), nominal.sin_theta.begin() + first + 1,
              lane.sin_theta.begin());
    std::copy(nominal.cos_theta.begin(), nominal.cos_theta.begin() + first + 1,
              lane.cos_theta.begin());
    std::copy(nominal.cost_to_node.begin(), nominal.cost_to_node.begin() + first + 1,
              lane.cost_to_node.begin());
    std::copy(nominal.u.begin(), nominal.u.end(), lane.u.begin());
    std::fill(lane.u.begin() + candidates[j].begin, lane.u.begin() + candidates[j].end,
              candidates[j].action);
    lane.adjoint_valid = false;
    return j;
  }
  return -1;
}

namespace {

template <int N>
void SimulateHorizonsIn(const CartPendulumParams& model, const CostParams& cost,
                        std::span<const double> r_control, std::span<Horizon* const> horizons) {
  const int count = static_cast<int>(horizons.size());
  const Coefficients k = CoefficientsOf(model);
  const double h = horizons[0]->step_s;
  const int n = horizons[0]->steps;
  constexpr double kNoLimit = std::numeric_limits<double>::infinity();
  // Unused lanes repeat the first horizon.
  const auto horizon = [&](int j) -> Horizon& { return *horizons[j < count ? j : 0]; };
  StateLanes<N> x;
  Lanes<N> s, c, accumulated, stage_before, half_h_r;
  for (int j = 0; j < N; ++j) {
    const Horizon& hz = horizon(j);
    SetLane(hz.x[0], j, &x);
    s[j] = hz.sin_theta[0];
    c[j] = hz.cos_theta[0];
    accumulated[j] = hz.cost_to_node[0];
    stage_before[j] = RunningStateCost(cost, hz.x[0]);
    half_h_r[j] = 0.5 * h * r_control[j < count ? j : 0];
  }
  for (int j = 0; j < count; ++j) horizons[j]->adjoint_valid = false;
  const double half_h = 0.5 * h;
  bool alive[N] = {};
  for (int j = 0; j < count; ++j) alive[j] = true;
  Lanes<N> u;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < N; ++j) u[j] = horizon(j).u[i];
    AdvanceLanes(k, h, u, &x, &s, &c);
    const Lanes<N> stage_after = RunningStateCostLanes(cost, x);
    accumulated += half_h * (stage_before + stage_after) + half_h_r * u * u;
    stage_before = stage_after;
    for (int j = 0; j < count; ++j) {
      if (!alive[j]) continue;
      Horizon& hz = *horizons[j];
      hz.x[i + 1] = Lane(x, j);
      hz.sin_theta[i + 1] = s[j];
      hz.cos_theta[i + 1] = c[j];
      hz.cost_to_node[i + 1] = accumulated[j];
      // SimulateHorizon's early stop, which only an overflowing cost reaches without a limit.
      if (accumulated[j] >= kNoLimit) alive[j] = false;
    }
  }
  for (int j = 0; j < count; ++j) {
    if (alive[j]) horizons[j]->cost = accumulated[j] + TerminalCost(cost, horizons[j]->x[n]);
  }
}

}  // namespace

void SimulateHorizons(const CartPendulumParams& model, const CostParams& cost,
                      std::span<const double> r_control, std::span<Horizon* const> horizons) {
  // Two lanes fill one SSE2 register: a pair costs no more than one horizon.
  if (horizons.empty()) return;
  if (horizons.size() <= 2) {
    SimulateHorizonsIn<2>(model, cost, r_control, horizons);
  } else {
    SimulateHorizonsIn<kCandidateLanes>(
        model, cost, r_control,
        horizons.first(std::min<std::size_t>(horizons.size(), kCandidateLanes)));
  }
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

namespace {

template <int N>
void ComputeAdjointsIn(const CartPendulumParams& model, const CostParams& cost,
                       std::span<const Horizon* const> horizons,
                       std::span<const std::span<State>> rho) {
  const int count = static_cast<int>(horizons.size());
  const Coefficients k = CoefficientsOf(model);
  const double h = horizons[0]->step_s;
  const int n = horizons[0]->steps;
  const double half_h = 0.5 * h;
  const double eighth_h = h / 8.0;
  const double sixth_h = h / 6.0;
  // Unused lanes repeat the first horizon.
  const auto horizon = [&](int j) -> const Horizon& { return *horizons[j < count ? j : 0]; };
  StateLanes<N> r1;
  for (int j = 0; j < N; ++j) {
    const State end = TerminalCostGradient(cost, horizon(j).x[n]);
    if (j < count) rho[j][n] = end;
    SetLane(end, j, &r1);
  }
  StateLanes<N> x0, x1;
  Lanes<N> s0, c0, s1, c1, u;
  for (int j = 0; j < N; ++j) {
    const Horizon& hz = horizon(j);
    SetLane(hz.x[n], j, &x1);
    s1[j] = hz.sin_theta[n];
    c1[j] = hz.cos_theta[n];
  }
  for (int i = n - 1; i >= 0; --i) {
    for (int j = 0; j < N; ++j) {
      const Horizon& hz = horizon(j);
      SetLane(hz.x[i], j, &x0);
      s0[j] = hz.sin_theta[i];
      c0[j] = hz.cos_theta[i];
      u[j] = hz.u[i];
    }
    // Midpoint: the Hermite interpolant of the nodes and their rates (Rate's components are
    // θ̇, θ̈, ẋ_c and u).
    const Lanes<N> f0_1 = AngularAccelerationLanes(k, x0.theta_dot, s0, c0, u);
    const Lanes<N> f1_1 = AngularAccelerationLanes(k, x1.theta_dot, s1, c1, u);
    const StateLanes<N> mid{
        0.5 * (x0.theta + x1.theta) + eighth_h * (x0.theta_dot - x1.theta_dot),
        0.5 * (x0.theta_dot + x1.theta_dot) + eighth_h * (f0_1 - f1_1),
        0.5 * (x0.cart_pos + x1.cart_pos) + eighth_h * (x0.cart_vel - x1.cart_vel),
        0.5 * (x0.cart_vel + x1.cart_vel) + eighth_h * (u - u)};
    Lanes<N> s_mid, c_mid;
    ShiftSinCosLanes(x0.theta, s0, c0, mid.theta - x0.theta, &s_mid, &c_mid);
    StateLanes<N> k1, k2, k3, k4;
    AdjointRateLanes(k, cost, x1, s1, c1, u, r1, &k1);
    AdjointRateLanes(k, cost, mid, s_mid, c_mid, u, StepBack(r1, half_h, k1), &k2);
    AdjointRateLanes(k, cost, mid, s_mid, c_mid, u, StepBack(r1, half_h, k2), &k3);
    AdjointRateLanes(k, cost, x0, s0, c0, u, StepBack(r1, h, k3), &k4);
    r1.theta = r1.theta - sixth_h * (k1.theta + 2.0 * k2.theta + 2.0 * k3.theta + k4.theta);
    r1.theta_dot = r1.theta_dot - sixth_h * (k1.theta_dot + 2.0 * k2.theta_dot +
                                             2.0 * k3.theta_dot + k4.theta_dot);
    r1.cart_pos =
        r1.cart_pos - sixth_h * (k1.cart_pos + 2.0 * k2.cart_pos + 2.0 * k3.cart_pos + k4.cart_pos);
    r1.cart_vel =
        r1.cart_vel - sixth_h * (k1.cart_vel + 2.0 * k2.cart_vel + 2.0 * k3.cart_vel + k4.cart_vel);
    for (int j = 0; j < count; ++j) rho[j][i] = Lane(r1, j);
    x1 = x0;
    s1 = s0;
    c1 = c0;
  }
}

}  // namespace

void ComputeAdjoints(const CartPendulumParams& model, const CostParams& cost,
                     std::span<const Horizon* const> horizons,
                     std::span<const std::span<State>> rho) {
  if (horizons.empty()) return;
  if (horizons.size() <= 2) {
    ComputeAdjointsIn<2>(model, cost, horizons, rho);
  } else {
    ComputeAdjointsIn<kCandidateLanes>(
        model, cost, horizons.first(std::min<std::size_t>(horizons.size(), kCandidateLanes)), rho);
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
