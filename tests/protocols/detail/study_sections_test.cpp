#include "hsc/protocols/detail/study_sections.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "../protocol_text.hpp"

namespace hsc::protocols::detail {

namespace {

const char* const kGroups = R"([{"id": "a", "name": "A", "ratio": 1, "target": 2},
                                {"id": "b", "name": "B", "ratio": 2, "target": 4}])";

TEST(StudySections, AssistanceNamesGroupsSessionsAndSetsOfTheProtocol) {
  const Context c("a.json");
  const std::vector<Group> groups = ReadGroups(c, Json::parse(kGroups), "/groups");
  ASSERT_EQ(groups.size(), 2u);
  EXPECT_EQ(groups[1].ratio, 2);
  const std::vector<SessionSpec> sessions = {SessionSpec{"s1", 0, 0, 0, {SetSpec{"set1", 3}}}};
  const std::vector<AssistanceEntry> entries =
      ReadAssistance(c, Json::parse(R"([{"group": "b", "session": "s1", "set": "set1",
                       "criterion": {"type": "mig"}, "shadow": {"type": "ocip"}}])"),
                     "/assistance", groups, sessions);
  ASSERT_EQ(entries.size(), 1u);
  EXPECT_EQ(entries[0].group_id, "b");
  EXPECT_EQ(entries[0].assistance.criterion.kind, core::CriterionKind::kMig);
  ASSERT_TRUE(entries[0].assistance.shadow.has_value());
  const Json unknown_set = Json::parse(
      R"([{"group": "b", "session": "s1", "set": "set2", "criterion": {"type": "mig"}}])");
  const auto refused =
      test::RefusalOf([&] { ReadAssistance(c, unknown_set, "/assistance", groups, sessions); });
  ASSERT_TRUE(refused.has_value());
  EXPECT_EQ(std::string(refused->what()),
            "a.json: /assistance/0/set: expected a set of session s1 (one of set1), got "
            "\"set2\"");
}

TEST(StudySections, StrataAndEligibilityAreReadAndCheckedForConsistency) {
  const Context c("e.json");
  const std::vector<StratificationFactor> factors = ReadStratification(
      c, Json::parse(R"([{"id": "sex", "levels": ["f", "m"]}])"), "/stratification");
  ASSERT_EQ(factors.size(), 1u);
  EXPECT_EQ(factors[0].levels, (std::vector<std::string>{"f", "m"}));
  const EligibilityCriteria e = ReadEligibility(
      c, Json::parse(R"({"age_min_years": 20, "dominant_hand": "left"})"), "/eligibility");
  EXPECT_EQ(e.age_min_years, 20);
  EXPECT_EQ(e.dominant_hand, HandRequirement::kLeft);
  const Json reversed = Json::parse(R"({"age_min_years": 40, "age_max_years": 30})");
  const auto ages = test::RefusalOf([&] { ReadEligibility(c, reversed, "/eligibility"); });
  ASSERT_TRUE(ages.has_value());
  EXPECT_EQ(ages->pointer(), "/eligibility/age_max_years");
}

}  // namespace
}  // namespace hsc::protocols::detail
