#pragma once

// An acceptance criterion's parameters and verdict (ARCHITECTURE §3, the paper's "Acceptance
// Criteria"): which criterion (None, MIG, OCIP), MIG's nominal, OCIP's cone angle γ and its
// optional indifference dead-band. Stored with each trial.

#include <string_view>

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
  bool operator==(const CriterionParams&) const = default;
};

/// Throws std::invalid_argument naming the field (γ outside (0, π], negative dead-band).
void Validate(const CriterionParams& params);

/// A criterion's verdict. `value`: the MIG integral (accept when ≤ 0), OCIP's inner product
/// ⟨u_c, u_user⟩, 0 for None.
struct CriterionResult {
  bool accepted = true;
  double value = 0.0;
};

}  // namespace hsc::core
