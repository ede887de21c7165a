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

/// SCHED_FIFO at `priority` for the calling thread only (no mlockall): for the threads on a
/// real-time path outside the device loop (the station's filter thread, the link's sender).
/// Never throws for a refusal; the grant says what happened.
RealTimeGrant TrySchedFifo(int priority);

/// For its lifetime, the calling thread runs SCHED_FIFO at `priority` when the system allows
/// it, so that the threads it creates meanwhile inherit the policy (Fast DDS's receive and event
/// threads, made when a participant is created); the thread's own policy is put back after.
class ScopedSchedFifo {
 public:
  explicit ScopedSchedFifo(int priority);
  ~ScopedSchedFifo();
  ScopedSchedFifo(const ScopedSchedFifo&) = delete;
  ScopedSchedFifo& operator=(const ScopedSchedFifo&) = delete;
  bool granted() const { return granted_; }

 private:
  int old_policy_ = 0;
  int old_priority_ = 0;
  bool granted_ = false;
};

/// The priorities of the real-time path, highest first: the device loop (TryRealTimeSetup's
/// default, 80), the device process's DDS threads, the station's filter thread, the link's
/// sender and receive threads. Everything else of both processes stays SCHED_OTHER.
inline constexpr int kDeviceDdsPriority = 70;
inline constexpr int kFilterThreadPriority = 60;
inline constexpr int kLinkSenderPriority = 59;
inline constexpr int kLinkDdsPriority = 58;

}  // namespace hsc::device
