#include "hsc/device/real_time.hpp"

#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <thread>
#include <utility>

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

// The policy of the calling thread, read back from the kernel.
std::pair<int, int> PolicyOfThisThread() {
  int policy = 0;
  sched_param param{};
  pthread_getschedparam(pthread_self(), &policy, &param);
  return {policy, param.sched_priority};
}

TEST(RealTimeSetup, SchedFifoForOneThreadIsWhatTheKernelReports) {
  RealTimeGrant grant;
  std::pair<int, int> seen;
  std::thread thread([&] {
    grant = TrySchedFifo(12);
    seen = PolicyOfThisThread();
  });
  thread.join();
  EXPECT_FALSE(grant.mlockall_granted) << "only the scheduling";
  EXPECT_EQ(grant.sched_fifo_granted, grant.sched_fifo_error.empty());
  if (grant.sched_fifo_granted) {
    EXPECT_EQ(seen, std::make_pair(SCHED_FIFO, 12));
  } else {
    EXPECT_EQ(seen.first, SCHED_OTHER);
  }
}

// Threads made inside the scope inherit SCHED_FIFO; the creating thread gets its own policy
// back at the end of the scope.
TEST(RealTimeSetup, AScopedSchedFifoIsInheritedByThreadsMadeInItAndThenUndone) {
  std::pair<int, int> inside_child;
  std::pair<int, int> after;
  bool granted = false;
  std::thread thread([&] {
    {
      const ScopedSchedFifo scope(14);
      granted = scope.granted();
      std::thread child([&] { inside_child = PolicyOfThisThread(); });
      child.join();
    }
    after = PolicyOfThisThread();
  });
  thread.join();
  EXPECT_EQ(after.first, SCHED_OTHER);
  if (granted) {
    EXPECT_EQ(inside_child, std::make_pair(SCHED_FIFO, 14));
  } else {
    EXPECT_EQ(inside_child.first, SCHED_OTHER);
  }
}

}  // namespace
}  // namespace hsc::device
