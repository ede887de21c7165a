#include "hsc/device/watchdog.hpp"

#include <gtest/gtest.h>

namespace hsc::device {
namespace {

TEST(Watchdog, ExpiresExactlyAtTheLeaseAfterTheLastFeed) {
  Watchdog watchdog(100);
  watchdog.Feed(1000);
  EXPECT_FALSE(watchdog.Expired(1099));
  EXPECT_TRUE(watchdog.Expired(1100));
  watchdog.Feed(1050);
  EXPECT_FALSE(watchdog.Expired(1100));
  EXPECT_TRUE(watchdog.Expired(1150));
}

}  // namespace
}  // namespace hsc::device
