#pragma once

// Sequential Action Control (Ansari & Murphey 2016) exactly as ARCHITECTURE §3 steps 1–9. Model +
// workspace: SacWorkspace is sized once from the parameters; SacStep is real-time safe (no
// allocation, no exceptions).

#include <span>
#include <vector>

#include "hsc/core/control/cost.hpp"
#include "hsc/core/control/horizon.hpp"
#include "hsc/core/model/cart_pendulum.hpp"

namespace hsc::core {

/// SAC's parameters. Stored with each trial. The horizon step is period_s / steps_per_period
/// (≤ t_s) and the horizon holds round(horizon_s / step) steps.
struct SacParams {
  double horizon_s = 1.5;     ///< T. The physical coupling needs about 2 s.
  int steps_per_period = 1;   ///< Horizon steps per filter period t_s.
  double gamma = -10.0;       ///< α_d = γ · J1 (γ < 0).
  double beta = 1.0;          ///< Exponent of the time penalty (t − t0)^β in step 6.
  double lambda0_s = 0.5;     ///< First duration λ0 of the line search.
  double omega = 0.55;        ///< λ = λ0 · ω^k.
  int line_search_steps = 7;  ///< k = 0 … line_search_steps − 1.
  bool operator==(const SacParams&) const = default;
};

/// SacParams with the horizon ARCHITECTURE §3 gives for the coupling (1.5 s paper, 2 s physical).
SacParams SacDefaultsFor(Coupling coupling);

/// Throws std::invalid_argument naming the field for a bad value (horizon shorter than one
/// step, γ ≥ 0, ω outside (0, 1), …).
void Validate(const SacParams& params, double period_s);

/// Number of horizon steps for these parameters.
int SacHorizonSteps(const SacParams& params, double period_s);

/// Step 5's pointwise minimiser of ½(ρᵀh (u2 − u1) − α_d)² + ½ R u2² for a scalar input:
/// u2* = (Λ + R)⁻¹ (Λ u1 + ρᵀh α_d), Λ = (ρᵀh)².
double SacOptimalAction(double rho_dot_h, double u1, double alpha_d, double r_control);

/// Buffers of one SAC controller, sized from the parameters.
struct SacWorkspace {
  SacWorkspace() = default;
  SacWorkspace(const SacParams& params, double period_s);

  /// The nominal and kCandidateLanes line-search candidates; `kept` says which one holds the
  /// plan (the next step's nominal).
  Horizon buffers[1 + kCandidateLanes];
  std::vector<double> time_penalty;  ///< (t_k − t0)^β at the nodes.
  std::vector<int> duration_steps;   ///< λ0 ω^k in whole steps (≥ 1), k = 0 … L − 1.
  int kept = 0;               ///< Index of the kept plan (schedule, its states, maybe its adjoint).
  bool has_schedule = false;  ///< False after Reset: the first nominal schedule is zero.
};

/// What one SAC step did (for logging and tests).
struct SacStepInfo {
  double u_c = 0.0;           ///< The new schedule's value at t0 (m/s²).
  double nominal_cost = 0.0;  ///< J1.
  double kept_cost = 0.0;     ///< J_sac of the kept schedule.
  bool inserted = false;      ///< An action was inserted (the line search found J < J1).
  int application_step = -1;  ///< Step index of τ, or −1 when the guard dJ/dλ(τ) < 0 failed.
  double action = 0.0;        ///< Saturated u2*(τ).
  int duration_steps = 0;     ///< Length of the inserted action, in horizon steps.
};

/// A horizon another computation needs from the same state under its own schedule (MIG's
/// zero-input plan): SacStep simulates it, and its adjoint, beside the nominal in SIMD lanes at
/// about no cost (ARCHITECTURE §3). Its schedule, horizon->u, is the caller's.
struct CompanionHorizon {
  Horizon* horizon = nullptr;
  std::span<State> rho;   ///< N + 1 values: the adjoint of the state cost along it.
  bool computed = false;  ///< Set by the step that simulated it.
};

/// Clears the warm start (next step starts from a zero schedule).
void ResetSac(SacWorkspace* workspace);

/// Seeds the warm start with `schedule` (e.g. the LQR rollout when handing back to SAC); its
/// first period is dropped by the next step's shift, like a kept SAC plan. Real-time safe.
void SeedSacSchedule(std::span<const double> schedule, SacWorkspace* workspace);

/// One SAC step at state x: steps 1–9. The kept plan is workspace->buffers[workspace->kept]
/// (its adjoint is valid when no action was inserted). A companion, when given, is simulated from
/// x with its adjoint (the same bits as SimulateHorizon with r_control = 0 and ComputeAdjoint).
/// Real-time safe.
void SacStep(const CartPendulumParams& model, const CostParams& cost, const SacParams& params,
             const State& x, SacWorkspace* workspace, SacStepInfo* info,
             CompanionHorizon* companion = nullptr);

}  // namespace hsc::core
