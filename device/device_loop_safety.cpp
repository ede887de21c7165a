#include <cstdio>

#include "hsc/device/detail/fixed_text.hpp"
#include "hsc/device/device_loop.hpp"

// The loop's faults (ARCHITECTURE §4): a fault latches safe hold with its reason until a reset;
// the command lease (device time, bounded by the loop's clock in real time) and, in lockstep, the
// wall-clock lease.

namespace hsc::device {

using detail::CopyText;

void DeviceLoop::Latch(std::uint32_t fault, const char* reason) {
  latched_faults_ |= fault;
  CopyText(&fault_reason_, reason);
  mode_ = DeviceMode::kSafeHold;
}

void DeviceLoop::FeedLeases() {
  device_lease_.Feed(DeviceTimeNs());
  stall_bound_lease_.Feed(clock_.NowNs());
  wall_lease_.Feed(wall_clock_.NowNs());
}

// The watchdog's lease runs on device time, the ticks the loop ran. When the loop itself did not
// run (its host stalled: a frozen virtual machine, a higher-priority task) it resynchronises and
// the stall does not count: the loop cannot tell a silent station from commands still waiting
// in its own host's queues, which its host's threads deliver once they run again. Without a
// stall the device time is the wall clock's. In real time the loop's own clock bounds this at
// kStallBoundLeases leases, so a loop that keeps falling behind still holds the arm.
// The lockstep wall-clock lease catches an app that stopped asking for steps, so it is checked
// between requests (Service, a refused request) and not by the ticks of a step just requested:
// a request has just fed it, and a step whose own ticks outlast it is this host's stall, which the
// device lease above does not count either.
void DeviceLoop::CheckLeases(LeaseCheck which) {
  if (mode_ != DeviceMode::kEnabled) return;
  char why[160];
  if (device_lease_.Expired(DeviceTimeNs())) {
    std::snprintf(why, sizeof why, "watchdog: no valid command for %.0f ms of device time",
                  static_cast<double>(device_lease_.lease_ns()) * 1e-6);
    Latch(kFaultWatchdog, why);
  } else if (config_.clock_mode == ClockMode::kRealTime &&
             stall_bound_lease_.Expired(clock_.NowNs())) {
    std::snprintf(why, sizeof why,
                  "watchdog: no valid command for %.0f ms of the loop's clock (the loop fell "
                  "behind)",
                  static_cast<double>(stall_bound_lease_.lease_ns()) * 1e-6);
    Latch(kFaultWatchdog, why);
  } else if (config_.clock_mode == ClockMode::kLockstep && which == LeaseCheck::kAll &&
             wall_lease_.Expired(wall_clock_.NowNs())) {
    std::snprintf(why, sizeof why, "lockstep: no step request for %.0f ms of wall-clock time",
                  static_cast<double>(wall_lease_.lease_ns()) * 1e-6);
    Latch(kFaultLockstepDeadline, why);
  }
}

}  // namespace hsc::device
