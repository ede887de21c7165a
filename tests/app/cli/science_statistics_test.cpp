#include "hsc/app/cli/science_statistics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

namespace hsc::app::science {
namespace {

// Two-sided p of Student's t with 2 degrees of freedom, in closed form (independent of
// Boost.Math): p = 1 − |t| / √(2 + t²).
double PTwoDf(double t) {
  return 1.0 - std::abs(t) / std::sqrt(2.0 + t * t);
}

TEST(ScienceStatistics, SummaryIsTheMeanAndTheSampleStandardDeviation) {
  const std::vector<double> v = {2, 4, 4, 4, 5, 5, 7, 9};  // Σ(v − 5)² = 32
  const Summary s = Summarize(v);
  EXPECT_EQ(s.n, 8u);
  EXPECT_DOUBLE_EQ(s.mean, 5.0);
  EXPECT_NEAR(s.sd, std::sqrt(32.0 / 7.0), 1e-12);
  EXPECT_TRUE(std::isnan(Summarize(std::vector<double>{3.0}).sd));
  EXPECT_TRUE(std::isnan(Summarize(std::vector<double>{}).mean));
}

TEST(ScienceStatistics, WelchTTestMatchesTheHandComputedStatisticAndTheClosedFormP) {
  // Equal variances (2) and sizes (2): se² = 1 + 1, t = (2 − 5)/√2, Welch df = 2 exactly.
  const TTest t = WelchTTest(std::vector<double>{1, 3}, std::vector<double>{4, 6});
  ASSERT_TRUE(t.valid);
  EXPECT_NEAR(t.t, -3.0 / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(t.df, 2.0, 1e-12);
  EXPECT_NEAR(t.p, PTwoDf(t.t), 1e-9);
  EXPECT_FALSE(WelchTTest(std::vector<double>{1}, std::vector<double>{2, 3}).valid);
  EXPECT_FALSE(WelchTTest(std::vector<double>{1, 1}, std::vector<double>{2, 2}).valid);
}

TEST(ScienceStatistics, PairedTTestMatchesTheHandComputedStatisticAndTheClosedFormP) {
  // d = {2, 1, 3}: mean 2, SD 1, t = 2√3, df 2.
  const TTest t = PairedTTest(std::vector<double>{5, 7, 9}, std::vector<double>{3, 6, 6});
  ASSERT_TRUE(t.valid);
  EXPECT_NEAR(t.t, 2.0 * std::sqrt(3.0), 1e-12);
  EXPECT_DOUBLE_EQ(t.df, 2.0);
  EXPECT_NEAR(t.p, PTwoDf(t.t), 1e-9);
  EXPECT_THROW(PairedTTest(std::vector<double>{1, 2}, std::vector<double>{1}),
               std::invalid_argument);
}

TEST(ScienceStatistics, PearsonMatchesTheHandComputedCorrelationAndItsP) {
  // Sxy = 4, Sxx = Syy = 5: r = 0.8; t = 0.8 √(2/0.36), df 2: p = 0.2 exactly.
  const Correlation c = Pearson(std::vector<double>{1, 2, 3, 4}, std::vector<double>{1, 3, 2, 4});
  ASSERT_TRUE(c.valid);
  EXPECT_EQ(c.n, 4u);
  EXPECT_NEAR(c.r, 0.8, 1e-12);
  EXPECT_NEAR(c.p, 0.2, 1e-9);
  EXPECT_FALSE(Pearson(std::vector<double>{1, 2, 3}, std::vector<double>{5, 5, 5}).valid);
  EXPECT_FALSE(Pearson(std::vector<double>{1, 2}, std::vector<double>{1, 2}).valid);
}

}  // namespace
}  // namespace hsc::app::science
