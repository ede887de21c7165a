#include "hsc/tests/support/allocation_counter.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <atomic>
#include <cstdlib>
#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace hsc::test {
namespace {

// Keeps the compiler from proving a pointer unused and eliding the allocation behind it.
void Escape(const void* p) {
  asm volatile("" : : "g"(p) : "memory");
}

TEST(AllocationCounter, CountsEigenDynamicMatrixAllocation) {
  ScopedAllocationCounter counter;
  Eigen::MatrixXd m = Eigen::MatrixXd::Constant(16, 16, 1.5);
  Escape(m.data());
  EXPECT_GE(counter.allocations(), 1u);
  EXPECT_GE(counter.stats().bytes, 16u * 16u * sizeof(double));
}

TEST(AllocationCounter, CountsEigenTemporaryOfDynamicProduct) {
  Eigen::MatrixXd a = Eigen::MatrixXd::Identity(8, 8);
  Eigen::VectorXd x = Eigen::VectorXd::Ones(8);
  Eigen::VectorXd y(8);
  ScopedAllocationCounter counter;
  y = a * x + x;  // evaluated into a temporary: one hidden allocation
  Escape(y.data());
  EXPECT_GE(counter.allocations(), 1u);
}

TEST(AllocationCounter, FixedSizeEigenArithmeticDoesNotAllocate) {
  Eigen::Matrix4d a = Eigen::Matrix4d::Identity() * 2.0;
  Eigen::Vector4d x(1.0, 2.0, 3.0, 4.0);
  ScopedAllocationCounter counter;
  for (int i = 0; i < 100; ++i) x = a * x * 0.5 + Eigen::Vector4d::Constant(0.1);
  Escape(x.data());
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_EQ(counter.frees(), 0u);
}

TEST(AllocationCounter, CountsMallocCallocReallocAndFree) {
  ScopedAllocationCounter counter;
  void* a = std::malloc(100);
  Escape(a);
  void* b = std::calloc(10, 10);
  Escape(b);
  a = std::realloc(a, 10000);
  Escape(a);
  std::free(a);
  std::free(b);
  EXPECT_EQ(counter.allocations(), 3u);
  EXPECT_EQ(counter.frees(), 3u);  // realloc released the old block
}

TEST(AllocationCounter, CountsAlignedAllocations) {
  ScopedAllocationCounter counter;
  void* a = std::aligned_alloc(64, 256);
  Escape(a);
  void* b = nullptr;
  ASSERT_EQ(posix_memalign(&b, 64, 256), 0);
  Escape(b);
  std::free(a);
  std::free(b);
  EXPECT_EQ(counter.allocations(), 2u);
}

TEST(AllocationCounter, CountsOperatorNewAndStandardContainers) {
  ScopedAllocationCounter counter;
  auto p = std::make_unique<int>(7);
  Escape(p.get());
  std::vector<double> v;
  v.push_back(1.0);
  Escape(v.data());
  std::string s(100, 'x');  // longer than the small-string buffer
  Escape(s.data());
  EXPECT_GE(counter.allocations(), 3u);
}

TEST(AllocationCounter, NothingCountedWhenNothingAllocates) {
  std::vector<int> v(100, 1);
  ScopedAllocationCounter counter;
  int sum = 0;
  for (int x : v) sum += x;
  Escape(&sum);
  EXPECT_EQ(counter.allocations(), 0u);
}

TEST(AllocationCounter, IgnoresOtherThreadsAllocations) {
  std::atomic<int> phase{0};
  std::thread worker([&] {
    while (phase.load() != 1) {
    }
    for (int i = 0; i < 100; ++i) {
      auto p = std::make_unique<std::string>(200, 'y');
      Escape(p.get());
    }
    phase.store(2);
  });
  std::uint64_t counted = 0;
  {
    ScopedAllocationCounter counter;
    phase.store(1);
    while (phase.load() != 2) {
    }
    counted = counter.allocations();
  }
  worker.join();
  EXPECT_EQ(counted, 0u);
}

TEST(AllocationCounter, NestedCountersSeeTheirOwnSpans) {
  ScopedAllocationCounter outer;
  void* a = std::malloc(8);
  Escape(a);
  std::uint64_t inner_count = 0;
  {
    ScopedAllocationCounter inner;
    void* b = std::malloc(8);
    Escape(b);
    std::free(b);
    inner_count = inner.allocations();
  }
  std::free(a);
  EXPECT_EQ(inner_count, 1u);
  EXPECT_EQ(outer.allocations(), 2u);
}

}  // namespace
}  // namespace hsc::test
