#include "hsc/tests/support/include_policy.hpp"

#include <array>
#include <fstream>
#include <regex>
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
  if (StartsWith(name, "boost/math/")) return {};
  if (StartsWith(name, "boost/")) return "only Boost.Math (boost/math/...) is allowed in core";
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
  return "not the standard library, Eigen or Boost.Math";
}

}  // namespace

std::string IncludeViolation::Describe() const {
  return file + ":" + std::to_string(line) + ": #include " + header + ": " + reason;
}

std::vector<IncludeViolation> CheckCoreIncludes(std::string_view source, std::string_view file) {
  static const std::regex include_line(R"(^\s*#\s*include(_next)?\b\s*(.*)$)");
  static const std::regex literal(R"(^([<"])([^>"]+)[>"])");
  std::vector<IncludeViolation> violations;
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
      violations.push_back({std::string(file), number, rest,
                            "computed includes cannot be checked; name the header"});
      continue;
    }
    const char open = h[1].str()[0];
    const std::string name = h[2].str();
    const std::string written = open == '<' ? "<" + name + ">" : "\"" + name + "\"";
    if (std::string reason = Judge(open, name); !reason.empty()) {
      violations.push_back({std::string(file), number, written, std::move(reason)});
    }
  }
  return violations;
}

std::vector<IncludeViolation> CheckCoreIncludesInTree(const std::filesystem::path& root,
                                                      int* files_checked) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(root)) {
    throw std::runtime_error("CheckCoreIncludesInTree: '" + root.string() + "' is not a directory");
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
    auto found =
        CheckCoreIncludes(text.str(), fs::relative(entry.path(), root.parent_path()).string());
    all.insert(all.end(), found.begin(), found.end());
    ++count;
  }
  if (files_checked != nullptr) *files_checked = count;
  return all;
}

}  // namespace hsc::test
