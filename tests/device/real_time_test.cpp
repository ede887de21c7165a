#include "hsc/device/real_time.hpp"

#include <gtest/gtest.h>
#include <sys/mman.h>

#include <thread>

namespace hsc::device {
namespace {

TEST(RealTimeSetup, ReportsWhatWasGrantedWithAReasonForEachRefusal) {
  RealTimeGrant grant;
  // On its own thread, so a granted SCHED_FIFO ends with it.
  std::thread thread([&] { grant = TryRealTimeSetup(10); });
  thread.join();
  munlockall();
  EXPECT_EQ(grant.mlockall_granted, grant.mlockall_error.empty());
  EXPECT_EQ(grant.sched_fifo_granted, grant.sched_fifo_error.empty());
  EXPECT_EQ(grant.sched_priority, grant.sched_fifo_granted ? 10 : 0);
}

}  // namespace
}  // namespace hsc::device
