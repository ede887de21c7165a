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

/// Parses and validates a protocol from JSON text; `source` names it in errors.
/// @throws ProtocolError for any invalid content.
Protocol ParseProtocol(std::string_view json_text, const std::string& source);

/// Reads, parses and validates a protocol file; errors name the path as given.
/// @throws ProtocolError if the file cannot be read or is invalid.
Protocol LoadProtocolFile(const std::string& path);

}  // namespace hsc::protocols
