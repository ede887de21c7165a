#include "hsc/ui/detail/plot.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace hsc::ui::detail {
namespace {

TEST(NiceTicks, WidensToStepsOfOneTwoOrFive) {
  double lo = 0.7;
  double hi = 5.6;
  EXPECT_EQ(NiceTicks(&lo, &hi, 6), (std::vector<double>{0, 1, 2, 3, 4, 5, 6}));
  EXPECT_DOUBLE_EQ(lo, 0.0);
  EXPECT_DOUBLE_EQ(hi, 6.0);
  lo = -13.0;
  hi = 42.0;
  const std::vector<double> t = NiceTicks(&lo, &hi, 5);
  EXPECT_DOUBLE_EQ(lo, -20.0);
  EXPECT_DOUBLE_EQ(hi, 50.0);
  EXPECT_DOUBLE_EQ(t[1] - t[0], 10.0);
}

TEST(NiceTicks, ExpandsAnEmptyRange) {
  double lo = 3.0;
  double hi = 3.0;
  NiceTicks(&lo, &hi, 5);
  EXPECT_LT(lo, 3.0);
  EXPECT_GT(hi, 3.0);
}

TEST(TicksInside, StaysWithinTheRange) {
  EXPECT_EQ(TicksInside(-3.14159, 3.14159, 6), (std::vector<double>{-3, -2, -1, 0, 1, 2, 3}));
  const std::vector<double> fine = TicksInside(1.0, 4.0, 12);  // step 0.2
  ASSERT_EQ(fine.size(), 16u);
  EXPECT_NEAR(fine.front(), 1.0, 1e-12);
  EXPECT_NEAR(fine.back(), 4.0, 1e-12);
  EXPECT_NEAR(fine[1] - fine[0], 0.2, 1e-12);
}

TEST(IntegerTicks, NeverStepsBelowOne) {
  EXPECT_EQ(IntegerTicks(1, 4, 12), (std::vector<double>{1, 2, 3, 4}));
  EXPECT_EQ(IntegerTicks(1, 30, 10),
            (std::vector<double>{1, 3, 5, 7, 9, 11, 13, 15, 17, 19, 21, 23, 25, 27, 29}));
}

}  // namespace
}  // namespace hsc::ui::detail
