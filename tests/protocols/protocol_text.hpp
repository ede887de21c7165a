#pragma once

// A minimal valid protocol as JSON text, a variation of it, and the error its load gives: shared
// by the tests of the protocol loader and of its sections.

#include <optional>
#include <string>

#include "hsc/protocols/protocol_loader.hpp"

namespace hsc::protocols::test {

inline constexpr const char* kMinimal = R"({
  "format": "hsc-protocol/1", "id": "minimal", "name": "Minimal", "version": "0.1",
  "consent_form_version": "form-7",
  "groups": [{"id": "a", "name": "A", "ratio": 1, "target": 2},
             {"id": "b", "name": "B", "ratio": 3, "target": 6}],
  "sessions": [{"id": "s1", "day_offset": 0, "sets": [{"id": "only", "trials": 4}]}],
  "timing": {"trial_duration_s": 20, "countdown_s": 2, "rest_between_trials_s": 4,
             "rest_between_sets_s": 40}
})";

/// kMinimal with the timing value of `key` replaced by `value` (JSON text).
inline std::string WithTiming(const std::string& key, const std::string& value) {
  std::string text = kMinimal;
  const std::string from = "\"" + key + "\": ";
  const std::size_t at = text.find(from);
  const std::size_t end = text.find_first_of(",}", at + from.size());
  text.replace(at + from.size(), end - at - from.size(), value);
  return text;
}

/// The what() of loading `text` as "p.json", or "(loaded)".
inline std::string LoadError(const std::string& text) {
  try {
    ParseProtocol(text, "p.json");
  } catch (const ProtocolError& e) {
    return e.what();
  }
  return "(loaded)";
}

/// The ProtocolError `read` throws, or nullopt when it reads.
template <typename Read>
std::optional<ProtocolError> RefusalOf(Read read) {
  try {
    read();
  } catch (const ProtocolError& e) {
    return e;
  }
  return std::nullopt;
}

}  // namespace hsc::protocols::test
