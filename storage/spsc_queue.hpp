#pragma once

#include <atomic>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <new>
#include <type_traits>

namespace hsc::storage {

/// A bounded single-producer single-consumer ring. One thread calls TryPush, one other thread
/// calls TryPop; neither ever waits, locks or allocates after construction. A full ring makes
/// TryPush return false (the caller counts it); nothing is overwritten.
template <class T>
class SpscQueue {
  static_assert(std::is_trivially_copyable_v<T>, "items are copied as plain data");

 public:
  /// `capacity` items (at least 1); the ring is sized once here.
  explicit SpscQueue(std::size_t capacity)
      : capacity_(capacity + 1), items_(std::make_unique<T[]>(capacity + 1)) {
    if (capacity == 0) {
      std::fprintf(stderr, "SpscQueue: capacity must be at least 1\n");
      std::abort();
    }
  }
  SpscQueue(const SpscQueue&) = delete;
  SpscQueue& operator=(const SpscQueue&) = delete;

  /// Producer side. Real-time safe: no allocation, lock or system call.
  bool TryPush(const T& item) noexcept {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    const std::size_t next = tail + 1 == capacity_ ? 0 : tail + 1;
    if (next == head_cache_) {
      head_cache_ = head_.load(std::memory_order_acquire);
      if (next == head_cache_) return false;
    }
    items_[tail] = item;
    tail_.store(next, std::memory_order_release);
    return true;
  }

  /// Consumer side.
  bool TryPop(T& item) noexcept {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head == tail_cache_) {
      tail_cache_ = tail_.load(std::memory_order_acquire);
      if (head == tail_cache_) return false;
    }
    item = items_[head];
    head_.store(head + 1 == capacity_ ? 0 : head + 1, std::memory_order_release);
    return true;
  }

  /// Items the ring can hold.
  std::size_t capacity() const { return capacity_ - 1; }

  /// Producer side: how many items TryPush would take now (at least; the consumer may free more
  /// meanwhile). Real-time safe.
  std::size_t Free() noexcept {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    head_cache_ = head_.load(std::memory_order_acquire);
    const std::size_t used =
        tail >= head_cache_ ? tail - head_cache_ : capacity_ - head_cache_ + tail;
    return capacity_ - 1 - used;
  }

 private:
  static constexpr std::size_t kLine = 64;
  const std::size_t capacity_;
  std::unique_ptr<T[]> items_;
  alignas(kLine) std::atomic<std::size_t> head_{0};  // written by the consumer
  alignas(kLine) std::size_t tail_cache_ = 0;        // consumer's view of tail_
  alignas(kLine) std::atomic<std::size_t> tail_{0};  // written by the producer
  alignas(kLine) std::size_t head_cache_ = 0;        // producer's view of head_
};

}  // namespace hsc::storage
