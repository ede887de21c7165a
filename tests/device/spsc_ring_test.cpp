#include "hsc/device/spsc_ring.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <thread>

namespace hsc::device {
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

}  // namespace
}  // namespace hsc::device
