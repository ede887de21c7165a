#include "hsc/storage/detail/durable_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "hsc/storage/storage_error.hpp"

namespace hsc::storage::detail {

namespace fs = std::filesystem;

std::string SystemError(int error) {
  return std::strerror(error);
}

void SyncDirectory(const fs::path& directory) {
  const int fd = ::open(directory.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) {
    throw StorageError("cannot open directory " + directory.string() +
                       " to sync it: " + SystemError(errno));
  }
  const int rc = ::fsync(fd);
  const int error = errno;
  ::close(fd);
  if (rc != 0) {
    throw StorageError("cannot sync directory " + directory.string() + ": " + SystemError(error));
  }
}

void WriteNewFile(const fs::path& file, std::span<const std::uint8_t> bytes) {
  const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) {
    throw StorageError("cannot create recovery file " + file.string() + ": " + SystemError(errno));
  }
  std::size_t at = 0;
  int error = 0;
  while (at < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + at, bytes.size() - at);
    if (n < 0) {
      if (errno == EINTR) continue;
      error = errno;
      break;
    }
    at += static_cast<std::size_t>(n);
  }
  if (error == 0 && ::fsync(fd) != 0) error = errno;
  if (::close(fd) != 0 && error == 0) error = errno;
  if (error != 0) {
    ::unlink(file.c_str());
    throw StorageError("cannot write recovery file " + file.string() + " (" +
                       std::to_string(bytes.size()) + " bytes): " + SystemError(error));
  }
}

}  // namespace hsc::storage::detail
