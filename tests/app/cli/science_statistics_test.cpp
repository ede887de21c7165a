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

TEST(ScienceStatistics, StudentTTestUsesThePooledVarianceAndTheSumOfBothDfs) {
  // {1, 3} and {4, 6}: pooled variance 2, se = √(2 (1/2 + 1/2)), df 2.
  const TTest t = StudentTTest(std::vector<double>{1, 3}, std::vector<double>{4, 6});
  ASSERT_TRUE(t.valid);
  EXPECT_NEAR(t.t, -3.0 / std::sqrt(2.0), 1e-12);
  EXPECT_DOUBLE_EQ(t.df, 2.0);
  EXPECT_NEAR(t.p, PTwoDf(t.t), 1e-9);
  // Unequal sizes and variances: {2, 3, 4, 5} (variance 5/3) and {1, 2, 3} (variance 1):
  // pooled (3 · 5/3 + 2 · 1) / 5 = 1.4, se = √(1.4 (1/4 + 1/3)), df 5 (Welch's would differ).
  const TTest u = StudentTTest(std::vector<double>{2, 3, 4, 5}, std::vector<double>{1, 2, 3});
  ASSERT_TRUE(u.valid);
  EXPECT_NEAR(u.t, 1.5 / std::sqrt(1.4 * (0.25 + 1.0 / 3.0)), 1e-12);
  EXPECT_DOUBLE_EQ(u.df, 5.0);
  EXPECT_FALSE(StudentTTest(std::vector<double>{1, 1}, std::vector<double>{1, 1}).valid);
}

// The noncentral t's cumulative probability by its definition, integrated numerically and
// independently of Boost.Math's noncentral t: T = (Z + δ) / √(V/ν), V ~ χ²(ν), so
// P(T ≤ t) = ∫ Φ(t √(v/ν) − δ) f_χ²(v) dv (Simpson's rule; ν ≥ 4 keeps the density smooth at 0).
double NoncentralTCdf(double t, double df, double ncp) {
  const int intervals = 40000;
  const double upper = df + 80.0 * std::sqrt(2.0 * df) + 80.0;
  const double h = upper / intervals;
  const double log_norm = -(df / 2.0) * std::log(2.0) - std::lgamma(df / 2.0);
  auto f = [&](double v) {
    if (v <= 0.0) return 0.0;
    const double density = std::exp(log_norm + (df / 2.0 - 1.0) * std::log(v) - v / 2.0);
    return 0.5 * std::erfc(-(t * std::sqrt(v / df) - ncp) / std::sqrt(2.0)) * density;
  };
  double sum = f(0.0) + f(upper);
  for (int i = 1; i < intervals; ++i) sum += (i % 2 == 1 ? 4.0 : 2.0) * f(i * h);
  return sum * h / 3.0;
}

TEST(ScienceStatistics, CohensDIsTheDifferenceOverThePooledSdWithTheNoncentralTInterval) {
  const std::vector<double> a = {5.1, 6.3, 4.8, 7.0, 6.1, 5.5};
  const std::vector<double> b = {4.0, 4.9, 5.2, 3.8, 4.4};
  const EffectSize d = CohensD(a, b);
  ASSERT_TRUE(d.valid);
  const Summary sa = Summarize(a);
  const Summary sb = Summarize(b);
  const double sp = std::sqrt((5.0 * sa.sd * sa.sd + 4.0 * sb.sd * sb.sd) / 9.0);
  EXPECT_NEAR(d.d, (sa.mean - sb.mean) / sp, 1e-12);
  // At the interval's ends the observed t sits at the 97.5th and 2.5th percentile.
  const double t = StudentTTest(a, b).t;
  const double scale = std::sqrt(1.0 / 6.0 + 1.0 / 5.0);
  EXPECT_NEAR(NoncentralTCdf(t, 9.0, d.ci_low / scale), 0.975, 1e-7);
  EXPECT_NEAR(NoncentralTCdf(t, 9.0, d.ci_high / scale), 0.025, 1e-7);
  EXPECT_LT(d.ci_low, d.d);
  EXPECT_GT(d.ci_high, d.d);
  EXPECT_FALSE(CohensD(std::vector<double>{1}, b).valid);
}

TEST(ScienceStatistics, CohensDzIsTheMeanDifferenceOverItsSdWithTheNoncentralTInterval) {
  const std::vector<double> a = {5, 7, 9, 6, 8};
  const std::vector<double> b = {3, 6, 6, 5, 5};  // d = {2, 1, 3, 1, 3}: mean 2, SD 1
  const EffectSize d = CohensDz(a, b);
  ASSERT_TRUE(d.valid);
  EXPECT_NEAR(d.d, 2.0, 1e-12);
  const double t = 2.0 * std::sqrt(5.0);
  EXPECT_NEAR(NoncentralTCdf(t, 4.0, d.ci_low * std::sqrt(5.0)), 0.975, 1e-7);
  EXPECT_NEAR(NoncentralTCdf(t, 4.0, d.ci_high * std::sqrt(5.0)), 0.025, 1e-7);
}

TEST(ScienceStatistics, PearsonsIntervalIsFishersZ) {
  // r = 0.8, n = 4: z = atanh(0.8) ± 1.959963984540054 / √1.
  const Correlation c = Pearson(std::vector<double>{1, 2, 3, 4}, std::vector<double>{1, 3, 2, 4});
  ASSERT_TRUE(c.valid);
  EXPECT_NEAR(c.ci_low, std::tanh(std::atanh(0.8) - 1.959963984540054), 1e-12);
  EXPECT_NEAR(c.ci_high, std::tanh(std::atanh(0.8) + 1.959963984540054), 1e-12);
  const Correlation three = Pearson(std::vector<double>{1, 2, 3}, std::vector<double>{1, 3, 2});
  EXPECT_TRUE(std::isnan(three.ci_low)) << "n − 3 = 0: no interval";
}

}  // namespace
}  // namespace hsc::app::science
