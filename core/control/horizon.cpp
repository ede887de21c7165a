#include "hsc/core/control/horizon.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "hsc/core/model/sin_cos_shift.hpp"

// The lane loops are compiled twice, for SSE2 and for AVX2, and the processor's own is chosen
// when the program loads (GCC's function multiversioning): four lanes fill one AVX2 register
// instead of two SSE2 ones. Both do the same IEEE operations in the same order (no FMA: the
// library is built with -ffp-contract=off), so the same bits; the lane tests compare them with
// the one-at-a-time functions with ==.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define HSC_LANES_TARGETS __attribute__((target_clones("avx2", "default")))
#else
#define HSC_LANES_TARGETS
#endif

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

// θ̈ = g_over_l sin θ + coupling u cos θ − viscous θ̇.
inline double AngularAcceleration(const Coefficients& k, double theta_dot, double s, double c,
                                  double u) {
  return k.g_over_l * s + k.coupling * u * c - k.viscous * theta_dot;
}

inline State Rate(const Coefficients& k, const State& x, double s, double c, double u) {
  return State(x[kThetaDot], AngularAcceleration(k, x[kThetaDot], s, c, u), x[kCartVel], u);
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

// l(x) with θ already wrapped.
inline double RunningStateCostOf(const CostParams& cost, double theta, double theta_dot,
                                 double cart_pos, double cart_vel) {
  return 0.5 * (cost.q_theta * theta * theta + cost.q_theta_dot * theta_dot * theta_dot +
                cost.q_cart_pos * cart_pos * cart_pos + cost.q_cart_vel * cart_vel * cart_vel);
}

inline double RunningStateCost(const CostParams& cost, const State& x) {
  return RunningStateCostOf(cost, WrapAngle(x[kTheta]), x[kThetaDot], x[kCartPos], x[kCartVel]);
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

// The same arithmetic, operation for operation, in N lanes (one horizon each). Each lane
// function is a loop over the lanes whose body is the scalar functions' expression with their
// parenthesisation, so a lane computes their bits; the loop vectoriser turns the loops into SIMD
// instructions (IEEE operations on each lane). `#pragma GCC unroll 1` keeps a loop rolled until
// then: GCC's early complete unrolling would otherwise leave four scalar copies that it does not
// vectorise. Plain arrays and loops rather than Eigen's array expressions: those need inlining
// to be cheap, and at the sanitizer build's -O1 each expression node stayed a call with its own
// instrumented stack object, ten times the scalar code's time (core/README.md, "Performance").
template <int N>
struct Lanes {
  double& operator[](int j) { return lane[j]; }
  double operator[](int j) const { return lane[j]; }
  double lane[N];
};

// A state per lane, the components apart (θ, θ̇, x_c, ẋ_c).
template <int N>
struct StateLanes {
  Lanes<N> theta, theta_dot, cart_pos, cart_vel;
};

template <int N>
struct SinCosLanes {
  Lanes<N> s, c;
};

// ShiftSinCos in every lane.
template <int N>
inline SinCosLanes<N> ShiftSinCosLanes(const Lanes<N>& theta, const Lanes<N>& s, const Lanes<N>& c,
                                       const Lanes<N>& d) {
  SinCosLanes<N> out;
#pragma GCC unroll 1
  for (int j = 0; j < N; ++j) {
    const double d2 = d[j] * d[j];
    const double sin_d = SinOfSmall(d[j], d2);
    const double cos_d = CosOfSmall(d2);
    out.s[j] = s[j] * cos_d + c[j] * sin_d;
    out.c[j] = c[j] * cos_d - s[j] * sin_d;
  }
  // A lane whose increment is beyond the series' range (or not a number) takes ShiftSinCos's
  // other branch.
  for (int j = 0; j < N; ++j) {
    if (!(std::abs(d[j]) <= kSinCosShiftSeriesLimit)) {
      out.s[j] = std::sin(theta[j] + d[j]);
      out.c[j] = std::cos(theta[j] + d[j]);
    }
  }
  return out;
}

template <int N>
inline Lanes<N> RunningStateCostLanes(const CostParams& cost, const StateLanes<N>& x) {
  Lanes<N> theta;
  for (int j = 0; j < N; ++j) theta[j] = WrapAngle(x.theta[j]);
  Lanes<N> out;
#pragma GCC unroll 1
  for (int j = 0; j < N; ++j) {
    out[j] = RunningStateCostOf(cost, theta[j], x.theta_dot[j], x.cart_pos[j], x.cart_vel[j]);
  }
  return out;
}

// Advance in every lane: one RK4 step of x (with its sin/cos s, c) under u, in place. Rate's
// first, third and fourth components are θ̇, ẋ_c and u; the stage states' angles are never used.
template <int N>
inline void AdvanceLanes(const Coefficients& k, double h, const Lanes<N>& u, StateLanes<N>* x,
                         Lanes<N>* s, Lanes<N>* c) {
  const double half_h = 0.5 * h;
  const double sixth_h = h / 6.0;
  Lanes<N> d, k1_1, k2_0, k2_1, k3_0, k3_1;
#pragma GCC unroll 1
  for (int j = 0; j < N; ++j) {
    k1_1[j] = AngularAcceleration(k, x->theta_dot[j], (*s)[j], (*c)[j], u[j]);
    d[j] = half_h * x->theta_dot[j];
  }
  const SinCosLanes<N> at2 = ShiftSinCosLanes(x->theta, *s, *c, d);
#pragma GCC unroll 1
  for (int j = 0; j < N; ++j) {
    k2_0[j] = x->theta_dot[j] + half_h * k1_1[j];
    k2_1[j] = AngularAcceleration(k, k2_0[j], at2.s[j], at2.c[j], u[j]);
    d[j] = half_h * k2_0[j];
  }
  const SinCosLanes<N> at3 = ShiftSinCosLanes(x->theta, *s, *c, d);
#pragma GCC unroll 1
  for (int j = 0; j < N; ++j) {
    k3_0[j] = x->theta_dot[j] + half_h * k2_1[j];
    k3_1[j] = AngularAcceleration(k, k3_0[j], at3.s[j], at3.c[j], u[j]);
    d[j] = h * k3_0[j];
  }
  const SinCosLanes<N> at4 = ShiftSinCosLanes(x->theta, *s, *c, d);
#pragma GCC unroll 1
  for (int j = 0; j < N; ++j) {
    const double k4_0 = x->theta_dot[j] + h * k3_1[j];
    const double k4_1 = AngularAcceleration(k, k4_0, at4.s[j], at4.c[j], u[j]);
    const double k1_2 = x->cart_vel[j];
    const double k2_2 = x->cart_vel[j] + half_h * u[j];
    const double k3_2 = x->cart_vel[j] + half_h * u[j];
    const double k4_2 = x->cart_vel[j] + h * u[j];
    d[j] = sixth_h * (x->theta_dot[j] + 2.0 * k2_0[j] + 2.0 * k3_0[j] + k4_0);
    const double increment_1 = sixth_h * (k1_1[j] + 2.0 * k2_1[j] + 2.0 * k3_1[j] + k4_1);
    const double increment_2 = sixth_h * (k1_2 + 2.0 * k2_2 + 2.0 * k3_2 + k4_2);
    const double increment_3 = sixth_h * (u[j] + 2.0 * u[j] + 2.0 * u[j] + u[j]);
    x->theta_dot[j] += increment_1;
    x->cart_pos[j] += increment_2;
    x->cart_vel[j] += increment_3;
  }
  const SinCosLanes<N> at_end = ShiftSinCosLanes(x->theta, *s, *c, d);
#pragma GCC unroll 1
  for (int j = 0; j < N; ++j) x->theta[j] += d[j];
  *s = at_end.s;
  *c = at_end.c;
}

// AdjointRate in every lane; x and rho as components.
template <int N>
inline StateLanes<N> AdjointRateLanes(const Coefficients& k, const CostParams& cost,
                                      const StateLanes<N>& x, const Lanes<N>& s, const Lanes<N>& c,
                                      const Lanes<N>& u, const StateLanes<N>& rho) {
  Lanes<N> theta;
  for (int j = 0; j < N; ++j) theta[j] = WrapAngle(x.theta[j]);
  StateLanes<N> rate;
#pragma GCC unroll 1
  for (int j = 0; j < N; ++j) {
    const double a10 = k.g_over_l * c[j] - k.coupling * u[j] * s[j];
    rate.theta[j] = -cost.q_theta * theta[j] - a10 * rho.theta_dot[j];
    rate.theta_dot[j] =
        -cost.q_theta_dot * x.theta_dot[j] - rho.theta[j] + k.viscous * rho.theta_dot[j];
    rate.cart_pos[j] = -cost.q_cart_pos * x.cart_pos[j];
    rate.cart_vel[j] = -cost.q_cart_vel * x.cart_vel[j] - rho.cart_pos[j];
  }
  return rate;
}

// rho − a · rate, component by component.
template <int N>
inline StateLanes<N> StepBack(const StateLanes<N>& rho, double a, const StateLanes<N>& rate) {
  StateLanes<N> out;
#pragma GCC unroll 1
  for (int j = 0; j < N; ++j) {
    out.theta[j] = rho.theta[j] - a * rate.theta[j];
    out.theta_dot[j] = rho.theta_dot[j] - a * rate.theta_dot[j];
    out.cart_pos[j] = rho.cart_pos[j] - a * rate.cart_pos[j];
    out.cart_vel[j] = rho.cart_vel[j] - a * rate.cart_vel[j];
  }
  return out;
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

HSC_LANES_TARGETS int SimulateCandidates(const CartPendulumParams& model, const CostParams& cost,
                                         double r_control, const Horizon& nominal,
                                         std::span<const CandidateSchedule> candidates,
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
  const double start_stage = RunningStateCost(cost, start);
  StateLanes<kCandidateLanes> x;
  L s{}, c{}, accumulated{}, stage_before{};
  for (int j = 0; j < kCandidateLanes; ++j) {
    SetLane(start, j, &x);
    s[j] = nominal.sin_theta[first];
    c[j] = nominal.cos_theta[first];
    accumulated[j] = nominal.cost_to_node[first];
    stage_before[j] = start_stage;
  }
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
#pragma GCC unroll 1
    for (int j = 0; j < kCandidateLanes; ++j) {
      accumulated[j] += half_h * (stage_before[j] + stage_after[j]) + half_h_r * u[j] * u[j];
    }
    stage_before = stage_after;
    bool any_alive = false;
    for (int j = 0; j < count; ++j) {
      if (!alive[j]) continue;
      Horizon& lane = *out[j];
      lane.x[i + 1] = Lane(x, j);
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
HSC_LANES_TARGETS void SimulateHorizonsIn(const CartPendulumParams& model, const CostParams& cost,
                                          std::span<const double> r_control,
                                          std::span<Horizon* const> horizons) {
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
#pragma GCC unroll 1
    for (int j = 0; j < N; ++j) {
      accumulated[j] += half_h * (stage_before[j] + stage_after[j]) + half_h_r[j] * u[j] * u[j];
    }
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
HSC_LANES_TARGETS void ComputeAdjointsIn(const CartPendulumParams& model, const CostParams& cost,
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
    StateLanes<N> mid;
    Lanes<N> d;
#pragma GCC unroll 1
    for (int j = 0; j < N; ++j) {
      const double f0_1 = AngularAcceleration(k, x0.theta_dot[j], s0[j], c0[j], u[j]);
      const double f1_1 = AngularAcceleration(k, x1.theta_dot[j], s1[j], c1[j], u[j]);
      mid.theta[j] =
          0.5 * (x0.theta[j] + x1.theta[j]) + eighth_h * (x0.theta_dot[j] - x1.theta_dot[j]);
      mid.theta_dot[j] = 0.5 * (x0.theta_dot[j] + x1.theta_dot[j]) + eighth_h * (f0_1 - f1_1);
      mid.cart_pos[j] =
          0.5 * (x0.cart_pos[j] + x1.cart_pos[j]) + eighth_h * (x0.cart_vel[j] - x1.cart_vel[j]);
      mid.cart_vel[j] = 0.5 * (x0.cart_vel[j] + x1.cart_vel[j]) + eighth_h * (u[j] - u[j]);
      d[j] = mid.theta[j] - x0.theta[j];
    }
    const SinCosLanes<N> at_mid = ShiftSinCosLanes(x0.theta, s0, c0, d);
    const StateLanes<N> k1 = AdjointRateLanes(k, cost, x1, s1, c1, u, r1);
    const StateLanes<N> k2 =
        AdjointRateLanes(k, cost, mid, at_mid.s, at_mid.c, u, StepBack(r1, half_h, k1));
    const StateLanes<N> k3 =
        AdjointRateLanes(k, cost, mid, at_mid.s, at_mid.c, u, StepBack(r1, half_h, k2));
    const StateLanes<N> k4 = AdjointRateLanes(k, cost, x0, s0, c0, u, StepBack(r1, h, k3));
#pragma GCC unroll 1
    for (int j = 0; j < N; ++j) {
      r1.theta[j] = r1.theta[j] -
                    sixth_h * (k1.theta[j] + 2.0 * k2.theta[j] + 2.0 * k3.theta[j] + k4.theta[j]);
      r1.theta_dot[j] = r1.theta_dot[j] - sixth_h * (k1.theta_dot[j] + 2.0 * k2.theta_dot[j] +
                                                     2.0 * k3.theta_dot[j] + k4.theta_dot[j]);
      r1.cart_pos[j] = r1.cart_pos[j] - sixth_h * (k1.cart_pos[j] + 2.0 * k2.cart_pos[j] +
                                                   2.0 * k3.cart_pos[j] + k4.cart_pos[j]);
      r1.cart_vel[j] = r1.cart_vel[j] - sixth_h * (k1.cart_vel[j] + 2.0 * k2.cart_vel[j] +
                                                   2.0 * k3.cart_vel[j] + k4.cart_vel[j]);
    }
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
