#include "hsc/core/filter/criterion_params.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace hsc::core {
namespace {

TEST(CriterionParse, NamesTheBadTextAndTheAcceptedValues) {
  EXPECT_EQ(ParseCriterionKind("mig"), CriterionKind::kMig);
  EXPECT_EQ(ParseMigNominal(ToString(MigNominal::kController)), MigNominal::kController);
  try {
    ParseCriterionKind("MIGG");
    FAIL() << "expected an exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'MIGG'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'ocip'"), std::string::npos) << e.what();
  }
  CriterionParams params;
  params.kind = CriterionKind::kOcip;
  params.ocip_cone_angle_rad = 4.0;
  EXPECT_THROW(Validate(params), std::invalid_argument);
}

}  // namespace
}  // namespace hsc::core
