#include "hsc/device/rng.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace hsc::device {
namespace {

TEST(Rng, SameSeedSameSequenceDifferentSeedDifferent) {
  Rng a(7);
  Rng b(7);
  Rng c(8);
  int differ = 0;
  for (int i = 0; i < 1000; ++i) {
    const std::uint64_t x = a.NextU64();
    EXPECT_EQ(x, b.NextU64());
    differ += x != c.NextU64() ? 1 : 0;
  }
  EXPECT_GT(differ, 990);
}

TEST(Rng, UniformAndNormalHaveTheirMoments) {
  Rng rng(3);
  constexpr int kN = 200000;
  double sum_u = 0.0;
  double sum_n = 0.0;
  double sum_n2 = 0.0;
  for (int i = 0; i < kN; ++i) {
    const double u = rng.Uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum_u += u;
    const double n = rng.Normal();
    ASSERT_TRUE(std::isfinite(n));
    sum_n += n;
    sum_n2 += n * n;
  }
  // Standard errors: 0.29/sqrt(N) ≈ 6.5e-4 for the uniform mean, 2.2e-3 for the normal's.
  EXPECT_NEAR(sum_u / kN, 0.5, 4e-3);
  EXPECT_NEAR(sum_n / kN, 0.0, 1.5e-2);
  EXPECT_NEAR(sum_n2 / kN, 1.0, 2e-2);
}

TEST(Rng, SkippingANormalLeavesTheStreamAsDrawingItWould) {
  // Every pattern of skips: first or second of a pair, one or several in a row.
  Rng drawn(11);
  Rng skipped(11);
  Rng pattern(12);
  int compared = 0;
  for (int i = 0; i < 20000; ++i) {
    const double value = drawn.Normal();
    if (pattern.Uniform() < 0.5) {
      skipped.SkipNormal();
    } else {
      ASSERT_EQ(skipped.Normal(), value) << "draw " << i;
      ++compared;
    }
  }
  EXPECT_GT(compared, 9000);
}

// The tails and the independence of the two normals of a pair, against the standard normal's
// own numbers: P(|n| > 1.96) = 0.05, P(|n| > 3) = 0.0027, and no correlation between a draw
// and the next (the pair's two) or between pairs.
TEST(Rng, NormalsHaveTheStandardNormalsTailsAndAreUncorrelated) {
  Rng rng(9);
  constexpr int kN = 400000;
  int beyond_196 = 0;
  int beyond_3 = 0;
  double sum_product = 0.0;
  double previous = rng.Normal();
  for (int i = 0; i < kN; ++i) {
    const double n = rng.Normal();
    beyond_196 += std::abs(n) > 1.959964 ? 1 : 0;
    beyond_3 += std::abs(n) > 3.0 ? 1 : 0;
    sum_product += n * previous;
    previous = n;
  }
  // Standard errors: sqrt(0.05·0.95/N) = 3.4e-4, sqrt(0.0027/N) = 8.2e-5, 1/sqrt(N) = 1.6e-3.
  EXPECT_NEAR(static_cast<double>(beyond_196) / kN, 0.05, 1.5e-3);
  EXPECT_NEAR(static_cast<double>(beyond_3) / kN, 0.0027, 4e-4);
  EXPECT_NEAR(sum_product / kN, 0.0, 7e-3);
}

}  // namespace
}  // namespace hsc::device
