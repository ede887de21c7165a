#include "hsc/storage/database_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "hsc/base/utc_time.hpp"
#include "hsc/storage/storage_error.hpp"

namespace hsc::storage {

namespace {

std::string ReadAll(int fd) {
  std::string text;
  char buffer[256];
  ssize_t n = 0;
  off_t offset = 0;
  while ((n = pread(fd, buffer, sizeof buffer, offset)) > 0 && text.size() < 4096) {
    text.append(buffer, static_cast<std::size_t>(n));
    offset += n;
  }
  while (!text.empty() && (text.back() == '\n' || text.back() == '\0')) text.pop_back();
  return text;
}

}  // namespace

DatabaseLock::DatabaseLock(const std::filesystem::path& database, const std::string& program)
    : path_(database.string() + ".lock") {
  fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    throw StorageError("cannot create lock file " + path_.string() + " for database " +
                       database.string() + ": " + std::strerror(errno) +
                       "; expected a writable directory");
  }
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    std::string holder = ReadAll(fd_);
    ::close(fd_);
    fd_ = -1;
    if (error == EWOULDBLOCK) {
      if (holder.empty()) holder = "another program (it has not written its name yet)";
      throw DatabaseInUseError("database " + database.string() + " is in use by " + holder +
                               "; close that program first");
    }
    throw StorageError("cannot lock " + path_.string() + ": " + std::strerror(error));
  }
  char host[256] = {};
  if (gethostname(host, sizeof host - 1) != 0) std::strcpy(host, "unknown");
  const std::string who = "pid " + std::to_string(getpid()) + " on host " + host + " (" + program +
                          ", since " + base::FormatUtc(base::NowUtc()) + ")\n";
  if (::ftruncate(fd_, 0) != 0 ||
      ::pwrite(fd_, who.data(), who.size(), 0) != static_cast<ssize_t>(who.size())) {
    const int error = errno;
    ::close(fd_);
    fd_ = -1;
    throw StorageError("cannot write lock file " + path_.string() + ": " + std::strerror(error));
  }
}

DatabaseLock::~DatabaseLock() {
  if (fd_ >= 0) ::close(fd_);
}

}  // namespace hsc::storage
