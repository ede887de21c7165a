#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace hsc::test {

/// A DDS domain id held exclusively by this process while the lease lives.
///
/// Leases are advisory file locks (flock) on `<lock dir>/domain-<id>.lock`, so they are unique
/// across every test process on the machine that uses them, parallel `ctest -j` runs and
/// several build trees included, and are released by the kernel when a process dies.
/// Ids come from [kFirstTestDomain, kLastTestDomain]: away from domain 0 and the product's
/// range, and low enough that Fast DDS's well-known ports (7400 + 250·id + …) stay valid.
/// The lock directory is $HSC_TEST_DOMAIN_LOCK_DIR, else /tmp/hsc-test-dds-domains.
class DomainLease {
 public:
  static constexpr int kFirstTestDomain = 100;
  static constexpr int kLastTestDomain = 232;

  /// Takes the first free id, starting from one derived from the process id.
  /// @throws std::runtime_error when the lock directory is unusable or every id is taken.
  DomainLease();
  ~DomainLease();
  DomainLease(DomainLease&& other) noexcept;
  DomainLease& operator=(DomainLease&&) = delete;
  DomainLease(const DomainLease&) = delete;
  DomainLease& operator=(const DomainLease&) = delete;

  /// Takes exactly `id` if no process holds it; nothing otherwise.
  /// @throws std::runtime_error when the lock directory is unusable.
  static std::optional<DomainLease> TryTake(int id);

  int id() const { return id_; }

  /// The directory holding the lock files.
  static std::string LockDirectory();

 private:
  DomainLease(int id, int fd) : id_(id), fd_(fd) {}
  static std::string EnsureLockDirectory();
  // The descriptor holding the lock on `id`, or -1 when another process holds it.
  static int Lock(const std::string& dir, int id);

  int id_ = -1;
  int fd_ = -1;
};

/// The domain id of this test process: one lease taken on first use and held until exit.
/// Each CTest case runs in its own process, so every test gets a domain of its own.
int UniqueDomainId();

}  // namespace hsc::test
