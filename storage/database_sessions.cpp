#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "hsc/base/utc_time.hpp"
#include "hsc/storage/audit_log.hpp"
#include "hsc/storage/database.hpp"
#include "hsc/storage/detail/database_rows.hpp"
#include "hsc/storage/device_chunk_codec.hpp"
#include "hsc/storage/record_sql.hpp"
#include "hsc/storage/sqlite_connection.hpp"
#include "hsc/storage/storage_error.hpp"
#include "hsc/storage/trial_store.hpp"

// Sessions (start, end, completing an interrupted one, reads) and the trials of a session with
// their samples.

namespace hsc::storage {

using detail::Event;
using detail::OptionalTime;
using detail::RequireJsonObject;

namespace {

// The setup's columns come from its field table (ARCHITECTURE §5, record_fields.hpp).
std::string SessionColumns() {
  return "session_id, participant_id, session_number, window_start, window_end, started_at, "
         "ended_at, "
         "status, status_reason, operator_name, station, software_version, " +
         ColumnList<SessionSetup>(kSessionSetupFields);
}

std::optional<std::string> OptionalTimeText(const std::optional<UtcTime>& time) {
  if (!time) return std::nullopt;
  return base::FormatUtc(*time);
}

void BindOptionalText(Statement& s, int index, const std::optional<std::string>& text) {
  if (text) {
    s.Bind(index, *text);
  } else {
    s.BindNull(index);
  }
}

SessionRecord ReadSession(const Statement& s) {
  SessionRecord r;
  r.id = s.Int(0);
  r.participant_id = s.Int(1);
  r.session_number = static_cast<int>(s.Int(2));
  r.window_start = OptionalTime(s, 3);
  r.window_end = OptionalTime(s, 4);
  r.started_at = base::ParseUtc(s.Text(5));
  r.ended_at = OptionalTime(s, 6);
  r.status = ParseSessionStatus(s.Text(7));
  r.status_reason = s.Text(8);
  r.operator_name = s.Text(9);
  r.station = s.Text(10);
  r.software_version = s.Text(11);
  ReadFields<SessionSetup>(s, 12, kSessionSetupFields, r.setup);
  return r;
}

}  // namespace

// --- sessions --------------------------------------------------------------------------------

SessionRecord Database::StartSession(const SessionRecord& session, const Actor& actor) {
  if (session.session_number < 1) {
    throw std::invalid_argument("session number " + std::to_string(session.session_number) +
                                " is invalid; expected 1 or more");
  }
  RequireJsonObject(session.setup.extra_json, "session setup extra_json");
  Connection& c = *connection_;
  Transaction transaction(c);
  {
    Statement p(c, "SELECT withdrawn_at FROM participants WHERE participant_id = ?");
    p.Bind(1, session.participant_id);
    if (!p.Step()) {
      throw StorageError("participant " + std::to_string(session.participant_id) +
                         " does not exist; a session needs an enrolled participant");
    }
    if (!p.IsNull(0)) {
      throw StorageError("participant " + std::to_string(session.participant_id) + " withdrew on " +
                         p.Text(0) + "; no new session may start");
    }
  }
  SessionRecord stored = session;
  stored.status = SessionStatus::kRunning;
  stored.ended_at.reset();
  stored.status_reason.clear();
  if (stored.started_at == UtcTime{}) stored.started_at = base::NowUtc();
  Statement insert(c,
                   "INSERT INTO sessions (participant_id, session_number, window_start, "
                   "window_end, started_at, status, operator_name, station, software_version, " +
                       ColumnList<SessionSetup>(kSessionSetupFields) +
                       ") VALUES (?, ?, ?, ?, ?, 'running', ?, ?, ?, " +
                       Placeholders<SessionSetup>(kSessionSetupFields) + ")");
  insert.Bind(1, stored.participant_id).Bind(2, stored.session_number);
  BindOptionalText(insert, 3, OptionalTimeText(stored.window_start));
  BindOptionalText(insert, 4, OptionalTimeText(stored.window_end));
  insert.Bind(5, base::FormatUtc(stored.started_at))
      .Bind(6, stored.operator_name)
      .Bind(7, stored.station)
      .Bind(8, stored.software_version);
  BindFields<SessionSetup>(insert, 9, kSessionSetupFields, stored.setup);
  insert.Run();
  stored.id = c.LastInsertId();
  AuditEvent e = Event(actor, "session start");
  e.at = stored.started_at;
  e.participant_id = stored.participant_id;
  e.session_id = stored.id;
  e.details_json = nlohmann::json{{"session_number", stored.session_number}}.dump();
  storage::AppendEvent(c, e);
  transaction.Commit();
  return stored;
}

void Database::EndSession(std::int64_t session_id, SessionStatus status, const std::string& reason,
                          const Actor& actor) {
  if (status == SessionStatus::kRunning) {
    throw std::invalid_argument(
        "session " + std::to_string(session_id) +
        " cannot end as \"running\"; expected complete, aborted or incomplete");
  }
  if (status != SessionStatus::kComplete && reason.empty()) {
    throw std::invalid_argument("session " + std::to_string(session_id) + " ended " +
                                ToString(status) + " without a reason; expected one");
  }
  Connection& c = *connection_;
  Transaction transaction(c);
  const UtcTime now = base::NowUtc();
  Statement update(c,
                   "UPDATE sessions SET status = ?, status_reason = ?, ended_at = ? "
                   "WHERE session_id = ? AND status = 'running'");
  update.Bind(1, ToString(status))
      .Bind(2, reason)
      .Bind(3, base::FormatUtc(now))
      .Bind(4, session_id);
  update.Run();
  if (c.Changes() != 1) {
    throw StorageError("session " + std::to_string(session_id) + " is unknown or not running");
  }
  AuditEvent e = Event(actor, "session end");
  e.at = now;
  if (!reason.empty()) e.why = reason;
  e.session_id = session_id;
  e.details_json = nlohmann::json{{"status", ToString(status)}}.dump();
  storage::AppendEvent(c, e);
  transaction.Commit();
}

void Database::CompleteInterruptedSession(std::int64_t session_id, const std::string& reason,
                                          const Actor& actor) {
  Connection& c = *connection_;
  Transaction transaction(c);
  const SessionRecord before = GetSession(session_id);
  if (before.status != SessionStatus::kIncomplete && before.status != SessionStatus::kRunning) {
    throw StorageError("session " + std::to_string(session_id) + " is " + ToString(before.status) +
                       "; expected an interrupted one to complete");
  }
  const UtcTime now = base::NowUtc();
  Statement update(c,
                   "UPDATE sessions SET status = 'complete', status_reason = ?, "
                   "ended_at = COALESCE(ended_at, ?) WHERE session_id = ?");
  update.Bind(1, reason).Bind(2, base::FormatUtc(now)).Bind(3, session_id);
  update.Run();
  AuditEvent e = Event(actor, "session end");
  e.at = now;
  e.why = reason;
  e.session_id = session_id;
  e.details_json = nlohmann::json{{"status", "complete"}, {"was", ToString(before.status)}}.dump();
  storage::AppendEvent(c, e);
  transaction.Commit();
}

SessionRecord Database::GetSession(std::int64_t session_id) {
  Statement s(*connection_, "SELECT " + SessionColumns() + " FROM sessions WHERE session_id = ?");
  s.Bind(1, session_id);
  if (!s.Step()) throw StorageError("session " + std::to_string(session_id) + " does not exist");
  return ReadSession(s);
}

std::vector<SessionRecord> Database::ListSessions(std::int64_t participant_id) {
  Statement s(*connection_, "SELECT " + SessionColumns() +
                                " FROM sessions WHERE participant_id = ? "
                                "ORDER BY session_number, started_at, session_id");
  s.Bind(1, participant_id);
  std::vector<SessionRecord> sessions;
  while (s.Step()) sessions.push_back(ReadSession(s));
  return sessions;
}

std::vector<int> Database::CompletedSessionNumbers(std::int64_t participant_id) {
  Statement s(*connection_,
              "SELECT DISTINCT session_number FROM sessions WHERE participant_id = ? AND "
              "status = 'complete' ORDER BY session_number");
  s.Bind(1, participant_id);
  std::vector<int> numbers;
  while (s.Step()) numbers.push_back(static_cast<int>(s.Int(0)));
  return numbers;
}

// --- trials ----------------------------------------------------------------------------------

std::int64_t Database::BeginTrial(const TrialRecord& trial) {
  return trials().Begin(trial);
}

void Database::AppendSamples(std::int64_t trial_id, std::int64_t first_seq,
                             std::span<const SampleRecord> samples, const DeviceSampleChunk* device,
                             std::int64_t device_chunk_index) {
  trials().AppendChunk(trial_id, first_seq, samples, device, device_chunk_index);
}

void Database::EndTrial(std::int64_t trial_id, const TrialOutcome& outcome) {
  trials().Finish(trial_id, outcome, 0, 0);
}

TrialRecord Database::GetTrial(std::int64_t trial_id) {
  auto found = ReadTrials(*connection_, "trial_id = ?1", trial_id);
  if (found.empty()) throw StorageError("trial " + std::to_string(trial_id) + " does not exist");
  return found.front();
}

std::vector<TrialRecord> Database::ListTrialsOfSession(std::int64_t session_id) {
  return ReadTrials(*connection_, "session_id = ?1", session_id);
}

std::vector<TrialRecord> Database::ListTrialsOfParticipant(std::int64_t participant_id) {
  return ReadTrials(*connection_,
                    "session_id IN (SELECT session_id FROM sessions WHERE participant_id = ?1)",
                    participant_id);
}

std::vector<SampleRecord> Database::LoadSamples(std::int64_t trial_id) {
  return ReadSamples(*connection_, trial_id);
}

std::vector<core::DeviceSample> Database::LoadDeviceSamples(std::int64_t trial_id) {
  return ReadDeviceSamples(*connection_, trial_id);
}

SampleReader Database::OpenSampleReader() const {
  auto connection = std::make_unique<Connection>(path_, /*create=*/false);
  connection->Exec("PRAGMA query_only = ON");
  return SampleReader(std::move(connection));
}

SampleReader::SampleReader(std::unique_ptr<Connection> connection)
    : connection_(std::move(connection)) {}
SampleReader::SampleReader(SampleReader&&) noexcept = default;
SampleReader& SampleReader::operator=(SampleReader&&) noexcept = default;
SampleReader::~SampleReader() = default;

std::vector<SampleRecord> SampleReader::LoadSamples(std::int64_t trial_id) {
  return ReadSamples(*connection_, trial_id);
}

std::vector<core::DeviceSample> SampleReader::LoadDeviceSamples(std::int64_t trial_id) {
  return ReadDeviceSamples(*connection_, trial_id);
}

}  // namespace hsc::storage
