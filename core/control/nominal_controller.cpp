#include "hsc/core/control/nominal_controller.hpp"

#include <algorithm>
#include <cmath>

namespace hsc::core {

NominalControllerParams NominalControllerDefaults(Coupling coupling) {
  NominalControllerParams params;
  params.model.coupling = coupling;
  params.sac = SacDefaultsFor(coupling);
  return params;
}

void Validate(const NominalControllerParams& params) {
  Validate(params.model);
  Validate(params.cost);
  Validate(params.sac, params.period_s);
  Validate(params.lqr);
  Validate(params.handover);
}

std::string_view ToString(ControllerMode mode) {
  return mode == ControllerMode::kSac ? "sac" : "lqr";
}

NominalController::NominalController(const NominalControllerParams& params)
    : params_((Validate(params), params)),
      lqr_(UprightLqr(params.model, params.lqr)),
      gain_(lqr_.K.row(0)),
      sac_(params.sac, params.period_s) {
  const Horizon& sac_plan = sac_.buffers[0];
  ResizeHorizon(sac_plan.steps, sac_plan.step_s, &lqr_plan_);
}

void NominalController::Reset() {
  ResetSac(&sac_);
  mode_ = ControllerMode::kSac;
}

const Horizon& NominalController::plan() const {
  return mode_ == ControllerMode::kSac ? sac_.buffers[sac_.kept] : lqr_plan_;
}

void NominalController::LqrRollout(const State& x) {
  SetHorizonStart(x, &lqr_plan_);
  SimulateLinearFeedback(params_.model, params_.cost, gain_, &lqr_plan_);
}

double NominalController::Step(const State& x, CompanionHorizon* companion) {
  const double theta = std::abs(WrapAngle(x[kTheta]));
  const double theta_dot = std::abs(x[kThetaDot]);
  const HandoverParams& box = params_.handover;
  if (mode_ == ControllerMode::kSac) {
    if (theta < box.enter_theta_rad && theta_dot < box.enter_theta_dot_radps) {
      mode_ = ControllerMode::kLqr;
    }
  } else if (theta > box.exit_theta_rad || theta_dot > box.exit_theta_dot_radps) {
    // Hand back to SAC, warm-started from the LQR's last open-loop schedule.
    mode_ = ControllerMode::kSac;
    SeedSacSchedule(lqr_plan_.u, &sac_);
  }
  if (mode_ == ControllerMode::kSac) {
    SacStep(params_.model, params_.cost, params_.sac, x, &sac_, &sac_info_, companion);
    return sac_info_.u_c;
  }
  LqrRollout(x);
  return lqr_plan_.u[0];
}

}  // namespace hsc::core
