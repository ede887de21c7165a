#include "hsc/tests/support/include_policy.hpp"

#include <array>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>

namespace hsc::test {
namespace {

// The C++20 standard headers core may use: computation, containers, algorithms, errors.
constexpr std::array kAllowedStd = {
    "algorithm",     "any",
    "array",         "bit",
    "bitset",        "cassert",
    "cctype",        "cerrno",
    "cfenv",         "cfloat",
    "charconv",      "cinttypes",
    "climits",       "cmath",
    "compare",       "complex",
    "concepts",      "cstddef",
    "cstdint",       "cstdlib",
    "cstring",       "deque",
    "exception",     "expected",
    "functional",    "initializer_list",
    "iterator",      "limits",
    "list",          "map",
    "memory",        "memory_resource",
    "numbers",       "numeric",
    "optional",      "random",
    "ranges",        "ratio",
    "set",           "span",
    "stdexcept",     "string",
    "string_view",   "system_error",
    "tuple",         "type_traits",
    "typeinfo",      "unordered_map",
    "unordered_set", "utility",
    "valarray",      "variant",
    "vector",        "version",
};

// Standard headers that are refused, with the reason printed to whoever adds one.
struct Refused {
  const char* header;
  const char* reason;
};
constexpr std::array kRefusedStd = {
    Refused{"thread", "threads are not allowed in core"},
    Refused{"mutex", "locks are not allowed in core"},
    Refused{"shared_mutex", "locks are not allowed in core"},
    Refused{"condition_variable", "thread synchronisation is not allowed in core"},
    Refused{"future", "threads are not allowed in core"},
    Refused{"semaphore", "thread synchronisation is not allowed in core"},
    Refused{"latch", "thread synchronisation is not allowed in core"},
    Refused{"barrier", "thread synchronisation is not allowed in core"},
    Refused{"stop_token", "threads are not allowed in core"},
    Refused{"atomic", "shared-memory concurrency is not allowed in core"},
    Refused{"iostream", "I/O is not allowed in core"},
    Refused{"istream", "I/O is not allowed in core"},
    Refused{"ostream", "I/O is not allowed in core"},
    Refused{"fstream", "file I/O is not allowed in core"},
    Refused{"sstream", "stream I/O is not allowed in core"},
    Refused{"iomanip", "stream I/O is not allowed in core"},
    Refused{"ios", "stream I/O is not allowed in core"},
    Refused{"iosfwd", "stream I/O is not allowed in core"},
    Refused{"streambuf", "stream I/O is not allowed in core"},
    Refused{"syncstream", "stream I/O is not allowed in core"},
    Refused{"spanstream", "stream I/O is not allowed in core"},
    Refused{"print", "I/O is not allowed in core"},
    Refused{"cstdio", "I/O is not allowed in core"},
    Refused{"filesystem", "file-system access is not allowed in core"},
    Refused{"chrono", "reading clocks is not allowed in core (it must stay deterministic)"},
    Refused{"ctime", "reading clocks is not allowed in core (it must stay deterministic)"},
    Refused{"csignal", "signals are not allowed in core"},
    Refused{"csetjmp", "non-local jumps are not allowed in core"},
    Refused{"locale", "locales are not allowed in core"},
    Refused{"clocale", "locales are not allowed in core"},
};

bool StartsWith(std::string_view s, std::string_view prefix) {
  return s.substr(0, prefix.size()) == prefix;
}

// Empty when allowed, otherwise why not.
std::string Judge(char open, const std::string& name) {
  if (open == '"') {
    if (StartsWith(name, "hsc/core/")) return {};
    if (StartsWith(name, "hsc/")) return "core may not include another folder's headers";
    return "quoted includes in core must be rooted \"hsc/core/...\"";
  }
  if (StartsWith(name, "Eigen/") || StartsWith(name, "unsupported/Eigen/")) return {};
  if (StartsWith(name, "boost/")) return "core uses only the standard library and Eigen";
  for (const auto& refused : kRefusedStd) {
    if (name == refused.header) return refused.reason;
  }
  for (const char* allowed : kAllowedStd) {
    if (name == allowed) return {};
  }
  if (name.find('/') == std::string::npos && name.size() > 2 &&
      name.compare(name.size() - 2, 2, ".h") == 0) {
    return "C and POSIX headers are not allowed in core; use the C++ <c...> form of a "
           "computational header";
  }
  return "not the standard library or Eigen";
}

}  // namespace

std::string IncludeViolation::Describe() const {
  return file + ":" + std::to_string(line) + ": #include " + header + ": " + reason;
}

namespace {

// Calls `seen(line, written, open, name)` for each #include of `source` outside comments, and
// `computed(line, rest)` for an include whose header is not a literal.
template <typename Seen, typename Computed>
void ForEachInclude(std::string_view source, Seen&& seen, Computed&& computed) {
  static const std::regex include_line(R"(^\s*#\s*include(_next)?\b\s*(.*)$)");
  static const std::regex literal(R"(^([<"])([^>"]+)[>"])");
  std::istringstream in{std::string(source)};
  std::string text;
  int number = 0;
  bool in_block_comment = false;
  while (std::getline(in, text)) {
    ++number;
    // Drop /* ... */ comments (possibly spanning lines) and // comments.
    std::string code;
    for (size_t i = 0; i < text.size(); ++i) {
      if (in_block_comment) {
        if (text.compare(i, 2, "*/") == 0) {
          in_block_comment = false;
          ++i;
        }
      } else if (text.compare(i, 2, "/*") == 0) {
        in_block_comment = true;
        ++i;
      } else if (text.compare(i, 2, "//") == 0) {
        break;
      } else {
        code += text[i];
      }
    }
    std::smatch m;
    if (!std::regex_match(code, m, include_line)) continue;
    const std::string rest = m[2].str();
    std::smatch h;
    if (!std::regex_search(rest, h, literal)) {
      computed(number, rest);
      continue;
    }
    const char open = h[1].str()[0];
    const std::string name = h[2].str();
    seen(number, open == '<' ? "<" + name + ">" : "\"" + name + "\"", open, name);
  }
}

}  // namespace

std::vector<IncludeViolation> CheckCoreIncludes(std::string_view source, std::string_view file) {
  std::vector<IncludeViolation> violations;
  ForEachInclude(
      source,
      [&](int line, const std::string& written, char open, const std::string& name) {
        if (std::string reason = Judge(open, name); !reason.empty()) {
          violations.push_back({std::string(file), line, written, std::move(reason)});
        }
      },
      [&](int line, const std::string& rest) {
        violations.push_back({std::string(file), line, rest,
                              "computed includes cannot be checked; name the header"});
      });
  return violations;
}

// What only base's .cpp files may include: the libraries hsc_base links PRIVATE and the POSIX
// process calls (child_process.cpp).
constexpr std::array kBasePrivateLibraries = {"openssl/", "fcntl.h", "signal.h", "sys/",
                                              "unistd.h"};

std::vector<IncludeViolation> CheckBaseIncludes(std::string_view source, std::string_view file) {
  std::vector<IncludeViolation> violations;
  ForEachInclude(
      source,
      [&](int line, const std::string& written, char open, const std::string& name) {
        std::string reason;
        if (open == '"') {
          if (!StartsWith(name, "hsc/base/")) {
            reason = StartsWith(name, "hsc/")
                         ? "base may not include another folder's headers"
                         : "quoted includes in base must be rooted \"hsc/base/...\"";
          }
        } else if (name.find('/') != std::string::npos || name.find('.') != std::string::npos) {
          // A C++ standard header has neither a directory nor an extension; a source file (not
          // a header) may use the libraries hsc_base links PRIVATE.
          const bool header = file.size() >= 4 && file.substr(file.size() - 4) == ".hpp";
          bool linked_private = false;
          for (const char* prefix : kBasePrivateLibraries) {
            linked_private = linked_private || StartsWith(name, prefix);
          }
          if (header || !linked_private) reason = "base uses only the C++ standard library";
        }
        if (!reason.empty()) {
          violations.push_back({std::string(file), line, written, std::move(reason)});
        }
      },
      [&](int line, const std::string& rest) {
        violations.push_back({std::string(file), line, rest,
                              "computed includes cannot be checked; name the header"});
      });
  return violations;
}

const std::map<std::string, std::set<std::string>>& FolderDependencies() {
  static const std::map<std::string, std::set<std::string>> kMayInclude = {
      {"base", {"base"}},
      {"core", {"core"}},
      {"protocols", {"protocols", "base", "core"}},
      {"storage", {"storage", "base", "core"}},
      {"device", {"device", "base", "core"}},
      {"ui", {"ui", "core"}},
      {"app", {"app", "base", "core", "protocols", "storage", "device", "ui"}},
  };
  return kMayInclude;
}

std::vector<IncludeViolation> CheckFolderIncludes(std::string_view source, std::string_view file,
                                                  const std::string& folder) {
  std::vector<IncludeViolation> violations;
  const auto rule = FolderDependencies().find(folder);
  if (rule == FolderDependencies().end()) {
    violations.push_back({std::string(file), 0, "", "folder '" + folder + "' has no rule"});
    return violations;
  }
  ForEachInclude(
      source,
      [&](int line, const std::string& written, char open, const std::string& name) {
        if (open != '"' || !StartsWith(name, "hsc/")) return;
        const std::size_t slash = name.find('/', 4);
        const std::string target = name.substr(4, slash == std::string::npos ? 0 : slash - 4);
        if (target == "tests") {
          violations.push_back(
              {std::string(file), line, written, "product code may not include test helpers"});
        } else if (rule->second.count(target) == 0) {
          violations.push_back(
              {std::string(file), line,
               written, folder + "/ may not include " + target + "/ (it may include " + [&] {
                 std::string list;
                 for (const std::string& f : rule->second) {
                   list += (list.empty() ? "" : ", ") + f + "/";
                 }
                 return list;
               }() + ")"});
        }
      },
      [](int, const std::string&) {});
  return violations;
}

namespace {

// Runs `check(text, name)` over every C/C++ source and header below `root`, `name` relative to
// root's parent ("core/control/sac.hpp").
template <typename Check>
std::vector<IncludeViolation> CheckTree(const std::filesystem::path& root, int* files_checked,
                                        Check&& check) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(root)) {
    throw std::runtime_error("include check: '" + root.string() + "' is not a directory");
  }
  static const std::array kExtensions = {".h",   ".hh",  ".hpp", ".hxx", ".c",  ".cc",
                                         ".cpp", ".cxx", ".inl", ".ipp", ".tpp"};
  std::vector<IncludeViolation> all;
  int count = 0;
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    if (!entry.is_regular_file()) continue;
    const std::string ext = entry.path().extension().string();
    bool source = false;
    for (const char* e : kExtensions) source = source || ext == e;
    if (!source) continue;
    std::ifstream file(entry.path());
    if (!file) throw std::runtime_error("cannot read '" + entry.path().string() + "'");
    std::stringstream text;
    text << file.rdbuf();
    auto found = check(text.str(), fs::relative(entry.path(), root.parent_path()).string());
    all.insert(all.end(), found.begin(), found.end());
    ++count;
  }
  if (files_checked != nullptr) *files_checked += count;
  return all;
}

}  // namespace

std::vector<IncludeViolation> CheckCoreIncludesInTree(const std::filesystem::path& root,
                                                      int* files_checked) {
  if (files_checked != nullptr) *files_checked = 0;
  return CheckTree(root, files_checked, [](const std::string& text, const std::string& name) {
    return CheckCoreIncludes(text, name);
  });
}

std::vector<IncludeViolation> CheckBaseIncludesInTree(const std::filesystem::path& root,
                                                      int* files_checked) {
  if (files_checked != nullptr) *files_checked = 0;
  return CheckTree(root, files_checked, [](const std::string& text, const std::string& name) {
    return CheckBaseIncludes(text, name);
  });
}

std::vector<IncludeViolation> CheckFolderIncludesInTree(const std::filesystem::path& source_root,
                                                        int* files_checked) {
  if (files_checked != nullptr) *files_checked = 0;
  std::vector<IncludeViolation> all;
  for (const auto& [folder, allowed] : FolderDependencies()) {
    auto found = CheckTree(source_root / folder, files_checked,
                           [&folder](const std::string& text, const std::string& name) {
                             return CheckFolderIncludes(text, name, folder);
                           });
    all.insert(all.end(), found.begin(), found.end());
  }
  return all;
}

}  // namespace hsc::test
