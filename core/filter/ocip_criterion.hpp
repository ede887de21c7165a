#pragma once

// OCIP (ARCHITECTURE §3): an input is accepted when it points within γ of the nominal
// controller's, with an optional indifference dead-band on the controller's output.

#include <span>

#include "hsc/core/filter/criterion_params.hpp"

namespace hsc::core {

/// OCIP for inputs of any size n_u ≥ 1: accept when ⟨u_c, u_user⟩ > 0 (strict, so u_c = 0
/// rejects) and the angle between them ≤ γ, or when the dead-band is on and ‖u_c‖ is below it.
/// Sizes must agree (programmer error otherwise). Real-time safe.
CriterionResult EvaluateOcip(const CriterionParams& params, std::span<const double> u_c,
                             std::span<const double> u_user);

}  // namespace hsc::core
