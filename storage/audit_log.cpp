#include "hsc/storage/audit_log.hpp"

#include <nlohmann/json.hpp>
#include <stdexcept>

#include "hsc/base/utc_time.hpp"
#include "hsc/storage/sqlite_connection.hpp"

namespace hsc::storage {

std::int64_t AppendEvent(Connection& connection, AuditEvent event) {
  if (event.who.empty())
    throw std::invalid_argument("audit event \"" + event.what +
                                "\" has no author (who); expected a name");
  if (event.what.empty())
    throw std::invalid_argument("audit event by \"" + event.who +
                                "\" says nothing (what); expected a kind");
  const auto details = nlohmann::json::parse(event.details_json, nullptr, false);
  if (details.is_discarded() || !details.is_object()) {
    throw std::invalid_argument("audit event \"" + event.what + "\" details \"" +
                                event.details_json + "\" is not a JSON object");
  }
  if (event.at == UtcTime{}) event.at = base::NowUtc();
  Statement insert(connection,
                   "INSERT INTO events (at, who, what, why, study_id, participant_id, session_id, "
                   "trial_id, details_json) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)");
  insert.Bind(1, base::FormatUtc(event.at))
      .Bind(2, event.who)
      .Bind(3, event.what)
      .Bind(4, event.why)
      .Bind(5, event.study_id)
      .Bind(6, event.participant_id)
      .Bind(7, event.session_id)
      .Bind(8, event.trial_id)
      .Bind(9, details.dump());
  insert.Run();
  return connection.LastInsertId();
}

std::vector<AuditEvent> ReadEvents(Connection& connection, const EventFilter& filter) {
  Statement select(connection,
                   "SELECT event_id, at, who, what, why, study_id, participant_id, session_id, "
                   "trial_id, details_json FROM events WHERE (?1 IS NULL OR study_id = ?1) AND "
                   "(?2 IS NULL OR participant_id = ?2) AND (?3 IS NULL OR session_id = ?3) AND "
                   "(?4 IS NULL OR trial_id = ?4) AND (?5 = '' OR what = ?5) ORDER BY event_id");
  select.Bind(1, filter.study_id)
      .Bind(2, filter.participant_id)
      .Bind(3, filter.session_id)
      .Bind(4, filter.trial_id)
      .Bind(5, filter.what);
  std::vector<AuditEvent> events;
  while (select.Step()) {
    AuditEvent& e = events.emplace_back();
    e.id = select.Int(0);
    e.at = base::ParseUtc(select.Text(1));
    e.who = select.Text(2);
    e.what = select.Text(3);
    e.why = select.Text(4);
    e.study_id = select.OptionalInt(5);
    e.participant_id = select.OptionalInt(6);
    e.session_id = select.OptionalInt(7);
    e.trial_id = select.OptionalInt(8);
    e.details_json = select.Text(9);
  }
  return events;
}

}  // namespace hsc::storage
