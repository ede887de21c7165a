#pragma once

// Real-time setup of the loop thread: mlockall and SCHED_FIFO are attempted, and what the
// system granted is returned as data (an unprivileged process usually gets neither; the loop
// still runs, and the figures say so).

#include <string>

namespace hsc::device {

struct RealTimeGrant {
  bool mlockall_granted = false;
  bool sched_fifo_granted = false;
  int sched_priority = 0;        ///< The SCHED_FIFO priority in force (0 when not granted).
  std::string mlockall_error;    ///< strerror when mlockall failed.
  std::string sched_fifo_error;  ///< strerror when SCHED_FIFO was refused.
};

/// Locks current and future pages (MCL_CURRENT | MCL_FUTURE), pre-faults 128 KiB of the
/// calling thread's stack and asks SCHED_FIFO at `priority` for the calling thread. Never
/// throws for refusals. Call on the loop thread before it starts ticking.
RealTimeGrant TryRealTimeSetup(int priority = 80);

}  // namespace hsc::device
