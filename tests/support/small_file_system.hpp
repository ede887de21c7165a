#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "hsc/tests/support/temp_dir.hpp"

namespace hsc::test {

/// A tmpfs of a few megabytes mounted on a private directory for the life of the object, to
/// run the station on a disk that fills up; unmounted (lazily, so an open file cannot keep it)
/// and removed afterwards. Needs CAP_SYS_ADMIN (root, as `make test` runs in CI); see
/// Unavailable() for tests to skip with.
class SmallFileSystem {
 public:
  /// Why a tmpfs cannot be mounted here, or nothing.
  static std::optional<std::string> Unavailable();

  /// @throws std::runtime_error when the mount fails.
  explicit SmallFileSystem(std::uint64_t bytes);
  ~SmallFileSystem();
  SmallFileSystem(const SmallFileSystem&) = delete;
  SmallFileSystem& operator=(const SmallFileSystem&) = delete;

  const std::filesystem::path& path() const { return dir_.path(); }
  std::filesystem::path operator/(const std::string& name) const { return dir_ / name; }

  /// Bytes an unprivileged writer may still write (statvfs).
  std::uint64_t FreeBytes() const;

  /// Writes `name` (replacing it) until at most `leave` bytes stay free, or the disk is full
  /// when `leave` is 0. Returns the bytes written.
  std::uint64_t Fill(const std::string& name, std::uint64_t leave = 0);

 private:
  TempDir dir_{"hsc-small-fs"};
};

}  // namespace hsc::test
