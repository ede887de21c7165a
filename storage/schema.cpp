#include "hsc/storage/schema.hpp"

#include <cstdio>
#include <cstdlib>
#include <string>

#include "hsc/storage/record_sql.hpp"
#include "hsc/storage/sqlite_connection.hpp"
#include "hsc/storage/storage_error.hpp"

namespace hsc::storage {

namespace {

// The tables whose columns are records (sessions' setup, trials, samples) take their column
// definitions from the field tables (ARCHITECTURE §5, storage/record_fields.hpp): a field's
// column is created by the migration to its `since` version, with CREATE TABLE when the table
// is new then and ALTER TABLE ADD COLUMN after. What the migrations write is frozen: a database
// made by these steps has the very schema text and columns of every earlier program (tested).

constexpr std::string_view kVersion1Head = R"sql(
CREATE TABLE studies (
  study_id          INTEGER PRIMARY KEY,
  code              TEXT NOT NULL UNIQUE,
  title             TEXT NOT NULL,
  protocol_json     TEXT NOT NULL,
  protocol_sha256   TEXT NOT NULL,
  allocation_sha256 TEXT,
  created_at        TEXT NOT NULL
);
CREATE TABLE participants (
  participant_id    INTEGER PRIMARY KEY,
  study_id          INTEGER NOT NULL REFERENCES studies(study_id),
  code              TEXT NOT NULL,
  sex               TEXT NOT NULL,
  age_band          TEXT NOT NULL,
  handedness        TEXT NOT NULL,
  stratum           TEXT NOT NULL,
  group_code        TEXT,
  consent_version   TEXT NOT NULL,
  consent_at        TEXT NOT NULL,
  withdrawn_at      TEXT,
  withdrawal_reason TEXT,
  enrolled_at       TEXT NOT NULL,
  UNIQUE (study_id, code)
);
-- Concealed allocation rows: read one at a time, at enrolment, and never listed.
CREATE TABLE allocations (
  study_id       INTEGER NOT NULL REFERENCES studies(study_id),
  stratum        TEXT NOT NULL,
  sequence       INTEGER NOT NULL,
  group_code     TEXT NOT NULL,
  participant_id INTEGER REFERENCES participants(participant_id),
  revealed_at    TEXT,
  PRIMARY KEY (study_id, stratum, sequence)
);
CREATE TRIGGER allocations_no_delete BEFORE DELETE ON allocations
BEGIN SELECT RAISE(ABORT, 'allocations are permanent: DELETE refused'); END;
CREATE TRIGGER allocations_reveal_once BEFORE UPDATE ON allocations
WHEN OLD.participant_id IS NOT NULL
BEGIN SELECT RAISE(ABORT, 'a revealed allocation is permanent: UPDATE refused'); END;
CREATE TABLE sessions (
  session_id       INTEGER PRIMARY KEY,
  participant_id   INTEGER NOT NULL REFERENCES participants(participant_id),
  session_number   INTEGER NOT NULL,
  window_start     TEXT,
  window_end       TEXT,
  started_at       TEXT NOT NULL,
  ended_at         TEXT,
  status           TEXT NOT NULL
                   CHECK (status IN ('running', 'complete', 'aborted', 'incomplete')),
  status_reason    TEXT NOT NULL DEFAULT '',
  operator_name    TEXT NOT NULL,
  station          TEXT NOT NULL,
  software_version TEXT NOT NULL,
)sql";

// Column widths of the CREATE TABLE texts, as the first version wrote them.
constexpr std::size_t kSessionsWidth = 16;
constexpr std::size_t kTrialsWidth = 18;
constexpr std::size_t kSamplesWidth = 15;

constexpr std::string_view kVersion1Tail = R"sql(
CREATE TABLE events (
  event_id       INTEGER PRIMARY KEY,
  at             TEXT NOT NULL,
  who            TEXT NOT NULL,
  what           TEXT NOT NULL,
  why            TEXT NOT NULL DEFAULT '',
  study_id       INTEGER,
  participant_id INTEGER,
  session_id     INTEGER,
  trial_id       INTEGER,
  details_json   TEXT NOT NULL DEFAULT '{}'
);
CREATE TRIGGER events_no_update BEFORE UPDATE ON events
BEGIN SELECT RAISE(ABORT, 'events is an append-only audit log: UPDATE refused'); END;
CREATE TRIGGER events_no_delete BEFORE DELETE ON events
BEGIN SELECT RAISE(ABORT, 'events is an append-only audit log: DELETE refused'); END;
)sql";

// The samples table as version `version` creates it.
std::string SamplesTable(int version) {
  std::string sql = "CREATE TABLE samples (\n";
  sql += "  trial_id        INTEGER NOT NULL REFERENCES trials(trial_id),\n";
  sql += "  seq             INTEGER NOT NULL,\n";
  sql += ColumnDefinitions<SampleRecord>(kSampleFields, version, kSamplesWidth);
  sql += ",\n  PRIMARY KEY (trial_id, seq)\n) WITHOUT ROWID;";
  return sql;
}

std::string Version1() {
  std::string sql(kVersion1Head);
  sql += ColumnDefinitions<SessionSetup>(kSessionSetupFields, 1, kSessionsWidth);
  sql +=
      "\n);\nCREATE INDEX sessions_by_participant ON sessions(participant_id, session_number);\n";
  sql += "CREATE TABLE trials (\n";
  sql += ColumnDefinitions<TrialRecord>(kTrialFields, 1, kTrialsWidth);
  sql += ",\n  UNIQUE (" + ColumnList<TrialRecord>(kTrialKeyFields) + ")\n);\n";
  sql += "CREATE INDEX trials_by_status ON trials(status);\n";
  sql += SamplesTable(1);
  sql += kVersion1Tail;
  return sql;
}

constexpr std::string_view kVersion2Device = R"sql(CREATE TABLE device_samples (
  trial_id INTEGER NOT NULL REFERENCES trials(trial_id),
  chunk    INTEGER NOT NULL,
  t0_s     REAL NOT NULL,
  count    INTEGER NOT NULL,
  encoding TEXT NOT NULL CHECK (encoding IN ('f32le', 'zlib-f32le')),
  data     BLOB NOT NULL,
  PRIMARY KEY (trial_id, chunk)
) WITHOUT ROWID;
)sql";

std::string Version2() {
  std::string sql = "\nALTER TABLE participants ADD COLUMN synthetic_skill REAL;\n";
  sql += AddedColumns<SessionSetup>("sessions", kSessionSetupFields, 2);
  sql += AddedColumns<TrialRecord>("trials", kTrialFields, 2);
  sql += AddedColumns<SampleRecord>("samples", kSampleFields, 2);
  sql += kVersion2Device;
  return sql;
}

// Version 3 stores the shadow criterion's rejected actions. A trial stored before had it only
// where it is derivable: with an applied criterion beside the shadow, both judged every sample
// of the trial, so the shadow's actions are the trial's `actions` and its rejections
// shadow_pra × actions (a whole number, rounded off its floating-point quotient). With no
// applied criterion `actions` is 0 and the shadow's own count of actions was never stored: the
// column stays NULL there, as it does without a shadow criterion.
constexpr std::string_view kVersion3Backfill = R"sql(UPDATE trials
  SET shadow_rejected_actions = round(shadow_pra * actions)
  WHERE shadow_pra IS NOT NULL AND pra IS NOT NULL AND actions IS NOT NULL;
)sql";

std::string Version3() {
  std::string sql = "\n" + AddedColumns<TrialRecord>("trials", kTrialFields, 3);
  sql += kVersion3Backfill;
  return sql;
}

// Version 4 lets samples.u_c_m_s2 be NULL: the controller runs only in a tick whose decision uses
// it (core/filter/shared_control.hpp). SQLite cannot drop a NOT NULL constraint in place, so the
// table is made again and the rows copied (SQLite's documented way to change a table's
// definition, done inside the step's transaction: a failure leaves version 3 as it was). Every
// stored value is kept; nothing refers to samples, and it has no index besides its key.
std::string Version4() {
  std::string sql = "\nALTER TABLE samples RENAME TO samples_v3;\n";
  sql += SamplesTable(4);
  sql += "\nINSERT INTO samples SELECT * FROM samples_v3;\nDROP TABLE samples_v3;\n";
  return sql;
}

}  // namespace

std::string MigrationSql(int to) {
  switch (to) {
    case 1:
      return Version1();
    case 2:
      return Version2();
    case 3:
      return Version3();
    case 4:
      return Version4();
    default:
      std::fprintf(stderr, "MigrationSql: no migration to schema version %d\n", to);
      std::abort();
  }
}

void Migrate(Connection& connection, int target) {
  if (target < 1 || target > kSchemaVersion) {
    std::fprintf(stderr, "Migrate: target version %d outside 1..%d\n", target, kSchemaVersion);
    std::abort();
  }
  const int found = static_cast<int>(connection.QueryInt("PRAGMA user_version"));
  if (found > target) {
    throw SchemaTooNewError("database " + connection.path().string() + " has schema version " +
                                std::to_string(found) + ", newer than version " +
                                std::to_string(target) +
                                " that this program supports; use a newer program",
                            found, target);
  }
  for (int to = found + 1; to <= target; ++to) {
    Transaction transaction(connection);
    connection.Exec(MigrationSql(to));
    connection.Exec("PRAGMA user_version = " + std::to_string(to));
    transaction.Commit();
  }
}

}  // namespace hsc::storage
