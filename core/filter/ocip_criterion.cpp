#include "hsc/core/filter/ocip_criterion.hpp"

#include <cassert>
#include <cmath>
#include <numbers>

namespace hsc::core {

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

}  // namespace hsc::core
