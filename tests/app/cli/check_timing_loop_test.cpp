#include "hsc/app/cli/check_timing_measurements.hpp"

#include <gtest/gtest.h>

#include "check_timing_fixture.hpp"

namespace hsc::app::check_timing {
namespace {

TEST(CheckTimingLoop, TheLoopFigureHasTheDeviceAndBareStatisticsAndTheirRatio) {
  CheckTimingOptions o;
  o.loop_seconds = 0.1;
  const Figure f = OnlyFigure(MeasureLoopFigure, o);
  EXPECT_EQ(f.name, "device_loop_period_error");
  EXPECT_EQ(f.budget.stat, "ratio");
  for (const char* key : {"p50", "p99", "p999", "max", "bare_p99", "ratio", "bare_halves_ratio"}) {
    EXPECT_TRUE(Value(f, key).has_value()) << key;
  }
  EXPECT_GT(*Value(f, "ticks"), 0.0);
  ASSERT_EQ(f.flags.size(), 2u);
  EXPECT_EQ(f.flags[0].first, "sched_fifo");
}

}  // namespace
}  // namespace hsc::app::check_timing
