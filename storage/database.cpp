#include "hsc/storage/database.hpp"

#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <utility>

#include "hsc/base/sha256.hpp"
#include "hsc/base/utc_time.hpp"
#include "hsc/storage/database_lock.hpp"
#include "hsc/storage/json_object.hpp"
#include "hsc/storage/record_sql.hpp"
#include "hsc/storage/schema.hpp"
#include "hsc/storage/sqlite_connection.hpp"
#include "hsc/storage/storage_error.hpp"
#include "hsc/storage/trial_store.hpp"

namespace hsc::storage {

namespace fs = std::filesystem;

namespace {

constexpr const char* kParticipantColumns =
    "participant_id, study_id, code, sex, age_band, handedness, stratum, group_code, "
    "consent_version, consent_at, withdrawn_at, withdrawal_reason, synthetic_skill, enrolled_at";

// The setup's columns come from its field table (ARCHITECTURE §5, record_fields.hpp).
std::string SessionColumns() {
  return "session_id, participant_id, session_number, window_start, window_end, started_at, "
         "ended_at, "
         "status, status_reason, operator_name, station, software_version, " +
         ColumnList<SessionSetup>(kSessionSetupFields);
}

std::optional<UtcTime> OptionalTime(const Statement& s, int column) {
  if (s.IsNull(column)) return std::nullopt;
  return base::ParseUtc(s.Text(column));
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

ParticipantRecord ReadParticipant(const Statement& s) {
  ParticipantRecord p;
  p.id = s.Int(0);
  p.study_id = s.Int(1);
  p.code = s.Text(2);
  p.sex = s.Text(3);
  p.age_band = s.Text(4);
  p.handedness = s.Text(5);
  p.stratum = s.Text(6);
  p.group_code = s.Text(7);
  p.consent_version = s.Text(8);
  p.consent_at = base::ParseUtc(s.Text(9));
  p.withdrawn_at = OptionalTime(s, 10);
  p.withdrawal_reason = s.Text(11);
  p.synthetic_skill = s.OptionalReal(12);
  p.enrolled_at = base::ParseUtc(s.Text(13));
  return p;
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

StudyRecord ReadStudy(const Statement& s) {
  StudyRecord r;
  r.id = s.Int(0);
  r.code = s.Text(1);
  r.title = s.Text(2);
  r.protocol_json = s.Text(3);
  r.protocol_sha256 = s.Text(4);
  r.allocation_sha256 = s.Text(5);
  r.created_at = base::ParseUtc(s.Text(6));
  return r;
}

void RequireJsonObject(const std::string& text, const std::string& what) {
  if (!IsJsonObject(text)) {
    throw std::invalid_argument(what + " \"" + text.substr(0, 80) + "\" is not a JSON object");
  }
}

void RequireCode(const std::string& code, const std::string& what) {
  const bool ok =
      !code.empty() && code.size() <= 64 && std::all_of(code.begin(), code.end(), [](char c) {
        return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
               c == '-' || c == '_';
      });
  if (!ok) {
    throw std::invalid_argument(what + " \"" + code +
                                "\" is invalid; expected 1 to 64 letters, digits, '-' or '_'");
  }
}

AuditEvent Event(const Actor& actor, std::string what) {
  AuditEvent e;
  e.who = actor.who.empty() ? "hsc" : actor.who;
  e.why = actor.why;
  e.what = std::move(what);
  return e;
}

// Refuses, before SQLite touches it, a file that does not start as an SQLite database: SQLite
// would otherwise be asked to write a WAL header into someone's document.
void RequireSqliteHeader(const fs::path& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw StorageError("cannot read database " + path.string());
  char header[16] = {};
  file.read(header, sizeof header);
  const std::string found(header, static_cast<std::size_t>(file.gcount()));
  static const std::string kMagic("SQLite format 3\0", 16);
  if (found != kMagic) {
    std::string printable;
    for (char c : found) printable.push_back(c >= 32 && c < 127 ? c : '.');
    throw NotADatabaseError("file " + path.string() + " is not an SQLite database (it begins \"" +
                            printable + "\", expected \"SQLite format 3\"); it was left untouched");
  }
}

void CheckPath(const fs::path& path, bool create) {
  std::error_code error;
  if (fs::is_directory(path, error)) {
    throw StorageError("database path " + path.string() +
                       " is a directory; expected a database file");
  }
  const fs::path directory = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  if (!fs::is_directory(directory, error)) {
    throw StorageError("database " + path.string() + ": directory " + directory.string() +
                       " does not exist; expected an existing, writable directory");
  }
  if (::access(directory.c_str(), W_OK) != 0) {
    throw StorageError("database " + path.string() + ": directory " + directory.string() +
                       " is not writable; expected a writable directory (the database keeps its "
                       "journal and lock file beside it)");
  }
  if (fs::exists(path, error)) {
    if (::access(path.c_str(), R_OK | W_OK) != 0) {
      throw StorageError("database " + path.string() + " is not readable and writable");
    }
  } else if (!create) {
    throw StorageError("database " + path.string() + " does not exist");
  }
}

}  // namespace

void ConfigureConnection(Connection& connection) {
  const auto mode = connection.QueryTexts("PRAGMA journal_mode = WAL");
  if (mode.empty() || mode.front() != "wal") {
    throw StorageError("database " + connection.path().string() +
                       " does not accept journal_mode WAL (got \"" +
                       (mode.empty() ? std::string() : mode.front()) + "\")");
  }
  connection.Exec("PRAGMA synchronous = FULL; PRAGMA foreign_keys = ON");
}

namespace {

// A file that is an SQLite database but not a station's (another program's tables, without our
// schema version; or a version without our tables) is refused before anything is written to it.
void RequireStationSchema(const fs::path& path, Connection& connection, int version) {
  std::vector<std::string> tables;
  try {
    tables = connection.QueryTexts(
        "SELECT name FROM sqlite_master WHERE type = 'table' AND name NOT LIKE 'sqlite_%' "
        "ORDER BY name");
  } catch (const StorageError& e) {
    throw NotADatabaseError(
        "database " + path.string() +
        " is corrupt; it was left untouched (its schema cannot be read: " + e.what() + ")");
  }
  const auto has = [&tables](const char* name) {
    return std::find(tables.begin(), tables.end(), name) != tables.end();
  };
  const bool station = has("studies") && has("participants") && has("sessions") && has("trials") &&
                       has("samples") && has("events");
  if ((version == 0 && tables.empty()) || (version > 0 && station)) return;
  std::string found;
  for (std::size_t i = 0; i < tables.size() && i < 5; ++i) {
    found += (i == 0 ? "" : ", ") + tables[i];
  }
  if (tables.size() > 5) found += ", ...";
  throw NotADatabaseError("file " + path.string() + " is an SQLite database but not a station's " +
                          "(schema version " + std::to_string(version) +
                          ", tables: " + (found.empty() ? std::string("none") : found) +
                          "); it was left untouched. Expected a new or empty file, or a station "
                          "database made by `hsc init`");
}

}  // namespace

Database Database::Open(const fs::path& path, const OpenOptions& options) {
  CheckPath(path, options.create);
  auto lock = std::make_unique<DatabaseLock>(path, options.program);
  std::error_code error;
  const bool exists = fs::exists(path, error) && fs::file_size(path, error) > 0;
  if (exists) RequireSqliteHeader(path);
  auto connection = std::make_unique<Connection>(path, options.create);
  if (connection->ReadOnly()) {
    throw StorageError("database " + path.string() + " opened read-only; expected a writable file");
  }
  int version = 0;
  try {
    version = static_cast<int>(connection->QueryInt("PRAGMA user_version"));
  } catch (const StorageError& e) {
    throw NotADatabaseError("file " + path.string() +
                            " is not a usable SQLite database; it was left untouched (" + e.what() +
                            ")");
  }
  if (version > kSchemaVersion) {
    throw SchemaTooNewError("database " + path.string() + " has schema version " +
                                std::to_string(version) + ", newer than version " +
                                std::to_string(kSchemaVersion) +
                                " that this program supports; use a newer program",
                            version, kSchemaVersion);
  }
  if (exists) RequireStationSchema(path, *connection, version);
  if (exists && options.check_integrity) {
    std::vector<std::string> problems;
    try {
      problems = connection->QueryTexts("PRAGMA quick_check(5)");
    } catch (const StorageError& e) {
      problems = {e.what()};
    }
    if (problems.size() != 1 || problems.front() != "ok") {
      throw NotADatabaseError(
          "database " + path.string() + " is corrupt; it was left untouched (quick_check: " +
          (problems.empty() ? std::string("no answer") : problems.front()) + ")");
    }
  }
  ConfigureConnection(*connection);
  if (options.max_page_count) {
    connection->QueryTexts("PRAGMA max_page_count = " + std::to_string(*options.max_page_count));
  }
  Migrate(*connection);
  Database database(path, std::move(lock), std::move(connection));
  database.Recover();
  return database;
}

Database::Database(fs::path path, std::unique_ptr<DatabaseLock> lock,
                   std::unique_ptr<Connection> connection)
    : path_(std::move(path)), lock_(std::move(lock)), connection_(std::move(connection)) {}

Database::Database(Database&&) noexcept = default;
Database& Database::operator=(Database&&) noexcept = default;

Database::~Database() {
  // Statements first, then the connection, then the lock that guarded it.
  trial_store_.reset();
  connection_.reset();
  lock_.reset();
}

TrialStore& Database::trials() {
  if (!trial_store_) trial_store_ = std::make_unique<TrialStore>(*connection_);
  return *trial_store_;
}

int Database::schema_version() const {
  return static_cast<int>(connection_->QueryInt("PRAGMA user_version"));
}

// Recovery files first, then what is still running becomes incomplete. In this order a trial
// whose end was in a file gets that end (complete, aborted) instead of a spurious `incomplete`,
// and a trial that really was interrupted is marked with all its samples in. A file that cannot
// be imported now (a full disk) meets its trial `incomplete` at a later open; its end is still
// applied then, because recovery leaves `ended_at` empty (TrialStore::FinishRecovered).
void Database::Recover() {
  recovery_.files = ImportRecoveryFiles(*connection_, path_);
  recovery_.problems = recovery_.files.problems;
  try {
    MarkInterrupted();
  } catch (const DiskFullError& e) {
    recovery_.trials_made_incomplete.clear();
    recovery_.sessions_made_incomplete.clear();
    recovery_.problems.push_back(std::string(e.what()) +
                                 "; trials and sessions left running stay so until an open "
                                 "with room marks them incomplete");
  }
}

void Database::MarkInterrupted() {
  Connection& c = *connection_;
  Transaction transaction(c);
  const UtcTime now = base::NowUtc();
  {
    Statement running(c, "SELECT trial_id, session_id FROM trials WHERE status = 'running'");
    Statement mark(
        c, "UPDATE trials SET status = 'incomplete', status_reason = ?2 WHERE trial_id = ?1");
    std::vector<std::pair<std::int64_t, std::int64_t>> found;
    while (running.Step()) found.emplace_back(running.Int(0), running.Int(1));
    for (const auto& [trial, session] : found) {
      mark.Bind(1, trial).Bind(
          2, "the program ended during the trial; samples committed before are kept");
      mark.Run();
      AuditEvent e;
      e.at = now;
      e.who = "hsc recovery";
      e.what = "trial incomplete";
      e.why = "found running when the database was opened";
      e.session_id = session;
      e.trial_id = trial;
      storage::AppendEvent(c, e);
      recovery_.trials_made_incomplete.push_back(trial);
    }
  }
  {
    Statement running(c,
                      "SELECT session_id, participant_id FROM sessions WHERE status = 'running'");
    Statement mark(
        c, "UPDATE sessions SET status = 'incomplete', status_reason = ?2 WHERE session_id = ?1");
    std::vector<std::pair<std::int64_t, std::int64_t>> found;
    while (running.Step()) found.emplace_back(running.Int(0), running.Int(1));
    for (const auto& [session, participant] : found) {
      mark.Bind(1, session).Bind(2, "the program ended during the session");
      mark.Run();
      AuditEvent e;
      e.at = now;
      e.who = "hsc recovery";
      e.what = "session incomplete";
      e.why = "found running when the database was opened";
      e.participant_id = participant;
      e.session_id = session;
      storage::AppendEvent(c, e);
      recovery_.sessions_made_incomplete.push_back(session);
    }
  }
  transaction.Commit();
}

// --- studies ---------------------------------------------------------------------------------

StudyRecord Database::CreateStudy(const StudyRecord& study, const Actor& actor) {
  RequireCode(study.code, "study code");
  RequireJsonObject(study.protocol_json, "study " + study.code + " protocol");
  StudyRecord stored = study;
  stored.protocol_sha256 = base::Sha256Hex(study.protocol_json);
  stored.allocation_sha256.clear();
  stored.created_at = study.created_at == UtcTime{} ? base::NowUtc() : study.created_at;
  Connection& c = *connection_;
  Transaction transaction(c);
  {
    Statement exists(c, "SELECT count(*) FROM studies WHERE code = ?");
    exists.Bind(1, study.code);
    exists.Step();
    if (exists.Int(0) != 0) {
      throw StorageError("database " + path_.string() + ": a study with code \"" + study.code +
                         "\" exists already; expected a new code");
    }
  }
  Statement insert(c,
                   "INSERT INTO studies (code, title, protocol_json, protocol_sha256, created_at) "
                   "VALUES (?, ?, ?, ?, ?)");
  insert.Bind(1, stored.code)
      .Bind(2, stored.title)
      .Bind(3, stored.protocol_json)
      .Bind(4, stored.protocol_sha256)
      .Bind(5, base::FormatUtc(stored.created_at));
  insert.Run();
  stored.id = c.LastInsertId();
  AuditEvent e = Event(actor, "study creation");
  e.at = stored.created_at;
  e.study_id = stored.id;
  e.details_json =
      nlohmann::json{{"code", stored.code}, {"protocol_sha256", stored.protocol_sha256}}.dump();
  storage::AppendEvent(c, e);
  transaction.Commit();
  return stored;
}

std::vector<StudyRecord> Database::ListStudies() {
  Statement s(*connection_,
              "SELECT study_id, code, title, protocol_json, protocol_sha256, "
              "coalesce(allocation_sha256, ''), created_at FROM studies ORDER BY study_id");
  std::vector<StudyRecord> studies;
  while (s.Step()) studies.push_back(ReadStudy(s));
  return studies;
}

std::optional<StudyRecord> Database::FindStudy(const std::string& code) {
  Statement s(*connection_,
              "SELECT study_id, code, title, protocol_json, protocol_sha256, "
              "coalesce(allocation_sha256, ''), created_at FROM studies WHERE code = ?");
  s.Bind(1, code);
  if (!s.Step()) return std::nullopt;
  return ReadStudy(s);
}

void Database::ImportAllocationTable(std::int64_t study_id, std::span<const AllocationRow> rows,
                                     const std::string& table_sha256, const Actor& actor) {
  if (rows.empty())
    throw std::invalid_argument("allocation table for study " + std::to_string(study_id) +
                                " is empty; expected rows");
  if (table_sha256.size() != 64) {
    throw std::invalid_argument("allocation table hash \"" + table_sha256 +
                                "\" is not a SHA-256 hex digest (64 hex digits)");
  }
  std::set<std::pair<std::string, std::int64_t>> seen;
  for (const AllocationRow& row : rows) {
    if (row.stratum.empty() || row.group_code.empty() || row.sequence < 1) {
      throw std::invalid_argument(
          "allocation row (stratum \"" + row.stratum + "\", sequence " +
          std::to_string(row.sequence) + ", group \"" + row.group_code +
          "\") is incomplete; expected a stratum, a sequence ≥ 1 and a group");
    }
    if (!seen.emplace(row.stratum, row.sequence).second) {
      throw std::invalid_argument("allocation table repeats stratum \"" + row.stratum +
                                  "\" sequence " + std::to_string(row.sequence));
    }
  }
  Connection& c = *connection_;
  Transaction transaction(c);
  {
    Statement study(c, "SELECT allocation_sha256 FROM studies WHERE study_id = ?");
    study.Bind(1, study_id);
    if (!study.Step())
      throw std::invalid_argument("study " + std::to_string(study_id) + " does not exist");
    if (!study.IsNull(0)) {
      throw std::invalid_argument("study " + std::to_string(study_id) +
                                  " already has an allocation table (sha256 " + study.Text(0) +
                                  "); a table is imported once");
    }
  }
  Statement insert(c,
                   "INSERT INTO allocations (study_id, stratum, sequence, group_code) "
                   "VALUES (?, ?, ?, ?)");
  for (const AllocationRow& row : rows) {
    insert.Bind(1, study_id).Bind(2, row.stratum).Bind(3, row.sequence).Bind(4, row.group_code);
    insert.Run();
  }
  Statement update(c, "UPDATE studies SET allocation_sha256 = ? WHERE study_id = ?");
  update.Bind(1, table_sha256).Bind(2, study_id);
  update.Run();
  AuditEvent e = Event(actor, "allocation import");
  e.study_id = study_id;
  e.details_json = nlohmann::json{{"rows", rows.size()}, {"sha256", table_sha256}}.dump();
  storage::AppendEvent(c, e);
  transaction.Commit();
}

// --- participants ----------------------------------------------------------------------------

ParticipantRecord Database::EnrolParticipant(const ParticipantRecord& participant,
                                             const Actor& actor) {
  RequireCode(participant.code, "participant code");
  if (participant.consent_version.empty()) {
    throw std::invalid_argument("participant " + participant.code +
                                " has no consent version; expected the signed form's version");
  }
  if (participant.stratum.empty()) {
    throw std::invalid_argument("participant " + participant.code + " has no stratum");
  }
  if (participant.synthetic_skill &&
      !(*participant.synthetic_skill >= 0.0 && *participant.synthetic_skill <= 1.0)) {
    throw std::invalid_argument("participant " + participant.code + " synthetic_skill " +
                                std::to_string(*participant.synthetic_skill) +
                                " is outside [0, 1]");
  }
  Connection& c = *connection_;
  Transaction transaction(c);
  {
    Statement used(c, "SELECT count(*) FROM participants WHERE study_id = ? AND code = ?");
    used.Bind(1, participant.study_id).Bind(2, participant.code);
    used.Step();
    if (used.Int(0) != 0) {
      throw std::invalid_argument("participant code \"" + participant.code +
                                  "\" is already enrolled in study " +
                                  std::to_string(participant.study_id));
    }
  }
  // The one row this enrolment may see: the lowest unrevealed sequence of the stratum.
  Statement next(c,
                 "SELECT sequence, group_code FROM allocations WHERE study_id = ? AND stratum = ? "
                 "AND participant_id IS NULL ORDER BY sequence LIMIT 1");
  next.Bind(1, participant.study_id).Bind(2, participant.stratum);
  if (!next.Step()) {
    throw StorageError("study " + std::to_string(participant.study_id) +
                       " has no unrevealed allocation left for stratum \"" + participant.stratum +
                       "\" (no table imported, or the stratum is exhausted)");
  }
  AllocationReveal reveal{participant.stratum, next.Int(0), next.Text(1), base::NowUtc()};
  next.Reset();

  ParticipantRecord stored = participant;
  stored.group_code = reveal.group_code;
  stored.enrolled_at =
      participant.enrolled_at == UtcTime{} ? reveal.revealed_at : participant.enrolled_at;
  if (stored.consent_at == UtcTime{}) stored.consent_at = stored.enrolled_at;
  stored.withdrawn_at.reset();
  stored.withdrawal_reason.clear();
  Statement insert(c,
                   "INSERT INTO participants (study_id, code, sex, age_band, handedness, stratum, "
                   "group_code, consent_version, consent_at, synthetic_skill, enrolled_at) "
                   "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  insert.Bind(1, stored.study_id)
      .Bind(2, stored.code)
      .Bind(3, stored.sex)
      .Bind(4, stored.age_band)
      .Bind(5, stored.handedness)
      .Bind(6, stored.stratum)
      .Bind(7, stored.group_code)
      .Bind(8, stored.consent_version)
      .Bind(9, base::FormatUtc(stored.consent_at))
      .Bind(10, stored.synthetic_skill)
      .Bind(11, base::FormatUtc(stored.enrolled_at));
  insert.Run();
  stored.id = c.LastInsertId();
  Statement mark(c,
                 "UPDATE allocations SET participant_id = ?, revealed_at = ? WHERE study_id = ? "
                 "AND stratum = ? AND sequence = ? AND participant_id IS NULL");
  mark.Bind(1, stored.id)
      .Bind(2, base::FormatUtc(reveal.revealed_at))
      .Bind(3, stored.study_id)
      .Bind(4, reveal.stratum)
      .Bind(5, reveal.sequence);
  mark.Run();

  AuditEvent enrolment = Event(actor, "enrolment");
  enrolment.at = stored.enrolled_at;
  enrolment.study_id = stored.study_id;
  enrolment.participant_id = stored.id;
  enrolment.details_json =
      nlohmann::json{{"code", stored.code}, {"stratum", stored.stratum}}.dump();
  storage::AppendEvent(c, enrolment);
  AuditEvent consent = Event(actor, "consent");
  consent.at = stored.consent_at;
  consent.study_id = stored.study_id;
  consent.participant_id = stored.id;
  consent.details_json = nlohmann::json{{"version", stored.consent_version}}.dump();
  storage::AppendEvent(c, consent);
  AuditEvent revealed = Event(actor, "allocation reveal");
  revealed.at = reveal.revealed_at;
  revealed.study_id = stored.study_id;
  revealed.participant_id = stored.id;
  revealed.details_json = nlohmann::json{
      {"stratum", reveal.stratum},
      {"sequence", reveal.sequence},
      {"group",
       reveal.group_code}}.dump();
  storage::AppendEvent(c, revealed);
  transaction.Commit();
  return stored;
}

void Database::WithdrawParticipant(std::int64_t participant_id, UtcTime when,
                                   const std::string& reason, const Actor& actor) {
  if (reason.empty()) {
    throw std::invalid_argument("withdrawal of participant " + std::to_string(participant_id) +
                                " has no reason; expected one (e.g. \"participant's wish\")");
  }
  Connection& c = *connection_;
  Transaction transaction(c);
  Statement update(c,
                   "UPDATE participants SET withdrawn_at = ?, withdrawal_reason = ? "
                   "WHERE participant_id = ? AND withdrawn_at IS NULL");
  const UtcTime at = when == UtcTime{} ? base::NowUtc() : when;
  update.Bind(1, base::FormatUtc(at)).Bind(2, reason).Bind(3, participant_id);
  update.Run();
  if (c.Changes() != 1) {
    throw StorageError("participant " + std::to_string(participant_id) +
                       " is unknown or already withdrawn");
  }
  AuditEvent e = Event(actor, "withdrawal");
  e.at = at;
  e.why = reason;
  e.participant_id = participant_id;
  storage::AppendEvent(c, e);
  transaction.Commit();
}

std::vector<ParticipantRecord> Database::ListParticipants(std::int64_t study_id) {
  Statement s(*connection_, std::string("SELECT ") + kParticipantColumns +
                                " FROM participants WHERE study_id = ? ORDER BY participant_id");
  s.Bind(1, study_id);
  std::vector<ParticipantRecord> participants;
  while (s.Step()) participants.push_back(ReadParticipant(s));
  return participants;
}

std::optional<ParticipantRecord> Database::FindParticipant(std::int64_t study_id,
                                                           const std::string& code) {
  Statement s(*connection_, std::string("SELECT ") + kParticipantColumns +
                                " FROM participants WHERE study_id = ? AND code = ?");
  s.Bind(1, study_id).Bind(2, code);
  if (!s.Step()) return std::nullopt;
  return ReadParticipant(s);
}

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

std::vector<DeviceSample> Database::LoadDeviceSamples(std::int64_t trial_id) {
  std::vector<DeviceSample> samples;
  for (const DeviceSampleChunk& chunk : ReadDeviceChunks(*connection_, trial_id)) {
    const auto decoded = DecodeDeviceChunk(chunk);
    samples.insert(samples.end(), decoded.begin(), decoded.end());
  }
  return samples;
}

// --- audit log -------------------------------------------------------------------------------

std::int64_t Database::AppendEvent(const AuditEvent& event) {
  return storage::AppendEvent(*connection_, event);
}

std::vector<AuditEvent> Database::ListEvents(const EventFilter& filter) {
  return ReadEvents(*connection_, filter);
}

// --- maintenance -----------------------------------------------------------------------------

std::vector<std::string> Database::IntegrityCheck() {
  return connection_->QueryTexts("PRAGMA integrity_check");
}

void Database::SetMaxPageCount(std::int64_t pages) {
  connection_->QueryTexts("PRAGMA max_page_count = " + std::to_string(pages));
}

}  // namespace hsc::storage
