#include "hsc/device/period_stats.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "hsc/device/rng.hpp"
#include "hsc/tests/support/allocation_counter.hpp"

namespace hsc::device {
namespace {

TEST(PeriodStats, QuantilesAgreeWithSortingWithinOneBin) {
  PeriodStats stats(1e-3);
  Rng rng(11);
  std::vector<double> errors;
  for (int i = 0; i < 20000; ++i) {
    const double e = 50e-6 * std::exp(rng.Normal());  // log-normal, like wake-up jitter
    errors.push_back(e);
    stats.Add(e);
  }
  std::sort(errors.begin(), errors.end());
  for (const double q : {0.5, 0.9, 0.99, 0.999}) {
    const auto rank = static_cast<std::size_t>(std::ceil(q * errors.size())) - 1;
    EXPECT_NEAR(stats.Quantile(q), errors[rank], PeriodStats::kBinWidthS) << q;
  }
  EXPECT_EQ(stats.max_s(), errors.back());
  EXPECT_EQ(stats.count(), errors.size());
}

TEST(PeriodStats, CountsOverrunsAndErrorsBeyondTheRange) {
  PeriodStats stats(1e-3);
  stats.Add(-1e-6);  // early counts as on time
  stats.Add(0.5e-3);
  stats.Add(1.5e-3);
  stats.Add(25e-3);  // beyond the histogram: still the exact maximum
  EXPECT_EQ(stats.overruns(), 2u);
  EXPECT_EQ(stats.max_s(), 25e-3);
  EXPECT_EQ(stats.Quantile(1.0), 25e-3);
  EXPECT_EQ(stats.Quantile(0.0), PeriodStats::kBinWidthS);
  stats.Clear();
  EXPECT_EQ(stats.count(), 0u);
  EXPECT_EQ(stats.Quantile(0.5), 0.0);
}

TEST(PeriodStats, AddingAndQueryingNeverAllocate) {
  PeriodStats stats(1e-3);
  hsc::test::ScopedAllocationCounter counter;
  for (int i = 0; i < 1000; ++i) stats.Add(i * 1e-6);
  volatile double q = stats.Quantile(0.99);
  (void)q;
  EXPECT_EQ(counter.allocations(), 0u);
}

}  // namespace
}  // namespace hsc::device
