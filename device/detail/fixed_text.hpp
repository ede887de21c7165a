#pragma once

// Text into the device's fixed-size message fields, truncated to fit and always terminated:
// what the loop's files (device_loop*.cpp) use to fill reasons without allocating. Internal to
// the device.

#include <array>
#include <cstddef>
#include <cstdio>

namespace hsc::device::detail {

template <std::size_t N>
void CopyText(std::array<char, N>* out, const char* text) {
  std::snprintf(out->data(), N, "%s", text);
}

}  // namespace hsc::device::detail
