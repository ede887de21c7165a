#include "hsc/core/filter/hybrid_filter.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

namespace hsc::core {
namespace {

TEST(HybridFilter, AcceptedInputPassesSaturated) {
  const HybridFilterParams params;
  EXPECT_EQ(ApplyHybridFilter(params, 20.0, true, 3.5, -1.0), 3.5);
  EXPECT_EQ(ApplyHybridFilter(params, 20.0, true, 35.0, -1.0), 20.0);
  EXPECT_EQ(ApplyHybridFilter(params, 20.0, true, -21.0, 5.0), -20.0);
}

TEST(HybridFilter, RejectionGivesExactlyZero) {
  const HybridFilterParams params;
  const double applied = ApplyHybridFilter(params, 20.0, false, 7.0, 4.0);
  EXPECT_EQ(applied, 0.0);
  EXPECT_FALSE(std::signbit(applied));
}

TEST(HybridFilter, ReplaceModeGivesTheControllerOutputOnRejection) {
  HybridFilterParams params;
  params.on_reject = RejectAction::kReplaceWithController;
  EXPECT_EQ(ApplyHybridFilter(params, 20.0, false, 7.0, -4.25), -4.25);
  EXPECT_EQ(ApplyHybridFilter(params, 20.0, true, 7.0, -4.25), 7.0);
}

TEST(HybridFilter, VectorInputsSaturatePerComponent) {
  const HybridFilterParams params;
  const std::array<double, 3> user = {25.0, -3.0, -40.0};
  const std::array<double, 3> u_c = {1.0, 2.0, 3.0};
  std::array<double, 3> applied{};
  ApplyHybridFilter(params, 20.0, true, user, u_c, applied);
  EXPECT_EQ(applied, (std::array<double, 3>{20.0, -3.0, -20.0}));
  ApplyHybridFilter(params, 20.0, false, user, u_c, applied);
  EXPECT_EQ(applied, (std::array<double, 3>{0.0, 0.0, 0.0}));
  HybridFilterParams replace;
  replace.on_reject = RejectAction::kReplaceWithController;
  ApplyHybridFilter(replace, 20.0, false, user, u_c, applied);
  EXPECT_EQ(applied, u_c);
}

TEST(HybridFilter, ParsesTheRejectActionNamingBadText) {
  EXPECT_EQ(ParseRejectAction("replace"), RejectAction::kReplaceWithController);
  EXPECT_EQ(ParseRejectAction(ToString(RejectAction::kZero)), RejectAction::kZero);
  try {
    ParseRejectAction("hold");
    FAIL() << "expected an exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'hold'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace hsc::core
