#pragma once

// A bounded single-producer single-consumer ring: how the host's threads hand commands to the
// loop thread and how the loop hands samples back, without locks or allocation after
// construction (ARCHITECTURE §2: real-time paths never allocate or lock).

#include <atomic>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <vector>

namespace hsc::device {

template <typename T>
class SpscRing {
 public:
  /// capacity: a power of two ≥ 2 (programmer error otherwise). Allocates once, here.
  explicit SpscRing(std::size_t capacity) : slots_(capacity), mask_(capacity - 1) {
    if (capacity < 2 || (capacity & (capacity - 1)) != 0) {
      std::fprintf(stderr, "SpscRing: capacity %zu is not a power of two >= 2\n", capacity);
      std::abort();
    }
  }
  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;

  /// Producer side. False (and nothing stored) when full. Real-time safe.
  bool TryPush(const T& value) {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_acquire) > mask_) return false;
    slots_[head & mask_] = value;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  /// Consumer side. False when empty. Real-time safe.
  bool TryPop(T* value) {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return false;
    *value = slots_[tail & mask_];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  std::size_t capacity() const { return mask_ + 1; }

 private:
  std::vector<T> slots_;
  std::size_t mask_;
  alignas(64) std::atomic<std::size_t> head_{0};
  alignas(64) std::atomic<std::size_t> tail_{0};
};

}  // namespace hsc::device
