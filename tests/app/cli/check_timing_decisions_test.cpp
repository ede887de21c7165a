#include "hsc/app/cli/check_timing_measurements.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>

namespace hsc::app::check_timing {
namespace {

TEST(CheckTimingDecisions, EachCriterionGivesItsMedianP999AndAllocationFigures) {
  CheckTimingOptions o;
  o.decisions = 30;
  const auto budgets = ParseTimingBudgets({});
  std::vector<Figure> figures;
  MeasureDecisionFigures(o, budgets, &figures);
  std::set<std::string> names;
  for (const Figure& f : figures) {
    names.insert(f.name);
    EXPECT_DOUBLE_EQ(*Value(f, "decisions"), 30.0) << f.name;
    EXPECT_EQ(f.budget.stat, budgets.at(f.name).stat) << f.name;
  }
  EXPECT_EQ(names,
            (std::set<std::string>{
                "decision_mig_median", "decision_mig_p999", "decision_mig_allocations",
                "decision_sac_mig_median", "decision_sac_mig_p999", "decision_sac_mig_allocations",
                "decision_ocip_median", "decision_ocip_p999", "decision_ocip_allocations"}));
  EXPECT_EQ(figures.at(2).unit, "allocations");
  EXPECT_TRUE(Value(figures.at(2), "count").has_value());
  EXPECT_LE(*Value(figures.at(0), "p50"), *Value(figures.at(0), "max"));
}

}  // namespace
}  // namespace hsc::app::check_timing
