#include "hsc/base/spsc_ring.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <thread>

#include "hsc/tests/support/allocation_counter.hpp"

namespace hsc::base {
namespace {

TEST(SpscRing, RefusesWhenFullAndReportsEmpty) {
  SpscRing<int> ring(4);
  int value = 0;
  EXPECT_FALSE(ring.TryPop(&value));
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(ring.TryPush(i));
  EXPECT_FALSE(ring.TryPush(99));
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(ring.TryPop(&value));
    EXPECT_EQ(value, i);
  }
  EXPECT_FALSE(ring.TryPop(&value));
}

TEST(SpscRing, KeepsOrderAndRefusesWhenFull) {
  SpscRing<int> ring(3);
  EXPECT_EQ(ring.capacity(), 3u);
  EXPECT_TRUE(ring.TryPush(1));
  EXPECT_TRUE(ring.TryPush(2));
  EXPECT_TRUE(ring.TryPush(3));
  EXPECT_FALSE(ring.TryPush(4));
  int value = 0;
  ASSERT_TRUE(ring.TryPop(&value));
  EXPECT_EQ(value, 1);
  EXPECT_TRUE(ring.TryPush(5));
  for (int expected : {2, 3, 5}) {
    ASSERT_TRUE(ring.TryPop(&value));
    EXPECT_EQ(value, expected);
  }
  EXPECT_FALSE(ring.TryPop(&value));
}

TEST(SpscRing, FreeCountsTheItemsAPushWouldTakeAcrossTheWrap) {
  SpscRing<int> ring(3);
  int value = 0;
  for (int round = 0; round < 5; ++round) {  // the indices wrap around the ring
    EXPECT_EQ(ring.Free(), 3u);
    EXPECT_TRUE(ring.TryPush(round));
    EXPECT_EQ(ring.Free(), 2u);
    EXPECT_TRUE(ring.TryPush(round));
    EXPECT_TRUE(ring.TryPush(round));
    EXPECT_EQ(ring.Free(), 0u);
    EXPECT_FALSE(ring.TryPush(round));
    ASSERT_TRUE(ring.TryPop(&value));
    EXPECT_EQ(ring.Free(), 1u);
    ASSERT_TRUE(ring.TryPop(&value));
    ASSERT_TRUE(ring.TryPop(&value));
  }
}

TEST(SpscRing, PushAndPopAllocateNothing) {
  SpscRing<double> ring(16);
  double out = 0;
  hsc::test::ScopedAllocationCounter counter;
  for (int i = 0; i < 1000; ++i) {
    ring.TryPush(i);
    ring.TryPop(&out);
  }
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_EQ(out, 999.0);
}

TEST(SpscRing, TwoThreadsSeeEveryValueOnceInOrder) {
  SpscRing<std::uint64_t> ring(64);
  constexpr std::uint64_t kCount = 200000;
  std::thread producer([&] {
    for (std::uint64_t i = 1; i <= kCount;) {
      if (ring.TryPush(i)) ++i;
    }
  });
  std::uint64_t expected = 1;
  std::uint64_t value = 0;
  while (expected <= kCount) {
    if (ring.TryPop(&value)) {
      ASSERT_EQ(value, expected);
      ++expected;
    }
  }
  producer.join();
  EXPECT_FALSE(ring.TryPop(&value));
}

TEST(SpscRing, TwoThreadsSeeEveryItemOnceInOrderWhileThePushesAreRefused) {
  constexpr std::uint64_t kItems = 1'000'000;
  SpscRing<std::uint64_t> ring(64);
  std::uint64_t refused = 0;
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kItems;) {
      if (ring.TryPush(i)) {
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
    if (ring.TryPop(&value)) {
      in_order = in_order && value == expected;
      ++expected;
    }
  }
  producer.join();
  EXPECT_TRUE(in_order);
  EXPECT_EQ(expected, kItems);
  EXPECT_FALSE(ring.TryPop(&value));
}

}  // namespace
}  // namespace hsc::base
