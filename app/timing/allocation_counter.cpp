#include "hsc/app/timing/allocation_counter.hpp"

#include <cerrno>
#include <cstddef>

#if defined(__SANITIZE_ADDRESS__)
// From the sanitizer runtime's allocator interface (GCC ships the runtime, not this header).
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*,
                                                                             std::size_t),
                                                         void (*free_hook)(const volatile void*));
#endif

namespace hsc::timing {
namespace {

// Plain integers with constant initialisation: touching them never allocates, and
// initial-exec TLS in the executable needs no lazy set-up inside malloc.
struct Counters {
  std::uint64_t allocations;
  std::uint64_t frees;
  std::uint64_t bytes;
};
constinit thread_local Counters tls_counters __attribute__((tls_model("initial-exec"))) = {0, 0, 0};

inline void CountAllocation(std::size_t bytes) {
  ++tls_counters.allocations;
  tls_counters.bytes += bytes;
}
inline void CountFree() {
  ++tls_counters.frees;
}

}  // namespace

AllocationStats ThreadAllocationStats() {
  return {tls_counters.allocations, tls_counters.frees, tls_counters.bytes};
}

ScopedAllocationCounter::ScopedAllocationCounter() : start_(ThreadAllocationStats()) {}

std::uint64_t ScopedAllocationCounter::allocations() const {
  return ThreadAllocationStats().allocations - start_.allocations;
}

std::uint64_t ScopedAllocationCounter::frees() const {
  return ThreadAllocationStats().frees - start_.frees;
}

AllocationStats ScopedAllocationCounter::stats() const {
  const AllocationStats now = ThreadAllocationStats();
  return {now.allocations - start_.allocations, now.frees - start_.frees, now.bytes - start_.bytes};
}

}  // namespace hsc::timing

#if defined(__SANITIZE_ADDRESS__)

// ASan owns malloc; it calls these hooks on every allocation and deallocation, operator new
// and delete included.
namespace {
void OnMalloc(const volatile void* /*ptr*/, std::size_t size) {
  hsc::timing::CountAllocation(size);
}
void OnFree(const volatile void* ptr) {
  if (ptr != nullptr) hsc::timing::CountFree();
}
const int kHooksInstalled = __sanitizer_install_malloc_and_free_hooks(&OnMalloc, &OnFree);
}  // namespace

#else

// Replacing the allocator's entry points in the executable interposes them for the whole
// process (shared libraries included); each forwards to glibc's own implementation.
extern "C" {
void* __libc_malloc(std::size_t size) noexcept;
void* __libc_calloc(std::size_t count, std::size_t size) noexcept;
void* __libc_realloc(void* ptr, std::size_t size) noexcept;
void __libc_free(void* ptr) noexcept;
void* __libc_memalign(std::size_t alignment, std::size_t size) noexcept;
void* __libc_valloc(std::size_t size) noexcept;
void* __libc_pvalloc(std::size_t size) noexcept;

void* malloc(std::size_t size) noexcept {
  hsc::timing::CountAllocation(size);
  return __libc_malloc(size);
}

void* calloc(std::size_t count, std::size_t size) noexcept {
  hsc::timing::CountAllocation(count * size);
  return __libc_calloc(count, size);
}

void* realloc(void* ptr, std::size_t size) noexcept {
  // Growing or shrinking may move the block: it counts as an allocation (and a free).
  if (size != 0) hsc::timing::CountAllocation(size);
  if (ptr != nullptr) hsc::timing::CountFree();
  return __libc_realloc(ptr, size);
}

void free(void* ptr) noexcept {
  if (ptr != nullptr) hsc::timing::CountFree();
  __libc_free(ptr);
}

void* memalign(std::size_t alignment, std::size_t size) noexcept {
  hsc::timing::CountAllocation(size);
  return __libc_memalign(alignment, size);
}

void* aligned_alloc(std::size_t alignment, std::size_t size) noexcept {
  hsc::timing::CountAllocation(size);
  return __libc_memalign(alignment, size);
}

int posix_memalign(void** out, std::size_t alignment, std::size_t size) noexcept {
  if (alignment % sizeof(void*) != 0 || (alignment & (alignment - 1)) != 0) return EINVAL;
  hsc::timing::CountAllocation(size);
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}

void* valloc(std::size_t size) noexcept {
  hsc::timing::CountAllocation(size);
  return __libc_valloc(size);
}

void* pvalloc(std::size_t size) noexcept {
  hsc::timing::CountAllocation(size);
  return __libc_pvalloc(size);
}
}  // extern "C"

#endif
