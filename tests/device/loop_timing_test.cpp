#include "hsc/device/loop_timing.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace hsc::device {
namespace {

TEST(LoopTiming, RunsEachLoopForTheSameNumberOfTicks) {
  LoopTimingOptions options;
  options.seconds = 0.065;
  options.block_seconds = 0.03;
  options.unlock_after = true;
  const LoopTimingResult r = MeasureLoopTiming(options);
  // Blocks of 30, 30 and 5 ticks: each bare half and the device loop run 65 ticks.
  EXPECT_EQ(r.device.count(), 65u);
  EXPECT_EQ(r.bare_first.count(), 65u);
  EXPECT_EQ(r.bare_second.count(), 65u);
  EXPECT_EQ(r.bare.count(), 130u);
  EXPECT_EQ(r.status.latched_faults, 0u) << r.status.fault_reason.data();
}

TEST(LoopTiming, RatiosCompareTheP99s) {
  LoopTimingResult r(1e-3);
  for (int i = 0; i < 100; ++i) {
    r.device.Add(i < 98 ? 10e-6 : 300e-6);  // p99: 300 µs
    r.bare.Add(i < 98 ? 10e-6 : 200e-6);    // p99: 200 µs
    r.bare_first.Add(100e-6);
    r.bare_second.Add(i < 98 ? 20e-6 : 150e-6);
  }
  EXPECT_NEAR(DeviceToBareP99Ratio(r), 1.5, 0.02);
  EXPECT_NEAR(BareHalvesP99Ratio(r), 1.5, 0.03);
  // A p99 in the first bin counts as one bin, not as zero.
  LoopTimingResult quiet(1e-3);
  quiet.device.Add(4e-6);
  EXPECT_NEAR(DeviceToBareP99Ratio(quiet), 2.0, 0.01);
}

TEST(LoopTiming, RefusesANonPositiveDuration) {
  LoopTimingOptions options;
  options.seconds = 0.0;
  EXPECT_THROW(MeasureLoopTiming(options), std::invalid_argument);
  options.seconds = 1.0;
  options.block_seconds = -1.0;
  EXPECT_THROW(MeasureLoopTiming(options), std::invalid_argument);
}

}  // namespace
}  // namespace hsc::device
