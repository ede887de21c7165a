#pragma once

// Acceptance criteria (ARCHITECTURE §3, the paper's "Acceptance Criteria") behind one interface:
// MIG with the `zero` (default) or `controller` nominal, OCIP with cone angle γ and an optional
// indifference dead-band, and None.

#include <span>
#include <string_view>

#include "hsc/core/control/horizon.hpp"
#include "hsc/core/control/nominal_controller.hpp"

namespace hsc::core {

enum class CriterionKind { kNone, kMig, kOcip };
/// MIG's nominal u1: zero (the lab's implementation, the default) or the nominal controller's
/// current open-loop schedule (the paper's text).
enum class MigNominal { kZero, kController };

std::string_view ToString(CriterionKind kind);
std::string_view ToString(MigNominal nominal);
/// Throw std::invalid_argument naming the text and the accepted values.
CriterionKind ParseCriterionKind(std::string_view text);  ///< "none", "mig", "ocip"
MigNominal ParseMigNominal(std::string_view text);        ///< "zero", "controller"

/// One criterion's parameters. Stored with each trial.
struct CriterionParams {
  CriterionKind kind = CriterionKind::kNone;
  MigNominal mig_nominal = MigNominal::kZero;
  double ocip_cone_angle_rad = 1.5707963267948966;  ///< γ ∈ (0, π]; default π/2.
  bool ocip_indifference_enabled = false;  ///< Accept when ‖u_c‖ < ocip_indifference_mps2.
  double ocip_indifference_mps2 = 0.5;
};

/// Throws std::invalid_argument naming the field (γ outside (0, π], negative dead-band).
void Validate(const CriterionParams& params);

/// A criterion's verdict. `value`: the MIG integral (accept when ≤ 0), OCIP's inner product
/// ⟨u_c, u_user⟩, 0 for None.
struct CriterionResult {
  bool accepted = true;
  double value = 0.0;
};

/// OCIP for inputs of any size n_u ≥ 1: accept when ⟨u_c, u_user⟩ > 0 (strict, so u_c = 0
/// rejects) and the angle between them ≤ γ, or when the dead-band is on and ‖u_c‖ is below it.
/// Sizes must agree (programmer error otherwise). Real-time safe.
CriterionResult EvaluateOcip(const CriterionParams& params, std::span<const double> u_c,
                             std::span<const double> u_user);

/// MIG of replacing the plan's input by u2 on the first `steps` horizon steps:
/// Σ_k (u2 − u1[k]) ∫_{t_k}^{t_{k+1}} ρᵀ ∂f/∂u dt (Simpson), ρ the given adjoint of the state
/// cost along the plan. Real-time safe.
double MigValue(const CartPendulumParams& model, const CostParams& cost, const Horizon& plan,
                std::span<const State> rho, int steps, double u2);

/// Evaluates one criterion at a tick, after controller.Step(x) for the same x. Owns its
/// buffers (the zero-input horizon and an adjoint), sized at construction.
class Criterion {
 public:
  /// Throws std::invalid_argument on bad parameters.
  Criterion(const CriterionParams& params, const NominalControllerParams& controller_params);

  /// u_user is saturated to ±u_sat before MIG judges it (that is what would be applied).
  /// Real-time safe.
  CriterionResult Evaluate(const NominalController& controller, const State& x, double u_c,
                           double u_user);

  const CriterionParams& params() const { return params_; }

 private:
  CriterionParams params_;
  NominalControllerParams controller_params_;
  Horizon zero_plan_;
  std::vector<State> rho_;
};

}  // namespace hsc::core
