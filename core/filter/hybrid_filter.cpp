#include "hsc/core/filter/hybrid_filter.hpp"

#include <algorithm>
#include <cassert>
#include <stdexcept>
#include <string>

namespace hsc::core {

std::string_view ToString(RejectAction action) {
  return action == RejectAction::kZero ? "zero" : "replace";
}

RejectAction ParseRejectAction(std::string_view text) {
  if (text == "zero") return RejectAction::kZero;
  if (text == "replace") return RejectAction::kReplaceWithController;
  throw std::invalid_argument("filter rejection action: '" + std::string(text) +
                              "' is not an action; expected 'zero' or 'replace'");
}

void ApplyHybridFilter(const HybridFilterParams& params, double u_sat_mps2, bool accepted,
                       std::span<const double> u_user, std::span<const double> u_c,
                       std::span<double> u_applied) {
  assert(u_user.size() == u_c.size() && u_user.size() == u_applied.size() && !u_user.empty());
  for (std::size_t i = 0; i < u_user.size(); ++i) {
    if (accepted) {
      u_applied[i] = std::clamp(u_user[i], -u_sat_mps2, u_sat_mps2);
    } else {
      u_applied[i] = params.on_reject == RejectAction::kZero ? 0.0 : u_c[i];
    }
  }
}

FilterAction HybridFilterAction(const HybridFilterParams& params, double u_sat_mps2, bool accepted,
                                double u_user) {
  if (accepted) {
    return u_user > u_sat_mps2 || u_user < -u_sat_mps2 ? FilterAction::kSaturate
                                                       : FilterAction::kAccept;
  }
  return params.on_reject == RejectAction::kZero ? FilterAction::kReject : FilterAction::kReplace;
}

double ApplyHybridFilter(const HybridFilterParams& params, double u_sat_mps2, bool accepted,
                         double u_user, double u_c) {
  double applied = 0.0;
  ApplyHybridFilter(params, u_sat_mps2, accepted, std::span<const double>(&u_user, 1),
                    std::span<const double>(&u_c, 1), std::span<double>(&applied, 1));
  return applied;
}

}  // namespace hsc::core
