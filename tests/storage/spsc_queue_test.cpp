#include "hsc/storage/spsc_queue.hpp"

#include <gtest/gtest.h>

#include <thread>

#include "hsc/tests/support/allocation_counter.hpp"

namespace hsc::storage {
namespace {

TEST(SpscQueue, KeepsOrderAndRefusesWhenFull) {
  SpscQueue<int> queue(3);
  EXPECT_EQ(queue.capacity(), 3u);
  EXPECT_TRUE(queue.TryPush(1));
  EXPECT_TRUE(queue.TryPush(2));
  EXPECT_TRUE(queue.TryPush(3));
  EXPECT_FALSE(queue.TryPush(4));
  int value = 0;
  ASSERT_TRUE(queue.TryPop(value));
  EXPECT_EQ(value, 1);
  EXPECT_TRUE(queue.TryPush(5));
  for (int expected : {2, 3, 5}) {
    ASSERT_TRUE(queue.TryPop(value));
    EXPECT_EQ(value, expected);
  }
  EXPECT_FALSE(queue.TryPop(value));
}

TEST(SpscQueue, FreeCountsTheItemsAPushWouldTakeAcrossTheWrap) {
  SpscQueue<int> queue(3);
  int value = 0;
  for (int round = 0; round < 5; ++round) {  // the indices wrap around the ring
    EXPECT_EQ(queue.Free(), 3u);
    EXPECT_TRUE(queue.TryPush(round));
    EXPECT_EQ(queue.Free(), 2u);
    EXPECT_TRUE(queue.TryPush(round));
    EXPECT_TRUE(queue.TryPush(round));
    EXPECT_EQ(queue.Free(), 0u);
    EXPECT_FALSE(queue.TryPush(round));
    ASSERT_TRUE(queue.TryPop(value));
    EXPECT_EQ(queue.Free(), 1u);
    ASSERT_TRUE(queue.TryPop(value));
    ASSERT_TRUE(queue.TryPop(value));
  }
}

TEST(SpscQueue, PushAndPopAllocateNothing) {
  SpscQueue<double> queue(16);
  double out = 0;
  hsc::test::ScopedAllocationCounter counter;
  for (int i = 0; i < 1000; ++i) {
    queue.TryPush(i);
    queue.TryPop(out);
  }
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_EQ(out, 999.0);
}

TEST(SpscQueue, TwoThreadsSeeEveryItemOnceInOrder) {
  constexpr std::uint64_t kItems = 1'000'000;
  SpscQueue<std::uint64_t> queue(64);
  std::uint64_t refused = 0;
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kItems;) {
      if (queue.TryPush(i)) {
        ++i;
      } else {
        ++refused;
      }
    }
  });
  std::uint64_t expected = 0;
  std::uint64_t value = 0;
  bool in_order = true;
  while (expected < kItems) {
    if (queue.TryPop(value)) {
      in_order = in_order && value == expected;
      ++expected;
    }
  }
  producer.join();
  EXPECT_TRUE(in_order);
  EXPECT_EQ(expected, kItems);
  EXPECT_FALSE(queue.TryPop(value));
}

}  // namespace
}  // namespace hsc::storage
