#include "hsc/storage/schema.hpp"

#include <gtest/gtest.h>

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
    c.Exec(R"sql(
      INSERT INTO studies VALUES (1, 's', 't', '{}', 'abc', NULL, '2026-01-01T00:00:00.000Z');
      INSERT INTO participants (participant_id, study_id, code, sex, age_band, handedness, stratum,
        group_code, consent_version, consent_at, enrolled_at)
        VALUES (1, 1, 'P1', 'F', '18-29', 'right', 'all', 'control', 'v1',
                '2026-01-01T00:00:00.000Z', '2026-01-01T00:00:00.000Z');
      INSERT INTO sessions (session_id, participant_id, session_number, started_at, status,
        operator_name, station, software_version)
        VALUES (1, 1, 1, '2026-01-02T00:00:00.000Z', 'complete', 'op', 'st', '0.0.1');
      INSERT INTO trials (trial_id, session_id, set_number, trial_number, attempt, assistance,
        parameters_json, started_at, status, rms_error)
        VALUES (1, 1, 1, 1, 1, 'none', '{}', '2026-01-02T00:01:00.000Z', 'complete', 0.61);
      INSERT INTO samples VALUES (1, 0, 0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 1, NULL, NULL, NULL, 2.5);
      INSERT INTO events (at, who, what) VALUES ('2026-01-01T00:00:00.000Z', 'op', 'study creation');
    )sql");
  }
  Database db = Database::Open(dir / "hsc.db");
  EXPECT_EQ(db.schema_version(), 2);
  Connection& c = db.connection();
  EXPECT_TRUE(Has(Tables(c), "device_samples"));
  EXPECT_TRUE(Has(Columns(c, "participants"), "synthetic_skill"));
  EXPECT_TRUE(Has(Columns(c, "trials"), "samples_dropped"));
  const TrialRecord trial = db.GetTrial(1);
  EXPECT_EQ(trial.metrics.rms_error, 0.61);
  EXPECT_EQ(trial.samples_dropped, 0);
  EXPECT_EQ(db.LoadSamples(1).at(0).handle_force_n, 2.5);
  EXPECT_FALSE(db.FindParticipant(1, "P1")->synthetic_skill);
  EXPECT_EQ(db.ListEvents().size(), 1u);
  EXPECT_TRUE(db.LoadDeviceSamples(1).empty());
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
