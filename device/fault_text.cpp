#include "hsc/device/fault_text.hpp"

#include <array>
#include <cstdio>
#include <cstring>

#include "hsc/device/messages.hpp"

namespace hsc::device {

const char* FaultName(std::uint32_t bit) {
  switch (bit) {
    case kFaultWatchdog:
      return "watchdog: no valid command within the lease (latched)";
    case kFaultEStop:
      return "emergency stop (latched)";
    case kFaultWorkspace:
      return "handle held at a workspace limit (momentary)";
    case kFaultVelocity:
      return "velocity limited to the speed limit (momentary)";
    case kFaultForceClamp:
      return "handle force clamped to the force limit (momentary)";
    case kFaultSensor:
      return "invalid force sample ignored: NaN, Inf or beyond the sensor range (momentary)";
    case kFaultOverrun:
      return "loop period overran (momentary)";
    case kFaultLockstepDeadline:
      return "lockstep: no step request within the wall-clock lease (latched)";
    case kFaultShutdown:
      return "device process stopping: safe hold (latched)";
    default:
      return "unknown fault bit";
  }
}

std::string DescribeFaults(std::uint32_t bits) {
  std::string text;
  for (int i = 0; i < 32; ++i) {
    const std::uint32_t bit = 1u << i;
    if ((bits & bit) == 0) continue;
    if (!text.empty()) text += "; ";
    const char* name = FaultName(bit);
    if (std::strcmp(name, FaultName(0)) == 0) {
      std::array<char, 32> hex{};
      std::snprintf(hex.data(), hex.size(), "%s 0x%x", name, bit);
      text += hex.data();
    } else {
      text += name;
    }
  }
  return text;
}

}  // namespace hsc::device
