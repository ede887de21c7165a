#include "hsc/core/filter/criterion.hpp"

#include <gtest/gtest.h>

#include <span>

namespace hsc::core {
namespace {

TEST(Criterion, NoneAcceptsEverything) {
  const NominalControllerParams controller_params = NominalControllerDefaults();
  NominalController controller(controller_params);
  Criterion none(CriterionParams{}, controller_params);
  const State x(1.0, 0.0, 0.0, 0.0);
  const double u_c = controller.Step(x);
  for (double u : {-50.0, 0.0, 3.0}) EXPECT_TRUE(none.Evaluate(controller, x, u_c, u).accepted);
}

TEST(Criterion, OcipIsJudgedOnTheScalarInputs) {
  const NominalControllerParams controller_params = NominalControllerDefaults();
  NominalController controller(controller_params);
  CriterionParams params;
  params.kind = CriterionKind::kOcip;
  params.ocip_indifference_enabled = true;
  Criterion ocip(params, controller_params);
  const State x(1.0, 0.0, 0.0, 0.0);
  const double u_c = controller.Step(x);
  for (double u : {-3.0, 0.0, 2.0}) {
    const CriterionResult expected =
        EvaluateOcip(params, std::span<const double>(&u_c, 1), std::span<const double>(&u, 1));
    const CriterionResult got = ocip.Evaluate(controller, x, u_c, u);
    EXPECT_EQ(got.accepted, expected.accepted) << u;
    EXPECT_EQ(got.value, expected.value) << u;
  }
}

}  // namespace
}  // namespace hsc::core
