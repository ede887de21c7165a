#include "hsc/app/cli/check_timing_measurements.hpp"

#include <gtest/gtest.h>

namespace hsc::app::check_timing {
namespace {

TEST(CheckTimingStorage, CommitsAndClosesInATemporaryDatabase) {
  CheckTimingOptions o;
  o.chunks = 2;
  o.trial_closes = 3;
  std::vector<Figure> figures;
  MeasureStorageFigures(o, ParseTimingBudgets({}), &figures);
  ASSERT_EQ(figures.size(), 2u);
  EXPECT_EQ(figures[0].name, "chunk_commit");
  EXPECT_DOUBLE_EQ(*Value(figures[0], "chunks"), 2.0);
  EXPECT_EQ(figures[1].name, "trial_close");
  EXPECT_DOUBLE_EQ(*Value(figures[1], "trials"), 3.0);
  for (const Figure& f : figures) {
    EXPECT_EQ(f.unit, "ms");
    EXPECT_TRUE(f.measured);
    EXPECT_LE(*Value(f, "p50"), *Value(f, "max"));
  }
}

}  // namespace
}  // namespace hsc::app::check_timing
