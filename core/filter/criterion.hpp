#pragma once

// Acceptance criteria (ARCHITECTURE §3, the paper's "Acceptance Criteria") behind one interface:
// MIG with the `zero` (default) or `controller` nominal (mig_criterion), OCIP with cone angle γ
// and an optional indifference dead-band (ocip_criterion), and None.

#include "hsc/core/control/nominal_controller.hpp"
#include "hsc/core/filter/criterion_params.hpp"
#include "hsc/core/filter/mig_criterion.hpp"
#include "hsc/core/filter/ocip_criterion.hpp"

namespace hsc::core {

/// Evaluates one criterion at a tick, after controller.Step(x) for the same x. Owns its
/// buffers (MIG's workspace), sized at construction.
class Criterion {
 public:
  /// Throws std::invalid_argument on bad parameters.
  Criterion(const CriterionParams& params, const NominalControllerParams& controller_params);

  /// u_user is saturated to ±u_sat before MIG judges it (that is what would be applied).
  /// Real-time safe.
  CriterionResult Evaluate(const NominalController& controller, const State& x, double u_c,
                           double u_user);

  const CriterionParams& params() const { return params_; }

  /// MIG with the zero nominal: its workspace, whose zero-input plan the controller may simulate
  /// beside its own (MigWorkspace::zero_plan_ready). nullptr for every other criterion.
  MigWorkspace* ZeroInputWorkspace() {
    return params_.kind == CriterionKind::kMig && params_.mig_nominal == MigNominal::kZero
               ? &mig_
               : nullptr;
  }

 private:
  CriterionParams params_;
  NominalControllerParams controller_params_;
  MigWorkspace mig_;
};

}  // namespace hsc::core
