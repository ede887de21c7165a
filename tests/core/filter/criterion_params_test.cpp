#include "hsc/core/filter/criterion_params.hpp"

#include <gtest/gtest.h>

#include <numbers>
#include <stdexcept>
#include <string>

namespace hsc::core {
namespace {

// The defaults are ARCHITECTURE §3's (core/README.md, "Defaults"), restated from the design text.
TEST(CriterionParams, DefaultsAreUnassistedWithMigZeroNominalAndOcipRightAngle) {
  const CriterionParams p;
  EXPECT_EQ(p.kind, CriterionKind::kNone);
  EXPECT_EQ(p.mig_nominal, MigNominal::kZero);
  EXPECT_EQ(p.ocip_cone_angle_rad, std::numbers::pi / 2.0);
  EXPECT_FALSE(p.ocip_indifference_enabled);
  EXPECT_EQ(p.ocip_indifference_mps2, 0.5);
}

TEST(CriterionNames, AreTheSpellingsOfProtocolFilesAndStoredParameters) {
  EXPECT_EQ(ToString(CriterionKind::kNone), "none");
  EXPECT_EQ(ToString(CriterionKind::kMig), "mig");
  EXPECT_EQ(ToString(CriterionKind::kOcip), "ocip");
  EXPECT_EQ(ToString(MigNominal::kZero), "zero");
  EXPECT_EQ(ToString(MigNominal::kController), "controller");
  for (CriterionKind kind : {CriterionKind::kNone, CriterionKind::kMig, CriterionKind::kOcip}) {
    EXPECT_EQ(ParseCriterionKind(ToString(kind)), kind);
  }
  EXPECT_EQ(ParseMigNominal("zero"), MigNominal::kZero);
}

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
