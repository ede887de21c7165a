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
  Rng drawn(11);
  Rng skipped(11);
  for (int i = 0; i < 1000; ++i) {
    (void)drawn.Normal();
    skipped.SkipNormal();
    ASSERT_EQ(drawn.Normal(), skipped.Normal()) << "after " << i + 1 << " skips";
  }
}

}  // namespace
}  // namespace hsc::device
