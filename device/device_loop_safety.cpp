#include <cstdio>

#include "hsc/device/detail/fixed_text.hpp"
#include "hsc/device/device_loop.hpp"

// The loop's faults (ARCHITECTURE §4): a fault latches safe hold with its reason until a reset;
// the command lease (device time) and, in lockstep, the wall-clock lease.

namespace hsc::device {

using detail::CopyText;

void DeviceLoop::Latch(std::uint32_t fault, const char* reason) {
  latched_faults_ |= fault;
  CopyText(&fault_reason_, reason);
  mode_ = DeviceMode::kSafeHold;
}

void DeviceLoop::CheckLeases() {
  if (mode_ != DeviceMode::kEnabled) return;
  char why[160];
  if (device_lease_.Expired(clock_.NowNs())) {
    std::snprintf(why, sizeof why, "watchdog: no valid command for %.0f ms of device time",
                  static_cast<double>(device_lease_.lease_ns()) * 1e-6);
    Latch(kFaultWatchdog, why);
  } else if (config_.clock_mode == ClockMode::kLockstep &&
             wall_lease_.Expired(wall_clock_.NowNs())) {
    std::snprintf(why, sizeof why, "lockstep: no step request for %.0f ms of wall-clock time",
                  static_cast<double>(wall_lease_.lease_ns()) * 1e-6);
    Latch(kFaultLockstepDeadline, why);
  }
}

}  // namespace hsc::device
