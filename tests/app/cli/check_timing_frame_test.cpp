#include "hsc/app/cli/check_timing_measurements.hpp"

#include <gtest/gtest.h>

#include "check_timing_fixture.hpp"

namespace hsc::app::check_timing {
namespace {

TEST(CheckTimingFrame, TheDrawFigureCountsItsFramesAndNamesTheScreenSize) {
  CheckTimingOptions o;
  o.frames = 3;
  const Figure f = OnlyFigure(MeasureFrameFigure, o);
  EXPECT_EQ(f.name, "participant_frame_draw");
  EXPECT_EQ(f.unit, "ms");
  EXPECT_DOUBLE_EQ(*Value(f, "frames"), 3.0);
  EXPECT_DOUBLE_EQ(*Value(f, "width_px"), 1280.0);
  EXPECT_DOUBLE_EQ(*Value(f, "height_px"), 720.0);
  EXPECT_NE(f.note.find("1280x720"), std::string::npos) << f.note;
}

}  // namespace
}  // namespace hsc::app::check_timing
