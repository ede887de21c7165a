#pragma once

#include <filesystem>
#include <string>

namespace hsc::storage {

/// An exclusive advisory lock (flock) on the sidecar file `<database>.lock`, held while a program
/// uses the database for sessions. The sidecar holds "pid host program since" so the next program
/// can say who has it. The kernel releases the lock when the holder dies, so a crash never leaves
/// a stale lock; the file itself stays.
class DatabaseLock {
 public:
  /// @throws DatabaseInUseError "database X is in use by pid P on host H (program, since T)".
  /// @throws StorageError when the sidecar cannot be created (directory not writable).
  DatabaseLock(const std::filesystem::path& database, const std::string& program);
  ~DatabaseLock();
  DatabaseLock(const DatabaseLock&) = delete;
  DatabaseLock& operator=(const DatabaseLock&) = delete;

  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  int fd_ = -1;
};

}  // namespace hsc::storage
