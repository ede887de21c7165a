#include "hsc/app/cli/set_outcomes.hpp"

#include <gtest/gtest.h>

namespace hsc::app {
namespace {

storage::TrialRecord Trial(core::TrialStatus status, double success, double balance_s,
                           double time_to_success_s, std::optional<double> pra,
                           std::optional<double> shadow_pra) {
  storage::TrialRecord t;
  t.status = status;
  t.assistance = "mig";
  core::TrialMetrics& m = t.metrics.emplace();
  m.success = success != 0.0;
  m.balance_time_s = balance_s;
  m.time_to_success_s = time_to_success_s;
  m.pra = pra;
  m.shadow_pra = shadow_pra;
  return t;
}

TEST(SetOutcomes, AveragesTheCompleteTrialsOnly) {
  SetOutcomes set;
  EXPECT_TRUE(set.Add(Trial(core::TrialStatus::kComplete, 1.0, 4.0, 10.0, 0.25, 0.5)));
  EXPECT_TRUE(set.Add(Trial(core::TrialStatus::kComplete, 0.0, 1.0, 30.0, 0.75, 0.1)));
  EXPECT_FALSE(set.Add(Trial(core::TrialStatus::kAborted, 1.0, 99.0, 1.0, 1.0, 1.0)));
  EXPECT_FALSE(set.Add(Trial(core::TrialStatus::kIncomplete, 1.0, 99.0, 1.0, 1.0, 1.0)));
  EXPECT_EQ(set.trials(), 2);
  EXPECT_EQ(set.assistance(), "mig");
  EXPECT_DOUBLE_EQ(set.success_rate(), 0.5);
  EXPECT_DOUBLE_EQ(set.balance_time_s(), 2.5);
  EXPECT_DOUBLE_EQ(set.time_to_success_s(), 20.0);
  // The applied criterion's PRA wins over the shadow's.
  ASSERT_TRUE(set.pra_percent().has_value());
  EXPECT_DOUBLE_EQ(*set.pra_percent(), 50.0);
  EXPECT_EQ(set.PraText(1), "50.0");
}

TEST(SetOutcomes, UsesTheShadowCriterionInUnassistedTrialsAndShowsADashWithoutAny) {
  SetOutcomes unassisted;
  unassisted.Add(Trial(core::TrialStatus::kComplete, 0.0, 0.0, 30.0, std::nullopt, 0.625));
  EXPECT_EQ(unassisted.PraText(0), "62");  // 62.5 to even
  EXPECT_EQ(unassisted.PraText(2), "62.50");
  SetOutcomes none;
  none.Add(Trial(core::TrialStatus::kComplete, 1.0, 0.0, 30.0, std::nullopt, std::nullopt));
  EXPECT_FALSE(none.pra_percent().has_value());
  EXPECT_EQ(none.PraText(1), "-");
  SetOutcomes empty;
  EXPECT_EQ(empty.trials(), 0);
  EXPECT_DOUBLE_EQ(empty.success_rate(), 0.0);
}

// A complete trial whose metrics were not computed still counts as a trial of the set: no
// success, no balance, no time, no PRA.
TEST(SetOutcomes, ACompleteTrialWithoutMetricsCountsAsNothingAchieved) {
  SetOutcomes set;
  set.Add(Trial(core::TrialStatus::kComplete, 1.0, 4.0, 10.0, 0.25, std::nullopt));
  storage::TrialRecord bare = Trial(core::TrialStatus::kComplete, 1.0, 4.0, 10.0, 0.25, 0.5);
  bare.metrics.reset();
  EXPECT_TRUE(set.Add(bare));
  EXPECT_EQ(set.trials(), 2);
  EXPECT_DOUBLE_EQ(set.success_rate(), 0.5);
  EXPECT_DOUBLE_EQ(set.balance_time_s(), 2.0);
  EXPECT_DOUBLE_EQ(set.time_to_success_s(), 5.0);
  EXPECT_EQ(set.PraText(1), "25.0");
}

}  // namespace
}  // namespace hsc::app
