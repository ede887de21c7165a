#include "hsc/tests/support/dds_domain.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace hsc::test {

std::string DomainLease::LockDirectory() {
  const char* dir = std::getenv("HSC_TEST_DOMAIN_LOCK_DIR");
  return dir != nullptr && *dir != '\0' ? dir : "/tmp/hsc-test-dds-domains";
}

std::string DomainLease::EnsureLockDirectory() {
  const std::string dir = LockDirectory();
  if (mkdir(dir.c_str(), 01777) != 0 && errno != EEXIST) {
    throw std::runtime_error("DomainLease: cannot create lock directory '" + dir +
                             "': " + strerror(errno));
  }
  chmod(dir.c_str(), 01777);  // shared by every user's tests; best effort when not ours
  return dir;
}

int DomainLease::Lock(const std::string& dir, int id) {
  const std::string path = dir + "/domain-" + std::to_string(id) + ".lock";
  const int fd = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  if (fd < 0) {
    throw std::runtime_error("DomainLease: cannot open '" + path + "': " + strerror(errno));
  }
  if (flock(fd, LOCK_EX | LOCK_NB) == 0) return fd;
  close(fd);
  return -1;
}

DomainLease::DomainLease() {
  const std::string dir = EnsureLockDirectory();
  constexpr int kCount = kLastTestDomain - kFirstTestDomain + 1;
  const int start = static_cast<int>(getpid() % kCount);
  for (int i = 0; i < kCount; ++i) {
    const int id = kFirstTestDomain + (start + i) % kCount;
    if (const int fd = Lock(dir, id); fd >= 0) {
      id_ = id;
      fd_ = fd;
      return;
    }
  }
  throw std::runtime_error("DomainLease: all DDS test domains " + std::to_string(kFirstTestDomain) +
                           ".." + std::to_string(kLastTestDomain) + " are held by other processes");
}

std::optional<DomainLease> DomainLease::TryTake(int id) {
  const int fd = Lock(EnsureLockDirectory(), id);
  if (fd < 0) return std::nullopt;
  return DomainLease(id, fd);
}

DomainLease::DomainLease(DomainLease&& other) noexcept : id_(other.id_), fd_(other.fd_) {
  other.id_ = -1;
  other.fd_ = -1;
}

DomainLease::~DomainLease() {
  if (fd_ >= 0) close(fd_);  // closing the only descriptor releases the flock
}

int UniqueDomainId() {
  static const DomainLease lease;
  return lease.id();
}

}  // namespace hsc::test
