#pragma once

// A newest-value slot: one writer publishes the newest value, one reader takes it; neither
// blocks, locks or allocates, and the reader never sees a half-written value (ARCHITECTURE §2).
// The device loop's status and task state, the links' status and health, the runner's
// snapshot for the display and the storage problems cross threads this way.

#include <array>
#include <atomic>
#include <cstdint>

namespace hsc::base {

/// Three buffers: the writer's, the reader's and one in the middle that they swap with
/// atomically. T is copied by assignment; one writer thread and one reader thread.
template <typename T>
class TripleBuffer {
 public:
  /// Writer side. Real-time safe (no allocation, lock or wait) when T's assignment is.
  void Publish(const T& value) {
    buffers_[write_] = value;
    const std::uint8_t previous =
        middle_.exchange(static_cast<std::uint8_t>(write_ | kFresh), std::memory_order_acq_rel);
    write_ = previous & kIndex;
  }

  /// Reader side: the value published since the previous read into *value; false if nothing
  /// new was published (then *value is left as it was). Real-time safe.
  bool TryReadNew(T* value) {
    if (!TakeFresh()) return false;
    *value = buffers_[read_];
    return true;
  }

  /// Reader side: the newest published value into *value, new or not; false (and *value left
  /// as it was) until the first Publish. Real-time safe.
  bool ReadNewest(T* value) {
    TakeFresh();
    if (!has_value_) return false;
    *value = buffers_[read_];
    return true;
  }

 private:
  // Swaps the middle buffer in when the writer left a fresh one there.
  bool TakeFresh() {
    if ((middle_.load(std::memory_order_acquire) & kFresh) == 0) return false;
    read_ = middle_.exchange(read_, std::memory_order_acq_rel) & kIndex;
    has_value_ = true;
    return true;
  }

  static constexpr std::uint8_t kIndex = 0x3;
  static constexpr std::uint8_t kFresh = 0x4;
  std::array<T, 3> buffers_{};
  std::uint8_t write_ = 0;  // writer's buffer
  std::uint8_t read_ = 1;   // reader's buffer
  bool has_value_ = false;  // reader's: a value has been taken
  std::atomic<std::uint8_t> middle_{2};
};

}  // namespace hsc::base
