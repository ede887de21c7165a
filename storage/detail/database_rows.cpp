#include "hsc/storage/detail/database_rows.hpp"

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <utility>

namespace hsc::storage::detail {

std::optional<UtcTime> OptionalTime(const Statement& s, int column) {
  if (s.IsNull(column)) return std::nullopt;
  return ParseUtc(s.Text(column));
}

void RequireJsonObject(const std::string& text, const std::string& what) {
  const auto value = nlohmann::json::parse(text, nullptr, false);
  if (value.is_discarded() || !value.is_object()) {
    throw std::invalid_argument(what + " \"" + text.substr(0, 80) + "\" is not a JSON object");
  }
}

AuditEvent Event(const Actor& actor, std::string what) {
  AuditEvent e;
  e.who = actor.who.empty() ? "hsc" : actor.who;
  e.why = actor.why;
  e.what = std::move(what);
  return e;
}

}  // namespace hsc::storage::detail
