#include "hsc/core/filter/shared_control.hpp"

namespace hsc::core {

SharedControl::SharedControl(const SharedControlParams& params)
    : params_(params),
      controller_(params.controller),
      criterion_(params.criterion, params.controller),
      shadow_(params.shadow, params.controller) {}

void SharedControl::Reset() {
  controller_.Reset();
}

Decision SharedControl::Decide(const State& x, double u_user) {
  Decision decision;
  // A MIG zero nominal's trajectory from x is simulated beside SAC's own, in SIMD lanes.
  MigWorkspace* zero = criterion_.ZeroInputWorkspace();
  if (zero == nullptr) zero = shadow_.ZeroInputWorkspace();
  CompanionHorizon companion;
  if (zero != nullptr) companion = {&zero->zero_plan, zero->rho};
  decision.u_c = controller_.Step(x, zero != nullptr ? &companion : nullptr);
  if (zero != nullptr) zero->zero_plan_ready = companion.computed;
  decision.controller_mode = controller_.mode();
  const CriterionResult applied = criterion_.Evaluate(controller_, x, decision.u_c, u_user);
  decision.accepted = applied.accepted;
  decision.criterion_value = applied.value;
  decision.u_applied = ApplyHybridFilter(params_.filter, params_.controller.model.u_sat_mps2,
                                         applied.accepted, u_user, decision.u_c);
  decision.action = HybridFilterAction(params_.filter, params_.controller.model.u_sat_mps2,
                                       applied.accepted, u_user);
  if (params_.shadow.kind != CriterionKind::kNone) {
    const CriterionResult shadow = shadow_.Evaluate(controller_, x, decision.u_c, u_user);
    decision.shadow_evaluated = true;
    decision.shadow_accepted = shadow.accepted;
    decision.shadow_value = shadow.value;
  }
  return decision;
}

}  // namespace hsc::core
