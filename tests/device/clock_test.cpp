#include "hsc/device/clock.hpp"

#include <gtest/gtest.h>

namespace hsc::device {
namespace {

TEST(SimulatedClock, SleepJumpsToTheDeadlineAndNeverBack) {
  SimulatedClock clock(1000);
  clock.SleepUntilNs(5000);
  EXPECT_EQ(clock.NowNs(), 5000);
  clock.SleepUntilNs(2000);  // a past deadline returns at once
  EXPECT_EQ(clock.NowNs(), 5000);
  clock.AdvanceNs(250);
  EXPECT_EQ(clock.NowNs(), 5250);
}

TEST(SteadyClock, AbsoluteSleepReturnsAtOrAfterItsDeadline) {
  SteadyClock clock;
  const std::int64_t start = clock.NowNs();
  for (int i = 1; i <= 5; ++i) {
    const std::int64_t deadline = start + i * 200'000;
    clock.SleepUntilNs(deadline);
    EXPECT_GE(clock.NowNs(), deadline);
  }
}

TEST(SecondsToNs, RoundsToTheNearestNanosecond) {
  EXPECT_EQ(SecondsToNs(0.001), 1'000'000);
  EXPECT_EQ(SecondsToNs(1.0 / 3.0), 333'333'333);
  EXPECT_EQ(SecondsToNs(2.0), 2'000'000'000);
  EXPECT_EQ(SecondsToNs(-0.5), -500'000'000);
}

}  // namespace
}  // namespace hsc::device
