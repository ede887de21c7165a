#include "hsc/core/filter/mig_criterion.hpp"

#include <algorithm>
#include <limits>

namespace hsc::core {

double MigValue(const CartPendulumParams& model, const CostParams& cost, const Horizon& plan,
                std::span<const State> rho, int steps, double u2) {
  double value = 0.0;
  for (int k = 0; k < steps; ++k) {
    value += (u2 - plan.u[k]) * InputSensitivityOverStep(model, cost, plan, rho, k);
  }
  return value;
}

MigWorkspace MakeMigWorkspace(const NominalControllerParams& controller_params) {
  MigWorkspace workspace;
  const int steps = SacHorizonSteps(controller_params.sac, controller_params.period_s);
  ResizeHorizon(steps, controller_params.period_s / controller_params.sac.steps_per_period,
                &workspace.zero_plan);
  workspace.rho.assign(steps + 1, State::Zero());
  return workspace;
}

CriterionResult EvaluateMig(const NominalControllerParams& controller_params, MigNominal nominal,
                            const NominalController& controller, const State& x, double u_user,
                            MigWorkspace& workspace) {
  Horizon& zero_plan = workspace.zero_plan;
  std::vector<State>& rho = workspace.rho;
  const CartPendulumParams& model = controller_params.model;
  const CostParams& cost = controller_params.cost;
  const int first_period = controller_params.sac.steps_per_period;
  const double u2 = std::clamp(u_user, -model.u_sat_mps2, model.u_sat_mps2);
  double value = 0.0;
  if (nominal == MigNominal::kZero) {
    if (!workspace.zero_plan_ready) {
      SetHorizonStart(x, &zero_plan);
      SimulateHorizon(model, cost, 0.0, 0, std::numeric_limits<double>::infinity(), &zero_plan);
      ComputeAdjoint(model, cost, zero_plan, rho);
    }
    workspace.zero_plan_ready = false;
    value = MigValue(model, cost, zero_plan, rho, first_period, u2);
  } else {
    // The controller's kept plan; its adjoint is reused when SAC kept its nominal.
    const Horizon& plan = controller.plan();
    if (plan.adjoint_valid) {
      value = MigValue(model, cost, plan, plan.rho, first_period, u2);
    } else {
      ComputeAdjoint(model, cost, plan, rho);
      value = MigValue(model, cost, plan, rho, first_period, u2);
    }
  }
  return {value <= 0.0, value};
}

}  // namespace hsc::core
