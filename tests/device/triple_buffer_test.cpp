#include "hsc/device/triple_buffer.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <thread>

namespace hsc::device {
namespace {

struct Pair {
  std::uint64_t a = 0;
  std::uint64_t b = 0;
};

TEST(TripleBuffer, ReaderGetsTheLatestValueOnce) {
  TripleBuffer<int> buffer;
  int value = -1;
  EXPECT_FALSE(buffer.Read(&value));
  buffer.Publish(1);
  buffer.Publish(2);
  ASSERT_TRUE(buffer.Read(&value));
  EXPECT_EQ(value, 2);
  EXPECT_FALSE(buffer.Read(&value));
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
    if (buffer.Read(&value)) {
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

}  // namespace
}  // namespace hsc::device
