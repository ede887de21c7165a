#include "hsc/ui/frame_pacer.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

#include "hsc/tests/support/allocation_counter.hpp"

namespace hsc::ui {
namespace {

constexpr std::int64_t kPeriod = 16'666'667;  // 60 fps

TEST(NextFrameSlot, OnTimeFrameKeepsItsSlot) {
  const FrameSlot s = NextFrameSlot(1'000'000'000, 990'000'000, kPeriod);
  EXPECT_EQ(s.wake_ns, 1'000'000'000);
  EXPECT_EQ(s.missed, 0);
  EXPECT_EQ(s.next_deadline_ns, 1'000'000'000 + kPeriod);
}

TEST(NextFrameSlot, LateFrameCountsEverySlotThatPassed) {
  // 2.5 periods late: the due slot and the next two have started; the frame takes the third.
  const std::int64_t deadline = 1'000'000'000;
  const FrameSlot s = NextFrameSlot(deadline, deadline + 5 * kPeriod / 2, kPeriod);
  EXPECT_EQ(s.missed, 3);
  EXPECT_EQ(s.wake_ns, deadline + 3 * kPeriod);
  EXPECT_GT(s.wake_ns, deadline + 5 * kPeriod / 2);
  // Just late: one slot lost.
  EXPECT_EQ(NextFrameSlot(deadline, deadline + 1, kPeriod).missed, 1);
}

TEST(FramePacer, CountsFramesAndDropsWithoutAllocating) {
  FramePacer pacer(240.0);
  std::int64_t missed = 0;
  {
    hsc::test::ScopedAllocationCounter counter;
    for (int i = 0; i < 5; ++i) missed += pacer.WaitForNextFrame();
    EXPECT_EQ(counter.allocations(), 0u);
  }
  EXPECT_EQ(pacer.stats().frames, 5);
  EXPECT_EQ(pacer.stats().dropped, missed);
  EXPECT_GE(pacer.stats().max_late_s, 0.0);
}

TEST(FramePacer, RejectsRatesOutsideTheRange) {
  EXPECT_THROW(FramePacer(0.0), std::invalid_argument);
  EXPECT_THROW(FramePacer(5000.0), std::invalid_argument);
}

}  // namespace
}  // namespace hsc::ui
