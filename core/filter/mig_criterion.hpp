#pragma once

// MIG (ARCHITECTURE §3): the first-order change of the state cost along a nominal trajectory
// when u_user replaces the nominal input over one filter period; accept when ≤ 0. The nominal is
// the zero input (the default) or the nominal controller's kept plan.

#include <span>
#include <vector>

#include "hsc/core/control/horizon.hpp"
#include "hsc/core/control/nominal_controller.hpp"
#include "hsc/core/filter/criterion_params.hpp"

namespace hsc::core {

/// MIG of replacing the plan's input by u2 on the first `steps` horizon steps:
/// Σ_k (u2 − u1[k]) ∫_{t_k}^{t_{k+1}} ρᵀ ∂f/∂u dt (Simpson), ρ the given adjoint of the state
/// cost along the plan. Real-time safe.
double MigValue(const CartPendulumParams& model, const CostParams& cost, const Horizon& plan,
                std::span<const State> rho, int steps, double u2);

/// MIG's buffers, sized once from the controller's parameters: the zero-input horizon and an
/// adjoint along it.
struct MigWorkspace {
  Horizon zero_plan;
  std::vector<State> rho;
  /// zero_plan and rho already hold this tick's zero-input trajectory from x and its adjoint
  /// (simulated beside SAC's nominal, SharedControl::Decide); EvaluateMig uses and clears it.
  bool zero_plan_ready = false;
};
MigWorkspace MakeMigWorkspace(const NominalControllerParams& controller_params);

/// MIG of u_user, saturated to ±u_sat first (that is what would be applied), over the first
/// filter period, after controller.Step(x) for the same x. Real-time safe.
CriterionResult EvaluateMig(const NominalControllerParams& controller_params, MigNominal nominal,
                            const NominalController& controller, const State& x, double u_user,
                            MigWorkspace& workspace);

}  // namespace hsc::core
