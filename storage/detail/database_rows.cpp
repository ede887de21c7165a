#include "hsc/storage/detail/database_rows.hpp"

#include <stdexcept>
#include <utility>

#include "hsc/storage/json_object.hpp"

namespace hsc::storage::detail {

std::optional<UtcTime> OptionalTime(const Statement& s, int column) {
  if (s.IsNull(column)) return std::nullopt;
  return base::ParseUtc(s.Text(column));
}

void RequireJsonObject(const std::string& text, const std::string& what) {
  if (!IsJsonObject(text)) {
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
