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
  std::atomic<bool> reader_done{false};
  // The writer keeps b = −a and c = 2a; a torn read would break one of the relations. It
  // publishes until the reader has checked enough values (bounded either way).
  std::thread writer([&] {
    for (std::int64_t i = 1; i <= 200000000 && !reader_done.load(); ++i) {
      slot.Publish({i, -i, 2.0 * static_cast<double>(i)});
    }
  });
  std::int64_t reads = 0;
  std::int64_t last = 0;
  for (std::int64_t attempt = 0; attempt < 100000000 && reads < 20000; ++attempt) {
    Pair out;
    if (!slot.Read(&out)) continue;
    ++reads;
    ASSERT_EQ(out.b, -out.a);
    ASSERT_EQ(out.c, 2.0 * static_cast<double>(out.a));
    ASSERT_GE(out.a, last) << "values arrive in publication order";
    last = out.a;
  }
  reader_done = true;
  writer.join();
  EXPECT_EQ(reads, 20000);
}

}  // namespace
}  // namespace hsc::app
