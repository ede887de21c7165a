// Device health every period (ARCHITECTURE §4 and §8): a lapsed liveliness, a new
// incarnation, a latched safe hold, without a lock on the filter thread.

#include "hsc/app/session/session_runner.hpp"

#include <string>

#include "hsc/app/session/detail/session_runner_parts.hpp"

namespace hsc::app {

using detail::Clock;
using detail::Text;

void SessionRunner::ReportInputLost(const std::string& reason) {
  std::array<char, 160> text{};
  reason.copy(text.data(), text.size() - 1);
  input_lost_.Publish(text);
}

void SessionRunner::CheckDeviceHealth() {
  std::array<char, 160> input_lost{};
  if (input_lost_.TryReadNew(&input_lost)) {
    Fault("input device lost: " + Text(input_lost));
    return;
  }
  const device::LinkHealth health = link_.Health();
  if (!device_lost_ && !health.connected) {
    device_lost_ = true;
    lost_since_ = Clock::now();
    Fault("device lost: its liveliness lapsed (process stopped or unreachable)");
    return;
  }
  if (device_lost_ && health.connected && health.incarnation_id != 0) {
    device_lost_ = false;
    if (health.incarnation_id != incarnation_) {
      needs_setup_ = true;
      SetMessage("the device restarted (new incarnation) and is disabled: confirm to enable it");
    }
    return;
  }
  if (device_lost_) return;
  if (health.incarnation_id != 0 && health.incarnation_id != incarnation_) {
    needs_setup_ = true;
    Fault("the device restarted (new incarnation id); it is disabled until confirmed");
    return;
  }
  const device::DeviceStatus status = link_.Status();
  shown_.device_period_error_p99_s = status.period_error_p99_s;
  if (!faulted_device_ && status.mode == device::DeviceMode::kSafeHold) {
    faulted_device_ = true;
    const std::string reason = Text(status.fault_reason);
    Fault("device safe hold: " + (reason.empty() ? std::string("fault latched") : reason));
  }
}

}  // namespace hsc::app
