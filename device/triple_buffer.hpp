#pragma once

// One writer publishes the latest value, one reader takes the latest value; neither blocks
// and the reader never sees a half-written value (the loop's DeviceStatus and the displayed
// TaskState cross threads this way).

#include <array>
#include <atomic>
#include <cstdint>

namespace hsc::device {

template <typename T>
class TripleBuffer {
 public:
  /// Writer side. Real-time safe.
  void Publish(const T& value) {
    buffers_[write_] = value;
    const std::uint8_t previous =
        middle_.exchange(static_cast<std::uint8_t>(write_ | kFresh), std::memory_order_acq_rel);
    write_ = previous & kIndex;
  }

  /// Reader side: the latest published value into *value; false if nothing new since the
  /// previous read (then *value is left as it was). Real-time safe.
  bool Read(T* value) {
    if ((middle_.load(std::memory_order_acquire) & kFresh) != 0) {
      read_ = middle_.exchange(read_, std::memory_order_acq_rel) & kIndex;
      *value = buffers_[read_];
      return true;
    }
    return false;
  }

 private:
  static constexpr std::uint8_t kIndex = 0x3;
  static constexpr std::uint8_t kFresh = 0x4;
  std::array<T, 3> buffers_{};
  std::uint8_t write_ = 0;
  std::uint8_t read_ = 1;
  std::atomic<std::uint8_t> middle_{2};
};

}  // namespace hsc::device
