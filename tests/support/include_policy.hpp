#pragma once

#include <filesystem>
#include <map>
#include <set>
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

/// Checks the `#include` lines of one source text against core's rule (ARCHITECTURE §2): the C++
/// standard library except its I/O, filesystem, threading and clock-reading headers; Eigen; and
/// core's own "hsc/core/..." headers. Anything else — POSIX or C I/O headers, Fast DDS, OpenCV,
/// SQLite, another folder's headers, a computed `#include MACRO` — is a violation.
std::vector<IncludeViolation> CheckCoreIncludes(std::string_view source, std::string_view file);

/// Runs CheckCoreIncludes over every C/C++ source and header below `root`.
/// @throws std::runtime_error if `root` is not a readable directory.
std::vector<IncludeViolation> CheckCoreIncludesInTree(const std::filesystem::path& root,
                                                      int* files_checked = nullptr);

/// Checks the `#include` lines of one source text against base's rule (ARCHITECTURE §2): the C++
/// standard library's headers (no directory, no extension) and base's own "hsc/base/..."
/// headers; a source file (not a .hpp) may also include a library hsc_base links PRIVATE
/// (OpenSSL's "openssl/...") and the POSIX process headers (<unistd.h>, <fcntl.h>, <signal.h>,
/// <sys/...>). Anything else — C or POSIX headers, a third-party library, another
/// folder's headers, a computed `#include MACRO` — is a violation.
std::vector<IncludeViolation> CheckBaseIncludes(std::string_view source, std::string_view file);

/// Runs CheckBaseIncludes over every C/C++ source and header below `root`.
/// @throws std::runtime_error if `root` is not a readable directory.
std::vector<IncludeViolation> CheckBaseIncludesInTree(const std::filesystem::path& root,
                                                      int* files_checked = nullptr);

/// Which source folders each folder's files may include ("hsc/<folder>/..."): base and core only
/// themselves; protocols, storage and device themselves, base and core; ui itself and core; app
/// every folder. So nothing but app includes ui or app, and storage,
/// protocols and ui never include device. No product folder includes the test helpers
/// ("hsc/tests/...").
const std::map<std::string, std::set<std::string>>& FolderDependencies();

/// Checks the quoted "hsc/..." includes of one source text of `folder` against
/// FolderDependencies(); other includes are not judged here.
std::vector<IncludeViolation> CheckFolderIncludes(std::string_view source, std::string_view file,
                                                  const std::string& folder);

/// Runs CheckFolderIncludes over every source of every folder of FolderDependencies() below
/// `source_root` (the repository).
/// @throws std::runtime_error if a folder is not a readable directory.
std::vector<IncludeViolation> CheckFolderIncludesInTree(const std::filesystem::path& source_root,
                                                        int* files_checked = nullptr);

}  // namespace hsc::test
