#include "hsc/device/dds/latency_stats.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace hsc::device {
namespace {

TEST(LatencySummary, NearestRankPercentilesOfTheSamples) {
  std::vector<double> samples;
  for (int i = 1000; i >= 1; --i) samples.push_back(i);
  const LatencySummary s = Summarize(samples);
  EXPECT_EQ(s.count, 1000u);
  EXPECT_DOUBLE_EQ(s.p50_us, 501.0);
  EXPECT_DOUBLE_EQ(s.p99_us, 990.0);
  EXPECT_DOUBLE_EQ(s.p999_us, 999.0);
  EXPECT_DOUBLE_EQ(s.max_us, 1000.0);
  std::vector<double> none;
  EXPECT_EQ(Summarize(none).count, 0u);
}

}  // namespace
}  // namespace hsc::device
