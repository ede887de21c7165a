#include "hsc/protocols/settings.hpp"

namespace hsc::protocols {

bool operator==(const TaskSettings& a, const TaskSettings& b) {
  const core::CartPendulumParams& x = a.model;
  const core::CartPendulumParams& y = b.model;
  return x.gravity_mps2 == y.gravity_mps2 && x.length_m == y.length_m && x.mass_kg == y.mass_kg &&
         x.damping == y.damping && x.coupling == y.coupling && x.u_sat_mps2 == y.u_sat_mps2 &&
         a.initial_theta_rad == b.initial_theta_rad &&
         a.track_half_length_m == b.track_half_length_m && a.cart_per_arm == b.cart_per_arm;
}

const char* ToString(CriterionType type) {
  switch (type) {
    case CriterionType::kNone:
      return "none";
    case CriterionType::kMig:
      return "mig";
    case CriterionType::kOcip:
      return "ocip";
  }
  return "?";
}

const char* ToString(MigNominal nominal) {
  return nominal == MigNominal::kZero ? "zero" : "controller";
}

const char* ToString(RmsVariant variant) {
  return variant == RmsVariant::kAngle ? "angle" : "full_state";
}

}  // namespace hsc::protocols
