#include "hsc/storage/schema.hpp"

#include <gtest/gtest.h>

#include <iterator>
#include <string>
#include <vector>

#include "hsc/storage/database.hpp"
#include "hsc/storage/sqlite_connection.hpp"
#include "hsc/storage/storage_error.hpp"
#include "hsc/tests/support/temp_dir.hpp"

namespace hsc::storage {
namespace {

using hsc::test::TempDir;

std::vector<std::string> Tables(Connection& c) {
  return c.QueryTexts("SELECT name FROM sqlite_master WHERE type = 'table' ORDER BY name");
}

std::vector<std::string> Columns(Connection& c, const std::string& table) {
  return c.QueryTexts("SELECT name FROM pragma_table_info('" + table + "') ORDER BY cid");
}

bool Has(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

// The migrations as they were written by hand before the record columns came from the field
// tables: test data for the comparison below only, never run by the program.
constexpr std::string_view kFrozenVersion1 = R"sql(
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
  arm_mass_kg      REAL,
  shoulder_x_m     REAL,
  shoulder_y_m     REAL,
  shoulder_z_m     REAL,
  limit_left_m     REAL,
  limit_right_m    REAL,
  k_cart           REAL,
  setup_json       TEXT NOT NULL DEFAULT '{}'
);
CREATE INDEX sessions_by_participant ON sessions(participant_id, session_number);
CREATE TABLE trials (
  trial_id           INTEGER PRIMARY KEY,
  session_id         INTEGER NOT NULL REFERENCES sessions(session_id),
  set_number         INTEGER NOT NULL,
  trial_number       INTEGER NOT NULL,
  attempt            INTEGER NOT NULL,
  assistance         TEXT NOT NULL,
  shadow_criterion   TEXT NOT NULL DEFAULT '',
  parameters_json    TEXT NOT NULL,
  started_at         TEXT NOT NULL,
  ended_at           TEXT,
  status             TEXT NOT NULL
                     CHECK (status IN ('running', 'complete', 'aborted', 'incomplete')),
  status_reason      TEXT NOT NULL DEFAULT '',
  success            REAL,
  time_to_success_s  REAL,
  balance_time_s     REAL,
  rms_error          REAL,
  ergodic_metric     REAL,
  pra                REAL,
  shadow_pra         REAL,
  actions            REAL,
  rejected_actions   REAL,
  ticks              REAL,
  tick_period_mean_s REAL,
  tick_jitter_p99_s  REAL,
  tick_jitter_max_s  REAL,
  overruns           REAL,
  device_round_trip_p99_s REAL,
  UNIQUE (session_id, set_number, trial_number, attempt)
);
CREATE INDEX trials_by_status ON trials(status);
CREATE TABLE samples (
  trial_id        INTEGER NOT NULL REFERENCES trials(trial_id),
  seq             INTEGER NOT NULL,
  t_s             REAL NOT NULL,
  theta_rad       REAL NOT NULL,
  theta_dot_rad_s REAL NOT NULL,
  x_c_m           REAL NOT NULL,
  x_c_dot_m_s     REAL NOT NULL,
  u_user_m_s2     REAL NOT NULL,
  u_c_m_s2        REAL NOT NULL,
  u_applied_m_s2  REAL NOT NULL,
  accepted        INTEGER NOT NULL,
  criterion_value REAL,
  shadow_accepted INTEGER,
  shadow_value    REAL,
  handle_force_n  REAL NOT NULL,
  PRIMARY KEY (trial_id, seq)
) WITHOUT ROWID;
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

constexpr std::string_view kFrozenVersion2 = R"sql(
ALTER TABLE participants ADD COLUMN synthetic_skill REAL;
ALTER TABLE trials ADD COLUMN samples_dropped INTEGER NOT NULL DEFAULT 0;
ALTER TABLE trials ADD COLUMN device_samples_dropped INTEGER NOT NULL DEFAULT 0;
CREATE TABLE device_samples (
  trial_id INTEGER NOT NULL REFERENCES trials(trial_id),
  chunk    INTEGER NOT NULL,
  t0_s     REAL NOT NULL,
  count    INTEGER NOT NULL,
  encoding TEXT NOT NULL CHECK (encoding IN ('f32le', 'zlib-f32le')),
  data     BLOB NOT NULL,
  PRIMARY KEY (trial_id, chunk)
) WITHOUT ROWID;
)sql";

constexpr std::string_view kFrozenVersion3 = R"sql(
ALTER TABLE trials ADD COLUMN shadow_rejected_actions REAL;
UPDATE trials
  SET shadow_rejected_actions = round(shadow_pra * actions)
  WHERE shadow_pra IS NOT NULL AND pra IS NOT NULL AND actions IS NOT NULL;
)sql";

constexpr std::string_view kFrozenVersion4 = R"sql(
ALTER TABLE samples RENAME TO samples_v3;
CREATE TABLE samples (
  trial_id        INTEGER NOT NULL REFERENCES trials(trial_id),
  seq             INTEGER NOT NULL,
  t_s             REAL NOT NULL,
  theta_rad       REAL NOT NULL,
  theta_dot_rad_s REAL NOT NULL,
  x_c_m           REAL NOT NULL,
  x_c_dot_m_s     REAL NOT NULL,
  u_user_m_s2     REAL NOT NULL,
  u_c_m_s2        REAL,
  u_applied_m_s2  REAL NOT NULL,
  accepted        INTEGER NOT NULL,
  criterion_value REAL,
  shadow_accepted INTEGER,
  shadow_value    REAL,
  handle_force_n  REAL NOT NULL,
  PRIMARY KEY (trial_id, seq)
) WITHOUT ROWID;
INSERT INTO samples SELECT * FROM samples_v3;
DROP TABLE samples_v3;
)sql";

// A study, a participant and a session 1 as every version since 1 stores them (ids 1), for the
// migration tests' trials and samples.
constexpr const char* kStudyParticipantAndSession = R"sql(
      INSERT INTO studies VALUES (1, 's', 't', '{}', 'abc', NULL, '2026-01-01T00:00:00.000Z');
      INSERT INTO participants (participant_id, study_id, code, sex, age_band, handedness, stratum,
        group_code, consent_version, consent_at, enrolled_at)
        VALUES (1, 1, 'P1', 'F', '18-29', 'right', 'all', 'control', 'v1',
                '2026-01-01T00:00:00.000Z', '2026-01-01T00:00:00.000Z');
      INSERT INTO sessions (session_id, participant_id, session_number, started_at, status,
        operator_name, station, software_version)
        VALUES (1, 1, 1, '2026-01-02T00:00:00.000Z', 'complete', 'op', 'st', '0.0.1');
)sql";

// Every schema object's text as sqlite keeps it, and every column as PRAGMA table_info reports
// it (cid, name, type, notnull, default, pk), one line each.
std::vector<std::string> SchemaOf(Connection& c) {
  std::vector<std::string> lines = c.QueryTexts(
      "SELECT type || ' ' || name || ' ON ' || tbl_name || ': ' || coalesce(sql, '') "
      "FROM sqlite_master ORDER BY type, name");
  for (const std::string& table : Tables(c)) {
    for (const std::string& column :
         c.QueryTexts("SELECT cid || ' ' || name || ' ' || type || ' ' || \"notnull\" || ' ' || "
                      "coalesce(dflt_value, 'NULL') || ' ' || pk FROM pragma_table_info('" +
                      table + "') ORDER BY cid")) {
      lines.push_back(table + ": " + column);
    }
  }
  return lines;
}

TEST(Schema, MigrationToVersion1FromAnEmptyFileCreatesTheCoreTables) {
  TempDir dir("hsc-storage");
  Connection c(dir / "hsc.db", true);
  Migrate(c, 1);
  EXPECT_EQ(c.QueryInt("PRAGMA user_version"), 1);
  EXPECT_EQ(Tables(c), (std::vector<std::string>{"allocations", "events", "participants", "samples",
                                                 "sessions", "studies", "trials"}));
  EXPECT_FALSE(Has(Columns(c, "participants"), "synthetic_skill"));
}

TEST(Schema, MigrationToVersion2FromVersion1KeepsEveryRowAndAddsTheNewColumns) {
  TempDir dir("hsc-storage");
  {
    Connection c(dir / "hsc.db", true);
    Migrate(c, 1);
    // Data as a version-1 program wrote it.
    c.Exec(kStudyParticipantAndSession);
    c.Exec(R"sql(
      INSERT INTO trials (trial_id, session_id, set_number, trial_number, attempt, assistance,
        parameters_json, started_at, status, success, time_to_success_s, balance_time_s,
        rms_error, ergodic_metric, pra, shadow_pra, actions, rejected_actions)
        VALUES (1, 1, 1, 1, 1, 'none', '{}', '2026-01-02T00:01:00.000Z', 'complete', 0.0, 30.0,
                0.0, 0.61, 0.02, NULL, NULL, 0.0, NULL);
      INSERT INTO samples VALUES (1, 0, 0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 1, NULL, NULL, NULL, 2.5);
      INSERT INTO events (at, who, what) VALUES ('2026-01-01T00:00:00.000Z', 'op', 'study creation');
    )sql");
  }
  Database db = Database::Open(dir / "hsc.db");
  EXPECT_EQ(db.schema_version(), kSchemaVersion);
  Connection& c = db.connection();
  EXPECT_TRUE(Has(Tables(c), "device_samples"));
  EXPECT_TRUE(Has(Columns(c, "participants"), "synthetic_skill"));
  EXPECT_TRUE(Has(Columns(c, "trials"), "samples_dropped"));
  const TrialRecord trial = db.GetTrial(1);
  ASSERT_TRUE(trial.metrics);
  EXPECT_EQ(trial.metrics->rms_error, 0.61);
  EXPECT_FALSE(trial.metrics->rejected_actions);
  EXPECT_EQ(trial.samples_dropped, 0);
  EXPECT_EQ(db.LoadSamples(1).at(0).handle_force_n, 2.5);
  EXPECT_FALSE(db.FindParticipant(1, "P1")->synthetic_skill);
  EXPECT_EQ(db.ListEvents().size(), 1u);
  EXPECT_TRUE(db.LoadDeviceSamples(1).empty());
}

// The shadow's rejected actions of the trials stored before version 3: derived where an
// applied criterion judged the same samples (its actions are the shadow's), NULL where they
// cannot be known (a shadow without an applied criterion), without a shadow, or without metrics.
TEST(Schema, MigrationToVersion3FromVersion2FillsInTheShadowsRejectedActionsWhereDerivable) {
  TempDir dir("hsc-storage");
  {
    Connection c(dir / "hsc.db", true);
    Migrate(c, 2);
    // Trials as a version-2 program stored them: 1 MIG applied with an OCIP shadow (the shadow
    // rejected 67 of its 180 actions), 2 unassisted with a MIG shadow, 3 MIG without a shadow,
    // 4 aborted before its metrics.
    c.Exec(kStudyParticipantAndSession);
    c.Exec(R"sql(
      INSERT INTO trials (trial_id, session_id, set_number, trial_number, attempt, assistance,
        shadow_criterion, parameters_json, started_at, status, success, time_to_success_s,
        balance_time_s, rms_error, ergodic_metric, pra, shadow_pra, actions, rejected_actions)
        VALUES
        (1, 1, 1, 1, 1, 'mig', 'ocip', '{}', '2026-01-02T00:01:00.000Z', 'complete', 1.0, 7.5,
         3.0, 0.4, 0.01, 0.25, 67.0 / 180.0, 180.0, 45.0),
        (2, 1, 1, 2, 1, 'none', 'mig', '{}', '2026-01-02T00:02:00.000Z', 'complete', 0.0, 30.0,
         0.0, 0.7, 0.02, NULL, 0.125, 0.0, NULL),
        (3, 1, 1, 3, 1, 'mig', '', '{}', '2026-01-02T00:03:00.000Z', 'complete', 1.0, 9.0,
         2.0, 0.5, 0.01, 0.5, NULL, 10.0, 5.0);
      INSERT INTO trials (trial_id, session_id, set_number, trial_number, attempt, assistance,
        parameters_json, started_at, ended_at, status, status_reason)
        VALUES (4, 1, 1, 4, 1, 'mig', '{}', '2026-01-02T00:04:00.000Z',
                '2026-01-02T00:04:10.000Z', 'aborted', 'e-stop');
    )sql");
  }
  Database db = Database::Open(dir / "hsc.db");
  EXPECT_EQ(db.schema_version(), kSchemaVersion);
  Connection& c = db.connection();
  EXPECT_EQ(c.QueryTexts("SELECT coalesce(shadow_rejected_actions, 'NULL') FROM trials ORDER BY "
                         "trial_id"),
            (std::vector<std::string>{"67.0", "NULL", "NULL", "NULL"}));
  const TrialRecord both = db.GetTrial(1);
  ASSERT_TRUE(both.metrics);
  EXPECT_EQ(both.metrics->shadow_rejected_actions, 67);
  EXPECT_EQ(both.metrics->rejected_actions, 45);
  EXPECT_EQ(both.metrics->actions, 180);
  const TrialRecord shadow_only = db.GetTrial(2);
  ASSERT_TRUE(shadow_only.metrics);
  EXPECT_EQ(shadow_only.metrics->shadow_pra, 0.125);
  EXPECT_FALSE(shadow_only.metrics->shadow_rejected_actions) << "not derivable: not recorded";
  const TrialRecord no_shadow = db.GetTrial(3);
  ASSERT_TRUE(no_shadow.metrics);
  EXPECT_FALSE(no_shadow.metrics->shadow_rejected_actions);
  EXPECT_FALSE(db.GetTrial(4).metrics);
}

// Version 4 makes the samples table again so that u_c may be NULL: every row a version-3 program
// stored comes through with every value, and the new rows may leave u_c empty.
TEST(Schema, MigrationToVersion4FromVersion3KeepsEverySampleAndLetsTheControllersInputBeEmpty) {
  TempDir dir("hsc-storage");
  const std::string columns =
      "trial_id || ' ' || seq || ' ' || t_s || ' ' || theta_rad || ' ' || theta_dot_rad_s || ' ' "
      "|| x_c_m || ' ' || x_c_dot_m_s || ' ' || u_user_m_s2 || ' ' || "
      "coalesce(u_c_m_s2, 'NULL') || ' ' || u_applied_m_s2 || ' ' || accepted || ' ' || "
      "coalesce(criterion_value, 'NULL') || ' ' || coalesce(shadow_accepted, 'NULL') || ' ' || "
      "coalesce(shadow_value, 'NULL') || ' ' || handle_force_n";
  std::vector<std::string> before;
  {
    Connection c(dir / "hsc.db", true);
    Migrate(c, 3);
    c.Exec(kStudyParticipantAndSession);
    c.Exec(R"sql(
      INSERT INTO trials (trial_id, session_id, set_number, trial_number, attempt, assistance,
        parameters_json, started_at, status)
        VALUES (1, 1, 1, 1, 1, 'mig', '{}', '2026-01-02T00:01:00.000Z', 'complete');
      INSERT INTO samples VALUES
        (1, 0, 0.0, 3.1, -0.25, 0.5, 0.125, 2.5, -7.75, 2.5, 1, -0.375, NULL, NULL, 1.5),
        (1, 1, 0.0166, 3.0, -0.5, 0.5625, 0.25, -4.0, 6.5, 0.0, 0, 0.0625, 1, 0.03125, -2.0);
    )sql");
    EXPECT_THROW(c.Exec("INSERT INTO samples VALUES (1, 2, 0.03, 3.0, 0, 0, 0, 0, NULL, 0, 1, "
                        "NULL, NULL, NULL, 0)"),
                 StorageError)
        << "version 3's u_c is NOT NULL";
    before = c.QueryTexts("SELECT " + columns + " FROM samples ORDER BY trial_id, seq");
  }
  Database db = Database::Open(dir / "hsc.db");
  EXPECT_EQ(db.schema_version(), 4);
  Connection& c = db.connection();
  EXPECT_EQ(c.QueryTexts("SELECT " + columns + " FROM samples ORDER BY trial_id, seq"), before);
  EXPECT_FALSE(Has(Tables(c), "samples_v3"));
  c.Exec(
      "INSERT INTO samples VALUES (1, 2, 0.03, 3.0, 0, 0, 0, 0, NULL, 0, 1, NULL, NULL, NULL, 0)");
  const std::vector<SampleRecord> samples = db.LoadSamples(1);
  ASSERT_EQ(samples.size(), 3u);
  EXPECT_EQ(samples[0].u_c_m_s2, -7.75);
  EXPECT_EQ(samples[1].u_c_m_s2, 6.5);
  EXPECT_FALSE(samples[2].u_c_m_s2);
}

TEST(Schema, EveryStepBumpsTheVersionAndMigrationIsIdempotent) {
  TempDir dir("hsc-storage");
  Connection c(dir / "hsc.db", true);
  for (int to = 1; to <= kSchemaVersion; ++to) {
    Migrate(c, to);
    EXPECT_EQ(c.QueryInt("PRAGMA user_version"), to);
  }
  const auto tables = Tables(c);
  Migrate(c);
  EXPECT_EQ(Tables(c), tables);
}

TEST(Schema, GeneratedMigrationsGiveTheHandWrittenSchemaAtEveryVersion) {
  TempDir dir("hsc-storage");
  Connection generated(dir / "generated.db", true);
  Connection frozen(dir / "frozen.db", true);
  const std::string_view steps[] = {kFrozenVersion1, kFrozenVersion2, kFrozenVersion3,
                                    kFrozenVersion4};
  static_assert(std::size(steps) == kSchemaVersion, "a frozen text for every version");
  for (int to = 1; to <= kSchemaVersion; ++to) {
    Migrate(generated, to);
    frozen.Exec(steps[to - 1]);
    const std::vector<std::string> want = SchemaOf(frozen);
    ASSERT_GT(want.size(), 100u);
    EXPECT_EQ(SchemaOf(generated), want) << "schema version " << to;
  }
  // A database a version-1 or a version-2 program made migrates to the same schema.
  Connection old(dir / "old.db", true);
  old.Exec(kFrozenVersion1);
  old.Exec("PRAGMA user_version = 1");
  Migrate(old);
  EXPECT_EQ(SchemaOf(old), SchemaOf(frozen));
  Connection old2(dir / "old2.db", true);
  old2.Exec(kFrozenVersion1);
  old2.Exec(kFrozenVersion2);
  old2.Exec("PRAGMA user_version = 2");
  Migrate(old2);
  EXPECT_EQ(SchemaOf(old2), SchemaOf(frozen));
}

TEST(Schema, MigrationNeverGoesBackwards) {
  TempDir dir("hsc-storage");
  Connection c(dir / "hsc.db", true);
  Migrate(c, 2);
  EXPECT_THROW(Migrate(c, 1), SchemaTooNewError);
  EXPECT_EQ(c.QueryInt("PRAGMA user_version"), 2);
}

TEST(Schema, FailedStepLeavesThePreviousVersion) {
  TempDir dir("hsc-storage");
  Connection c(dir / "hsc.db", true);
  Migrate(c, 1);
  // A table in the way of version 2 makes its step fail as a whole.
  c.Exec("CREATE TABLE device_samples (x INTEGER)");
  EXPECT_THROW(Migrate(c, 2), StorageError);
  EXPECT_EQ(c.QueryInt("PRAGMA user_version"), 1);
  EXPECT_FALSE(Has(Columns(c, "participants"), "synthetic_skill"));
}

}  // namespace
}  // namespace hsc::storage
