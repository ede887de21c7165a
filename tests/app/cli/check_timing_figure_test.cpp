#include "hsc/app/cli/check_timing_figure.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace hsc::app::check_timing {
namespace {

TEST(CheckTimingFigure, ValueFindsStatisticsFurtherValuesAndCounts) {
  Figure f;
  f.stats = {{"p50", 1.5}};
  f.extra = {{"ratio", 0.9}};
  f.counts = {{"count", 3}};
  EXPECT_DOUBLE_EQ(*Value(f, "p50"), 1.5);
  EXPECT_DOUBLE_EQ(*Value(f, "ratio"), 0.9);
  EXPECT_DOUBLE_EQ(*Value(f, "count"), 3.0);
  EXPECT_FALSE(Value(f, "p99").has_value());
}

TEST(CheckTimingFigure, JudgePassesOnlyAMeasuredFiniteStatisticWithinItsLimit) {
  Figure f;
  f.stats = {{"p99", 2.0}};
  f.budget = {"p99", 2.0};
  Judge(&f);
  EXPECT_TRUE(f.pass) << "the limit itself passes";
  f.budget.limit = 1.9;
  Judge(&f);
  EXPECT_FALSE(f.pass);
  f.budget = {"p999", 100.0};
  Judge(&f);
  EXPECT_FALSE(f.pass) << "a statistic the figure lacks fails";
  f.budget = {"p99", 100.0};
  f.measured = false;
  Judge(&f);
  EXPECT_FALSE(f.pass) << "a figure that could not be measured fails";
  f.measured = true;
  f.stats = {{"p99", std::numeric_limits<double>::quiet_NaN()}};
  Judge(&f);
  EXPECT_FALSE(f.pass);
}

TEST(CheckTimingFigure, MillisecondFiguresScaleMicrosecondDurations) {
  std::vector<double> us = {3000.0, 1000.0, 2000.0};
  const std::map<std::string, TimingBudget> budgets = {{"x", {"p99", 5.0}}};
  const Figure f = MillisecondFigure("x", us, {"samples", 3}, budgets, "note");
  EXPECT_EQ(f.unit, "ms");
  EXPECT_DOUBLE_EQ(*Value(f, "max"), 3.0);
  EXPECT_DOUBLE_EQ(*Value(f, "p50"), 2.0);
  EXPECT_FALSE(Value(f, "p999").has_value());
  EXPECT_DOUBLE_EQ(*Value(f, "samples"), 3.0);
  EXPECT_EQ(f.budget.limit, 5.0);
  EXPECT_EQ(f.note, "note");
  std::vector<double> again = {3000.0, 1000.0, 2000.0};
  const auto stats = Stats(again, 1.0, true);
  ASSERT_EQ(stats.size(), 4u);
  EXPECT_EQ(stats[2].first, "p999");
  EXPECT_DOUBLE_EQ(stats[3].second, 3000.0);
}

}  // namespace
}  // namespace hsc::app::check_timing
