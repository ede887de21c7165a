#include "hsc/tests/support/small_file_system.hpp"

#include <fcntl.h>
#include <sys/mount.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <vector>

namespace hsc::test {

std::optional<std::string> SmallFileSystem::Unavailable() {
  if (geteuid() != 0) return "mounting a tmpfs needs root (make test runs as root in CI)";
  return std::nullopt;
}

SmallFileSystem::SmallFileSystem(std::uint64_t bytes) {
  const std::string options = "size=" + std::to_string(bytes) + ",mode=0700";
  if (mount("tmpfs", dir_.path().c_str(), "tmpfs", MS_NOSUID | MS_NODEV, options.c_str()) != 0) {
    throw std::runtime_error("mount tmpfs on " + dir_.path().string() + ": " +
                             std::strerror(errno));
  }
}

SmallFileSystem::~SmallFileSystem() {
  umount2(dir_.path().c_str(), MNT_DETACH);
}

std::uint64_t SmallFileSystem::FreeBytes() const {
  struct statvfs fs {};
  if (statvfs(dir_.path().c_str(), &fs) != 0) return 0;
  return static_cast<std::uint64_t>(fs.f_bavail) * fs.f_frsize;
}

std::uint64_t SmallFileSystem::Fill(const std::string& name, std::uint64_t leave) {
  const std::string path = (dir_ / name).string();
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  if (fd < 0) throw std::runtime_error("open " + path + ": " + std::strerror(errno));
  const std::vector<char> block(64 * 1024, 'x');
  std::uint64_t written = 0;
  while (true) {
    const std::uint64_t free_bytes = FreeBytes();
    if (free_bytes <= leave) break;
    const std::size_t size =
        static_cast<std::size_t>(std::min<std::uint64_t>(block.size(), free_bytes - leave));
    const ssize_t n = ::write(fd, block.data(), size);
    if (n <= 0) break;  // full (ENOSPC)
    written += static_cast<std::uint64_t>(n);
  }
  ::close(fd);
  return written;
}

}  // namespace hsc::test
