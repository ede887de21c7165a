#pragma once

#include <filesystem>
#include <string_view>

namespace hsc::test {

/// A fresh, private directory under $TMPDIR (or /tmp), removed with its contents when the
/// object is destroyed. Set HSC_KEEP_TEST_DIRS=1 to keep it for a post-mortem.
class TempDir {
 public:
  /// @throws std::runtime_error if the directory cannot be created.
  explicit TempDir(std::string_view prefix = "hsc-test");
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  /// path() / name
  std::filesystem::path operator/(std::string_view name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

}  // namespace hsc::test
