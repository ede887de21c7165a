#include "hsc/core/filter/criterion.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace hsc::core {

std::string_view ToString(CriterionKind kind) {
  switch (kind) {
    case CriterionKind::kNone:
      return "none";
    case CriterionKind::kMig:
      return "mig";
    case CriterionKind::kOcip:
      return "ocip";
  }
  return "none";
}

std::string_view ToString(MigNominal nominal) {
  return nominal == MigNominal::kZero ? "zero" : "controller";
}

CriterionKind ParseCriterionKind(std::string_view text) {
  if (text == "none") return CriterionKind::kNone;
  if (text == "mig") return CriterionKind::kMig;
  if (text == "ocip") return CriterionKind::kOcip;
  throw std::invalid_argument("criterion: '" + std::string(text) +
                              "' is not a criterion; expected 'none', 'mig' or 'ocip'");
}

MigNominal ParseMigNominal(std::string_view text) {
  if (text == "zero") return MigNominal::kZero;
  if (text == "controller") return MigNominal::kController;
  throw std::invalid_argument("MIG nominal: '" + std::string(text) +
                              "' is not a nominal; expected 'zero' or 'controller'");
}

void Validate(const CriterionParams& params) {
  if (!std::isfinite(params.ocip_cone_angle_rad) || params.ocip_cone_angle_rad <= 0.0 ||
      params.ocip_cone_angle_rad > std::numbers::pi) {
    throw std::invalid_argument(
        "criterion parameter ocip_cone_angle_rad = " + std::to_string(params.ocip_cone_angle_rad) +
        ": expected an angle in (0, pi]");
  }
  if (!std::isfinite(params.ocip_indifference_mps2) || params.ocip_indifference_mps2 < 0.0) {
    throw std::invalid_argument("criterion parameter ocip_indifference_mps2 = " +
                                std::to_string(params.ocip_indifference_mps2) +
                                ": expected a finite value >= 0");
  }
}

CriterionResult EvaluateOcip(const CriterionParams& params, std::span<const double> u_c,
                             std::span<const double> u_user) {
  assert(u_c.size() == u_user.size() && !u_c.empty());
  double inner = 0.0;
  double norm_c2 = 0.0;
  double norm_user2 = 0.0;
  for (std::size_t i = 0; i < u_c.size(); ++i) {
    inner += u_c[i] * u_user[i];
    norm_c2 += u_c[i] * u_c[i];
    norm_user2 += u_user[i] * u_user[i];
  }
  CriterionResult result;
  result.value = inner;
  if (params.ocip_indifference_enabled && std::sqrt(norm_c2) < params.ocip_indifference_mps2) {
    result.accepted = true;
    return result;
  }
  result.accepted = inner > 0.0;
  // Inside the cone: cos(angle) ≥ cos γ; for γ ≥ π/2 the half-plane test already implies it.
  if (result.accepted && params.ocip_cone_angle_rad < 0.5 * std::numbers::pi) {
    result.accepted =
        inner >= std::cos(params.ocip_cone_angle_rad) * std::sqrt(norm_c2 * norm_user2);
  }
  return result;
}

double MigValue(const CartPendulumParams& model, const CostParams& cost, const Horizon& plan,
                std::span<const State> rho, int steps, double u2) {
  double value = 0.0;
  for (int k = 0; k < steps; ++k) {
    value += (u2 - plan.u[k]) * InputSensitivityOverStep(model, cost, plan, rho, k);
  }
  return value;
}

Criterion::Criterion(const CriterionParams& params,
                     const NominalControllerParams& controller_params)
    : params_((Validate(params), params)), controller_params_(controller_params) {
  if (params_.kind == CriterionKind::kMig) {
    const int steps = SacHorizonSteps(controller_params.sac, controller_params.period_s);
    ResizeHorizon(steps, controller_params.period_s / controller_params.sac.steps_per_period,
                  &zero_plan_);
    rho_.assign(steps + 1, State::Zero());
  }
}

CriterionResult Criterion::Evaluate(const NominalController& controller, const State& x, double u_c,
                                    double u_user) {
  switch (params_.kind) {
    case CriterionKind::kNone:
      return {};
    case CriterionKind::kOcip:
      return EvaluateOcip(params_, std::span<const double>(&u_c, 1),
                          std::span<const double>(&u_user, 1));
    case CriterionKind::kMig:
      break;
  }
  const CartPendulumParams& model = controller_params_.model;
  const CostParams& cost = controller_params_.cost;
  const int first_period = controller_params_.sac.steps_per_period;
  const double u2 = std::clamp(u_user, -model.u_sat_mps2, model.u_sat_mps2);
  double value = 0.0;
  if (params_.mig_nominal == MigNominal::kZero) {
    SetHorizonStart(x, &zero_plan_);
    SimulateHorizon(model, cost, 0.0, 0, std::numeric_limits<double>::infinity(), &zero_plan_);
    ComputeAdjoint(model, cost, zero_plan_, rho_);
    value = MigValue(model, cost, zero_plan_, rho_, first_period, u2);
  } else {
    // The controller's kept plan; its adjoint is reused when SAC kept its nominal.
    const Horizon& plan = controller.plan();
    if (plan.adjoint_valid) {
      value = MigValue(model, cost, plan, plan.rho, first_period, u2);
    } else {
      ComputeAdjoint(model, cost, plan, rho_);
      value = MigValue(model, cost, plan, rho_, first_period, u2);
    }
  }
  return {value <= 0.0, value};
}

}  // namespace hsc::core
