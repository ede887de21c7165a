#include "hsc/core/filter/ocip_criterion.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <span>
#include <vector>

namespace hsc::core {
namespace {

// ---- OCIP ------------------------------------------------------------------------------------

CriterionParams Ocip() {
  CriterionParams params;
  params.kind = CriterionKind::kOcip;
  return params;
}

CriterionResult Ocip1(const CriterionParams& params, double u_c, double u_user) {
  return EvaluateOcip(params, std::span<const double>(&u_c, 1),
                      std::span<const double>(&u_user, 1));
}

TEST(Ocip, ScalarAcceptsTheSameSignAndRejectsTheOpposite) {
  const CriterionParams params = Ocip();
  EXPECT_TRUE(Ocip1(params, 3.0, 0.5).accepted);
  EXPECT_TRUE(Ocip1(params, -3.0, -7.0).accepted);
  EXPECT_FALSE(Ocip1(params, 3.0, -0.5).accepted);
  EXPECT_FALSE(Ocip1(params, -2.0, 4.0).accepted);
  EXPECT_DOUBLE_EQ(Ocip1(params, 3.0, -0.5).value, -1.5);
}

TEST(Ocip, ZeroControllerOutputRejectsByDefaultAndAcceptsWithTheIndifferenceBand) {
  CriterionParams params = Ocip();
  EXPECT_FALSE(params.ocip_indifference_enabled);
  EXPECT_FALSE(Ocip1(params, 0.0, 2.0).accepted);
  EXPECT_FALSE(Ocip1(params, 0.0, -2.0).accepted);
  params.ocip_indifference_enabled = true;
  params.ocip_indifference_mps2 = 0.5;
  EXPECT_TRUE(Ocip1(params, 0.0, 2.0).accepted);
  EXPECT_TRUE(Ocip1(params, 0.3, -2.0).accepted);
  // Outside the band the inner product decides again.
  EXPECT_FALSE(Ocip1(params, 0.6, -2.0).accepted);
}

TEST(Ocip, TwoDimensionalInputOutsideANarrowConeIsRejectedDespiteAPositiveInnerProduct) {
  CriterionParams params = Ocip();
  params.ocip_cone_angle_rad = std::numbers::pi / 6.0;  // 30°
  const std::array<double, 2> u_c = {1.0, 0.0};
  const std::array<double, 2> outside = {std::cos(0.8), std::sin(0.8)};  // 45.8°, ⟨⟩ > 0
  const std::array<double, 2> inside = {std::cos(0.4), -std::sin(0.4)};  // 22.9°
  const CriterionResult out = EvaluateOcip(params, u_c, outside);
  EXPECT_GT(out.value, 0.0);
  EXPECT_FALSE(out.accepted);
  EXPECT_TRUE(EvaluateOcip(params, u_c, inside).accepted);
  // The same input passes the default half-plane test (γ = π/2).
  EXPECT_TRUE(EvaluateOcip(Ocip(), u_c, outside).accepted);
}

}  // namespace
}  // namespace hsc::core
