#include "hsc/core/model/sin_cos_shift.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

namespace hsc::core {
namespace {

// The truth: sin and cos of the exact sum θ + d in long double (64-bit mantissa, so the sum of
// two doubles of these sizes is exact to far below a double's last place).
long double SinOfSum(double theta, double d) {
  return std::sin(static_cast<long double>(theta) + static_cast<long double>(d));
}
long double CosOfSum(double theta, double d) {
  return std::cos(static_cast<long double>(theta) + static_cast<long double>(d));
}

TEST(SinCosShift, SeriesAreTheSineAndCosineOfSmallAnglesToTheLastPlace) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> small(-kSinCosShiftSeriesLimit, kSinCosShiftSeriesLimit);
  const double eps = std::numeric_limits<double>::epsilon();
  for (int i = 0; i < 100000; ++i) {
    const double d = small(rng);
    const long double sin_d = std::sin(static_cast<long double>(d));
    const long double cos_d = std::cos(static_cast<long double>(d));
    ASSERT_LE(std::abs(SinOfSmall(d, d * d) - sin_d), 2.0 * eps * std::abs(sin_d)) << d;
    ASSERT_LE(std::abs(CosOfSmall(d * d) - cos_d), 2.0 * eps * cos_d) << d;
  }
}

TEST(SinCosShift, ShiftedByAStepIsTheSineAndCosineOfTheSumToAboutAnUlp) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
  std::uniform_real_distribution<double> step(-kSinCosShiftSeriesLimit, kSinCosShiftSeriesLimit);
  const double eps = std::numeric_limits<double>::epsilon();
  double worst = 0.0;
  for (int i = 0; i < 100000; ++i) {
    const double theta = angle(rng);
    // Steps of every size an RK4 stage takes, down to a thousandth of a radian and less.
    const double d = step(rng) * std::pow(10.0, -static_cast<double>(i % 5));
    double s, c;
    ShiftSinCos(theta, std::sin(theta), std::cos(theta), d, &s, &c);
    const double error =
        std::max(std::abs(s - SinOfSum(theta, d)), std::abs(c - CosOfSum(theta, d)));
    worst = std::max(worst, error);
    // Absolute: sin and cos are at most 1, and std::sin/std::cos themselves are within an ulp.
    ASSERT_LE(error, 2.0 * eps) << theta << " + " << d;
  }
  EXPECT_GT(worst, 0.0) << "the comparison never saw a rounding: it cannot have compared much";
}

TEST(SinCosShift, LargerOrNonFiniteStepsAreLibmOfTheSum) {
  const double theta = 1.1;
  for (const double d : {0.2500001, -0.3, 2.0, -7.5}) {
    double s, c;
    ShiftSinCos(theta, std::sin(theta), std::cos(theta), d, &s, &c);
    EXPECT_EQ(s, std::sin(theta + d)) << d;
    EXPECT_EQ(c, std::cos(theta + d)) << d;
  }
  double s, c;
  ShiftSinCos(theta, std::sin(theta), std::cos(theta), std::numeric_limits<double>::quiet_NaN(), &s,
              &c);
  EXPECT_TRUE(std::isnan(s));
  EXPECT_TRUE(std::isnan(c));
}

}  // namespace
}  // namespace hsc::core
