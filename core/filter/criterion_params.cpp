#include "hsc/core/filter/criterion_params.hpp"

#include <cmath>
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

}  // namespace hsc::core
