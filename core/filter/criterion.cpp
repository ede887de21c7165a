#include "hsc/core/filter/criterion.hpp"

#include <span>

namespace hsc::core {

Criterion::Criterion(const CriterionParams& params,
                     const NominalControllerParams& controller_params)
    : params_((Validate(params), params)), controller_params_(controller_params) {
  if (params_.kind == CriterionKind::kMig) mig_ = MakeMigWorkspace(controller_params);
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
  return EvaluateMig(controller_params_, params_.mig_nominal, controller, x, u_user, mig_);
}

}  // namespace hsc::core
