#pragma once

// A trajectory over the receding horizon: nodes t_k = t0 + k h (k = 0…N), the input held
// constant on [t_k, t_{k+1}), the predicted states, and (when computed) the adjoint of the state
// cost along it. Sized once (at setup); filling it is real-time safe.
//
// The horizon integrator is RK4 with the input held over each step. It gets the sin/cos of each
// RK4 stage's angle from the node's by angle addition (exact to rounding for the small stage
// increments, std::sin/std::cos otherwise), so a horizon costs one std::sin/std::cos pair.

#include <span>
#include <vector>

#include <Eigen/Core>

#include "hsc/core/control/cost.hpp"
#include "hsc/core/model/cart_pendulum.hpp"

namespace hsc::core {

/// Predicted trajectory. θ in `x` is continuous along the horizon (not wrapped), so that
/// interpolation between nodes is smooth; the costs wrap it.
struct Horizon {
  double step_s = 0.0;               ///< h.
  int steps = 0;                     ///< N.
  std::vector<State> x;              ///< N + 1 nodes.
  std::vector<double> sin_theta;     ///< sin θ at the nodes.
  std::vector<double> cos_theta;     ///< cos θ at the nodes.
  std::vector<double> u;             ///< N inputs (m/s²), u[k] on [t_k, t_{k+1}).
  std::vector<double> cost_to_node;  ///< Accumulated running cost at each node (N + 1).
  double cost = 0.0;                 ///< Total cost (running + terminal) of the last simulation.
  std::vector<State> rho;            ///< Adjoint of the state cost at the nodes (N + 1).
  bool adjoint_valid = false;        ///< rho belongs to the current x and u.
};

/// Sizes a horizon of `steps` steps of `step_s` (allocates; setup only).
void ResizeHorizon(int steps, double step_s, Horizon* horizon);

/// Simulates from node `from` (nodes 0…from and cost_to_node[0…from] are taken as they are)
/// with h.u, accumulating ∫ l(x) + ½ r_control u² dt by the trapezoid rule on l and exactly on
/// the piecewise-constant input term, plus m at the end. Stops early, returning false, as soon
/// as the accumulated cost reaches `cost_limit` (the running cost only grows); otherwise sets
/// h.cost and returns true. Pass r_control = 0 for the state cost alone. Real-time safe.
bool SimulateHorizon(const CartPendulumParams& model, const CostParams& cost, double r_control,
                     int from, double cost_limit, Horizon* horizon);

/// Starts a horizon at x0 (θ wrapped, its sin/cos computed exactly). Real-time safe.
void SetHorizonStart(const State& x0, Horizon* horizon);

/// How many schedules SimulateCandidates advances side by side: one SIMD lane each.
inline constexpr int kCandidateLanes = 4;

/// A line-search candidate: the nominal's schedule with `action` on steps [begin, end).
struct CandidateSchedule {
  int begin = 0;
  int end = 0;
  double action = 0.0;
};

/// SimulateHorizon of up to kCandidateLanes candidates of `nominal` at once, each from its own
/// `begin` with `cost_limit`, in SIMD lanes: the integration is latency-bound, so four lanes
/// cost about what one does. Each lane does exactly the arithmetic SimulateHorizon does, so the
/// results are bit-identical to it. Returns the index of the first candidate, in the given order,
/// whose cost stays below cost_limit, and writes that candidate's whole horizon (nodes, sin/cos,
/// schedule, cost_to_node, cost) to *out[index]; −1 when none does (the buffers then hold
/// nothing meaningful). Each out[i] must have nominal's size and differ from it. Real-time safe.
int SimulateCandidates(const CartPendulumParams& model, const CostParams& cost, double r_control,
                       const Horizon& nominal, std::span<const CandidateSchedule> candidates,
                       double cost_limit, std::span<Horizon* const> out);

/// SimulateHorizon(model, cost, r_control[j], 0, ∞, horizons[j]) for up to kCandidateLanes
/// horizons at once, each from its own start node under its own schedule, in SIMD lanes: the same
/// bits as one by one. Real-time safe.
void SimulateHorizons(const CartPendulumParams& model, const CostParams& cost,
                      std::span<const double> r_control, std::span<Horizon* const> horizons);

/// Closed-loop rollout from the start node under u_k = clamp(−gain · x̃_k, ±u_sat) (x̃ with the
/// wrapped angle), storing the inputs as the horizon's open-loop schedule; accumulates the cost
/// like SimulateHorizon with cost.r_control. Real-time safe.
void SimulateLinearFeedback(const CartPendulumParams& model, const CostParams& cost,
                            const Eigen::Matrix<double, 1, 4>& gain, Horizon* horizon);

/// Integrates the adjoint of the state cost backwards along the horizon's trajectory:
/// ρ̇ = −∇l(x) − D_x f(x, u)ᵀ ρ, ρ(t0 + T) = ∇m(x(t0 + T)), by RK4 with the state between nodes
/// from cubic Hermite interpolation. Writes N + 1 values to rho. Real-time safe.
void ComputeAdjoint(const CartPendulumParams& model, const CostParams& cost, const Horizon& horizon,
                    std::span<State> rho);

/// ComputeAdjoint(model, cost, *horizons[j], rho[j]) for up to kCandidateLanes horizons of the
/// same size at once, in SIMD lanes: the same bits as one by one. Real-time safe.
void ComputeAdjoints(const CartPendulumParams& model, const CostParams& cost,
                     std::span<const Horizon* const> horizons,
                     std::span<const std::span<State>> rho);

/// ∫ over [t_k, t_{k+1}] of ρ(t)ᵀ ∂f/∂u(x(t)) dt by Simpson's rule (midpoint values by cubic
/// Hermite interpolation): the sensitivity of the state cost to the input on step k. Real-time
/// safe.
double InputSensitivityOverStep(const CartPendulumParams& model, const CostParams& cost,
                                const Horizon& horizon, std::span<const State> rho, int k);

}  // namespace hsc::core
