#include "hsc/protocols/protocol.hpp"

#include <gtest/gtest.h>

#include "protocols_test_util.hpp"

namespace hsc::protocols {
namespace {

TEST(Protocol, RatioSumAddsTheWeights) {
  EXPECT_EQ(RatioSum(test::MakeProtocol({3, 3, 2})), 8);
  EXPECT_EQ(RatioSum(test::MakeProtocol({1, 2})), 3);
}

TEST(Protocol, FindGroupByIdOrNull) {
  const Protocol p = test::MakeProtocol({1, 2});
  ASSERT_NE(FindGroup(p, "g1"), nullptr);
  EXPECT_EQ(FindGroup(p, "g1")->ratio, 2);
  EXPECT_EQ(FindGroup(p, "g9"), nullptr);
}

TEST(Protocol, UnlistedCombinationsAreUnassisted) {
  Protocol p = test::MakeProtocol({1, 1});
  AssistanceEntry e;
  e.group_id = "g1";
  e.session_id = "s1";
  e.set_id = "set1";
  e.assistance.criterion.kind = core::CriterionKind::kOcip;
  p.assistance.push_back(e);
  EXPECT_EQ(AssistanceFor(p, "g1", "s1", "set1").criterion.kind, core::CriterionKind::kOcip);
  EXPECT_EQ(AssistanceFor(p, "g0", "s1", "set1"), AssistanceSettings{});
}

TEST(Protocol, HandNames) {
  EXPECT_STREQ(ToString(Hand::kLeft), "left");
  EXPECT_STREQ(ToString(HandRequirement::kAny), "any");
}

}  // namespace
}  // namespace hsc::protocols
