#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace hsc::test {

/// One `#include` that breaks core's dependency rule.
struct IncludeViolation {
  std::string file;
  int line = 0;
  std::string header;  ///< as written, with its <> or ""
  std::string reason;

  /// "core/x.hpp:12: #include <thread>: threads are not allowed in core"
  std::string Describe() const;
};

/// Checks the `#include` lines of one source text against core's rule (STYLE.md §1,
/// DESIGN.md §2): the C++ standard library except its I/O, filesystem, threading and
/// clock-reading headers; Eigen; Boost.Math; and core's own "hsc/core/..." headers.
/// Anything else — POSIX or C I/O headers, Fast DDS, OpenCV, SQLite, another folder's headers,
/// a computed `#include MACRO` — is a violation.
std::vector<IncludeViolation> CheckCoreIncludes(std::string_view source, std::string_view file);

/// Runs CheckCoreIncludes over every C/C++ source and header below `root`.
/// @throws std::runtime_error if `root` is not a readable directory.
std::vector<IncludeViolation> CheckCoreIncludesInTree(const std::filesystem::path& root,
                                                      int* files_checked = nullptr);

}  // namespace hsc::test
