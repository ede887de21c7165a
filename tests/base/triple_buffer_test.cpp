#include "hsc/base/triple_buffer.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <thread>

namespace hsc::base {
namespace {

struct Pair {
  std::uint64_t a = 0;
  std::uint64_t b = 0;
};

struct Triple {
  std::int64_t a = 0;
  std::int64_t b = 0;
  double c = 0.0;
};

TEST(TripleBuffer, ReaderGetsTheLatestValueOnce) {
  TripleBuffer<int> buffer;
  int value = -1;
  EXPECT_FALSE(buffer.TryReadNew(&value));
  buffer.Publish(1);
  buffer.Publish(2);
  ASSERT_TRUE(buffer.TryReadNew(&value));
  EXPECT_EQ(value, 2);
  EXPECT_FALSE(buffer.TryReadNew(&value));
  EXPECT_EQ(value, 2);
}

TEST(TripleBuffer, ConcurrentReaderNeverSeesATornOrOlderValue) {
  TripleBuffer<Pair> buffer;
  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (std::uint64_t i = 1; i <= 200000; ++i) buffer.Publish(Pair{i, i});
    done = true;
  });
  Pair value;
  std::uint64_t last = 0;
  int reads = 0;
  for (;;) {
    const bool finished = done.load();
    if (buffer.TryReadNew(&value)) {
      ASSERT_EQ(value.a, value.b);
      ASSERT_GT(value.a, last);
      last = value.a;
      ++reads;
    } else if (finished) {
      break;
    }
  }
  writer.join();
  EXPECT_EQ(last, 200000u);
  EXPECT_GT(reads, 0);
}

TEST(TripleBuffer, ReadsNothingBeforeTheFirstPublish) {
  TripleBuffer<Triple> slot;
  Triple out{7, 8, 9.0};
  EXPECT_FALSE(slot.ReadNewest(&out));
  EXPECT_EQ(out.a, 7) << "left as it was";
}

TEST(TripleBuffer, ReadsTheNewestPublishedValue) {
  TripleBuffer<Triple> slot;
  slot.Publish({1, 2, 3.0});
  slot.Publish({4, 5, 6.5});
  Triple out;
  ASSERT_TRUE(slot.ReadNewest(&out));
  EXPECT_EQ(out.a, 4);
  EXPECT_EQ(out.b, 5);
  EXPECT_EQ(out.c, 6.5);
}

TEST(TripleBuffer, ReadNewestKeepsGivingTheNewestValueWhenNothingNewCame) {
  TripleBuffer<Triple> slot;
  slot.Publish({4, 5, 6.5});
  Triple out;
  ASSERT_TRUE(slot.TryReadNew(&out));
  Triple again;
  ASSERT_TRUE(slot.ReadNewest(&again));
  EXPECT_EQ(again.a, 4);
  ASSERT_TRUE(slot.ReadNewest(&again));
  EXPECT_EQ(again.a, 4);
  EXPECT_FALSE(slot.TryReadNew(&out)) << "nothing new since";
  slot.Publish({10, 11, 12.0});
  ASSERT_TRUE(slot.ReadNewest(&again));
  EXPECT_EQ(again.a, 10);
}

TEST(TripleBuffer, AReaderNeverSeesATornValueWhileTheWriterPublishes) {
  TripleBuffer<Triple> slot;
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
    Triple out;
    if (!slot.ReadNewest(&out)) continue;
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
}  // namespace hsc::base
