#pragma once

// Loading and validating protocol files (protocols/FORMAT.md). Strict: unknown keys, duplicate
// keys, wrong types, out-of-range values and dangling references are errors. A load either
// returns a complete, valid Protocol or throws; nothing is ever half loaded.

#include <stdexcept>
#include <string>
#include <string_view>

#include "hsc/protocols/protocol.hpp"

namespace hsc::protocols {

/// A protocol file that is not valid. what() is "<source>: <pointer>: <message>", e.g.
/// "mig-study.json: /timing/countdown_s: expected a number of seconds > 0, got -3".
class ProtocolError : public std::runtime_error {
 public:
  ProtocolError(std::string source, std::string pointer, std::string message);
  const std::string& source() const { return source_; }
  /// RFC 6901 JSON pointer to the offending field ("" for the whole document).
  const std::string& pointer() const { return pointer_; }
  /// What was expected and what was found.
  const std::string& message() const { return message_; }

 private:
  std::string source_;
  std::string pointer_;
  std::string message_;
};

/// Where a protocol's text comes from. A study keeps its protocol verbatim from the day it was
/// created (the study's SHA-256 is that text's), so a stored copy may still use a spelling the
/// format has since retired (FORMAT.md, "Retired spellings"); a file being adopted may not.
enum class ProtocolOrigin {
  kFile,         ///< A protocol file: only the format's current spellings.
  kStoredStudy,  ///< A study's stored copy: the retired spellings are read as what they meant.
};

/// Parses and validates a protocol from JSON text; `source` names it in errors.
/// @throws ProtocolError for any invalid content.
Protocol ParseProtocol(std::string_view json_text, const std::string& source,
                       ProtocolOrigin origin = ProtocolOrigin::kFile);

/// Reads, parses and validates a protocol file; errors name the path as given.
/// @throws ProtocolError if the file cannot be read or is invalid.
Protocol LoadProtocolFile(const std::string& path);

}  // namespace hsc::protocols
