#include "hsc/device/real_time.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>

namespace hsc::device {

namespace {

constexpr std::size_t kStackPrefaultBytes = 128 * 1024;

// Touches the stack so its pages are resident (and, after mlockall, locked) before the loop
// needs them.
void PrefaultStack() {
  unsigned char stack[kStackPrefaultBytes];
  for (std::size_t i = 0; i < kStackPrefaultBytes; i += 512) {
    *static_cast<volatile unsigned char*>(&stack[i]) = 0;
  }
}

}  // namespace

RealTimeGrant TryRealTimeSetup(int priority) {
  RealTimeGrant grant;
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
    grant.mlockall_granted = true;
  } else {
    grant.mlockall_error = std::strerror(errno);
  }
  PrefaultStack();
  const RealTimeGrant scheduling = TrySchedFifo(priority);
  grant.sched_fifo_granted = scheduling.sched_fifo_granted;
  grant.sched_priority = scheduling.sched_priority;
  grant.sched_fifo_error = scheduling.sched_fifo_error;
  return grant;
}

RealTimeGrant TrySchedFifo(int priority) {
  RealTimeGrant grant;
  sched_param param{};
  param.sched_priority = priority;
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
  if (rc == 0) {
    grant.sched_fifo_granted = true;
    grant.sched_priority = priority;
  } else {
    grant.sched_fifo_error = std::strerror(rc);
  }
  return grant;
}

ScopedSchedFifo::ScopedSchedFifo(int priority) {
  sched_param old{};
  if (pthread_getschedparam(pthread_self(), &old_policy_, &old) != 0) return;
  old_priority_ = old.sched_priority;
  granted_ = TrySchedFifo(priority).sched_fifo_granted;
}

ScopedSchedFifo::~ScopedSchedFifo() {
  if (!granted_) return;
  sched_param old{};
  old.sched_priority = old_priority_;
  pthread_setschedparam(pthread_self(), old_policy_, &old);
}

}  // namespace hsc::device
