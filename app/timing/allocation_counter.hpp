#pragma once

// The heap allocation counter of `hsc check-timing` and of the tests (which reach it through
// tests/support/allocation_counter.hpp). Linking target hsc_allocation_counter into an
// executable interposes the C allocator for the whole process (a counter increment, then
// glibc's own function); nothing else changes.

#include <cstdint>

namespace hsc::timing {

/// Heap allocations made by one thread.
struct AllocationStats {
  std::uint64_t allocations = 0;  ///< malloc, calloc, realloc, aligned and operator new calls
  std::uint64_t frees = 0;        ///< free and operator delete calls on non-null pointers
  std::uint64_t bytes = 0;        ///< bytes requested by those allocations
};

/// Counts the heap allocations the calling thread makes while it lives (Drake's LimitMalloc
/// idea), to prove a real-time path allocates nothing:
///
///     hsc::timing::ScopedAllocationCounter counter;
///     filter.Decide(params, workspace, input, &decision);
///     EXPECT_EQ(counter.allocations(), 0u);
///
/// It sees every allocation, not only `new`: linking this library into an executable replaces
/// malloc, calloc, realloc, free, memalign, posix_memalign, aligned_alloc, valloc and pvalloc
/// (forwarding to glibc's allocator), so allocations inside libstdc++, Eigen (which calls malloc
/// directly) and any other library are counted. Under AddressSanitizer the sanitizer's allocator
/// hooks do the counting instead. Other threads' allocations are never counted.
class ScopedAllocationCounter {
 public:
  ScopedAllocationCounter();
  ScopedAllocationCounter(const ScopedAllocationCounter&) = delete;
  ScopedAllocationCounter& operator=(const ScopedAllocationCounter&) = delete;

  /// Allocations by this thread since construction.
  std::uint64_t allocations() const;
  /// Frees by this thread since construction.
  std::uint64_t frees() const;
  /// Everything since construction.
  AllocationStats stats() const;

 private:
  AllocationStats start_;
};

/// The calling thread's totals since it started.
AllocationStats ThreadAllocationStats();

}  // namespace hsc::timing
