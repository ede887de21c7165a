#include "hsc/device/device_link.hpp"

namespace hsc::device {

const char* Describe(LinkResult result) {
  switch (result) {
    case LinkResult::kOk:
      return "ok";
    case LinkResult::kTimeout:
      return "timeout";
    case LinkResult::kRefused:
      return "refused";
    case LinkResult::kIgnored:
      return "ignored";
    case LinkResult::kDeviceLost:
      return "device lost";
    case LinkResult::kNotConnected:
      return "not connected";
    case LinkResult::kWrongMode:
      return "wrong clock mode";
  }
  return "unknown link result";
}

}  // namespace hsc::device
