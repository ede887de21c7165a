#include "hsc/app/session/latest_value.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <thread>

namespace hsc::app {
namespace {

struct Pair {
  std::int64_t a = 0;
  std::int64_t b = 0;
  double c = 0.0;
};

TEST(LatestValue, ReadsNothingBeforeTheFirstPublish) {
  LatestValue<Pair> slot;
  Pair out;
  EXPECT_FALSE(slot.Read(&out));
}

TEST(LatestValue, ReadsTheNewestPublishedValue) {
  LatestValue<Pair> slot;
  slot.Publish({1, 2, 3.0});
  slot.Publish({4, 5, 6.5});
  Pair out;
  ASSERT_TRUE(slot.Read(&out));
  EXPECT_EQ(out.a, 4);
  EXPECT_EQ(out.b, 5);
  EXPECT_EQ(out.c, 6.5);
}

TEST(LatestValue, AReaderNeverSeesATornValueWhileTheWriterPublishes) {
  LatestValue<Pair> slot;
  std::atomic<bool> stop{false};
  // The writer keeps b = −a and c = 2a; a torn read would break one of the relations.
  std::thread writer([&] {
    for (std::int64_t i = 1; i <= 200000; ++i) {
      slot.Publish({i, -i, 2.0 * static_cast<double>(i)});
    }
    stop = true;
  });
  std::int64_t reads = 0;
  std::int64_t last = 0;
  while (!stop.load() && reads < 10000000) {
    Pair out;
    if (!slot.Read(&out)) continue;
    ++reads;
    ASSERT_EQ(out.b, -out.a);
    ASSERT_EQ(out.c, 2.0 * static_cast<double>(out.a));
    ASSERT_GE(out.a, last) << "values arrive in publication order";
    last = out.a;
  }
  writer.join();
  EXPECT_GT(reads, 0);
}

}  // namespace
}  // namespace hsc::app
