#pragma once

// A single-writer, many-reader "latest value" slot (a sequence lock). The runner's filter
// thread publishes its snapshot every tick without waiting; the display and console threads
// read the newest one whenever they draw. Readers retry while a write is in progress, so the
// writer never blocks on a slow reader. T must be trivially copyable.

#include <atomic>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace hsc::app {

template <typename T>
class LatestValue {
  static_assert(std::is_trivially_copyable_v<T>);

 public:
  /// Writer thread only. Real-time safe (no allocation, no lock, no wait).
  void Publish(const T& value) {
    const std::uint64_t seq = seq_.load(std::memory_order_relaxed);
    seq_.store(seq + 1, std::memory_order_relaxed);  // odd: write in progress
    std::atomic_thread_fence(std::memory_order_release);
    CopyWords(&value, storage_);
    seq_.store(seq + 2, std::memory_order_release);
  }

  /// Any thread. Returns false until the first Publish. Retries a bounded number of times
  /// while a write overlaps (the writer publishes at most every tick, so it rarely does).
  bool Read(T* out) const {
    for (int attempt = 0; attempt < 1000; ++attempt) {
      const std::uint64_t before = seq_.load(std::memory_order_acquire);
      if (before == 0) return false;
      if (before & 1u) continue;
      CopyWords(storage_, out);
      std::atomic_thread_fence(std::memory_order_acquire);
      if (seq_.load(std::memory_order_relaxed) == before) return true;
    }
    return false;
  }

 private:
  // Word-wise relaxed atomic copies keep the racy read well-defined; the sequence check
  // discards a torn one.
  static constexpr std::size_t kWords = (sizeof(T) + sizeof(std::uint64_t) - 1) / 8;
  static void CopyWords(const T* from, std::atomic<std::uint64_t>* to) {
    std::uint64_t words[kWords] = {};
    std::memcpy(words, from, sizeof(T));
    for (std::size_t i = 0; i < kWords; ++i) to[i].store(words[i], std::memory_order_relaxed);
  }
  static void CopyWords(const std::atomic<std::uint64_t>* from, T* to) {
    std::uint64_t words[kWords] = {};
    for (std::size_t i = 0; i < kWords; ++i) words[i] = from[i].load(std::memory_order_relaxed);
    std::memcpy(to, words, sizeof(T));
  }

  std::atomic<std::uint64_t> seq_{0};
  std::atomic<std::uint64_t> storage_[kWords] = {};
};

}  // namespace hsc::app
