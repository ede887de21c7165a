#include "hsc/device/loop_timing.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace hsc::device {
namespace {

TEST(LoopTiming, RunsBothLoopsForTheirShareOfTheTime) {
  LoopTimingOptions options;
  options.seconds = 0.06;
  options.block_seconds = 0.03;
  options.unlock_after = true;
  const LoopTimingResult r = MeasureLoopTiming(options);
  // 60 ticks of the bare loop (whole blocks of 30); the device loop ticks by its own clock.
  EXPECT_EQ(r.bare.count(), 60u);
  EXPECT_GE(r.device.count(), 30u);
  EXPECT_LE(r.device.count(), 200u);
  EXPECT_EQ(r.status.latched_faults, 0u) << r.status.fault_reason.data();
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
