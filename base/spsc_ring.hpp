#pragma once

// A bounded single-producer single-consumer ring: how threads hand items to one another without
// locks or allocation after construction (ARCHITECTURE §2: real-time paths never allocate or
// lock). The device loop's commands and samples, the runner's operator requests and the
// storage writer's queues all use it.

#include <atomic>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <memory>

namespace hsc::base {

/// One thread calls TryPush (and Free), one other thread calls TryPop; neither ever waits, locks
/// or allocates after construction. A full ring makes TryPush return false (the caller counts
/// it); nothing is overwritten. T is default-constructed once per slot and copied by assignment
/// (real-time safe when that assignment is, as for plain data and fixed-size Eigen types).
template <typename T>
class SpscRing {
 public:
  /// `capacity` items (at least 1; programmer error otherwise). Allocates once, here.
  explicit SpscRing(std::size_t capacity)
      : size_(capacity + 1), items_(std::make_unique<T[]>(capacity + 1)) {
    if (capacity == 0) {
      std::fprintf(stderr, "SpscRing: capacity must be at least 1\n");
      std::abort();
    }
  }
  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;

  /// Producer side. False (and nothing stored) when full. Real-time safe: no allocation, lock
  /// or system call.
  bool TryPush(const T& item) noexcept {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    const std::size_t next = tail + 1 == size_ ? 0 : tail + 1;
    if (next == head_cache_) {
      head_cache_ = head_.load(std::memory_order_acquire);
      if (next == head_cache_) return false;
    }
    items_[tail] = item;
    tail_.store(next, std::memory_order_release);
    return true;
  }

  /// Consumer side: the oldest item into *item; false when empty (*item untouched). Real-time
  /// safe.
  bool TryPop(T* item) noexcept {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head == tail_cache_) {
      tail_cache_ = tail_.load(std::memory_order_acquire);
      if (head == tail_cache_) return false;
    }
    *item = items_[head];
    head_.store(head + 1 == size_ ? 0 : head + 1, std::memory_order_release);
    return true;
  }

  /// Items the ring can hold.
  std::size_t capacity() const { return size_ - 1; }

  /// Producer side: how many items TryPush would take now (at least; the consumer may free more
  /// meanwhile). Real-time safe.
  std::size_t Free() noexcept {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    head_cache_ = head_.load(std::memory_order_acquire);
    const std::size_t used = tail >= head_cache_ ? tail - head_cache_ : size_ - head_cache_ + tail;
    return size_ - 1 - used;
  }

 private:
  static constexpr std::size_t kLine = 64;
  const std::size_t size_;  // slots: one more than the capacity, so full differs from empty
  std::unique_ptr<T[]> items_;
  alignas(kLine) std::atomic<std::size_t> head_{0};  // written by the consumer
  alignas(kLine) std::size_t tail_cache_ = 0;        // consumer's view of tail_
  alignas(kLine) std::atomic<std::size_t> tail_{0};  // written by the producer
  alignas(kLine) std::size_t head_cache_ = 0;        // producer's view of head_
};

}  // namespace hsc::base
