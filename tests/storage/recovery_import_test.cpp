// Tests of storage/recovery_import.cpp (ImportRecoveryFiles, run by Database::Open); the imports
// of files beside a database with trials of its own are in database_recovery_test.cpp.
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <vector>

#include "hsc/storage/database.hpp"
#include "hsc/storage/recovery_file.hpp"
#include "hsc/storage/sqlite_connection.hpp"
#include "hsc/tests/support/temp_dir.hpp"
#include "recovery_test_data.hpp"
#include "storage_fixture.hpp"

namespace hsc::storage {
namespace {

namespace fs = std::filesystem;
using namespace hsc::storage::testing;
using hsc::test::TempDir;

// A trial whose row the writer could not insert: the file carries the row, the import inserts
// it, and a second import of the same file (one that could not be deleted) finds it again
// instead of inserting a twin.
TEST(RecoveryFile, FileWithTheTrialRowInsertsItOnceEvenWhenImportedTwice) {
  TempDir dir("hsc-storage");
  const fs::path path = dir / "hsc.db";
  std::int64_t session = 0;
  {
    Database db = Database::Open(path);
    const StudyRecord study = MakeStudy(db);
    session = MakeSession(db, MakeParticipant(db, study.id, "P1").id).id;
  }
  RecoveryData data = MakeData(0, 30, 1500);
  data.first_seq = 0;
  data.first_device_index = 0;
  data.row = MakeTrial(session, 2, 5, 2);
  data.row->started_at = UtcTime(std::chrono::milliseconds(1'780'000'000'125));
  data.session_id = session;
  data.outcome = MakeOutcome(0);
  const RecoveryData back = DecodeRecoveryFile(EncodeRecoveryFile(data), "test");
  ASSERT_TRUE(back.row.has_value());
  EXPECT_EQ(back.trial_id, 0);
  EXPECT_EQ(back.row->parameters_json, data.row->parameters_json);
  EXPECT_EQ(back.row->assistance, "mig");
  EXPECT_EQ(back.row->started_at, data.row->started_at);
  EXPECT_EQ(back.row->attempt, 2);

  WriteRecoveryFile(RecoveryDirectory(path), data);
  std::int64_t id = 0;
  {
    Database db = Database::Open(path);
    ASSERT_EQ(db.recovery().files.imported.size(), 1u)
        << ::testing::PrintToString(db.recovery().problems);
    id = db.recovery().files.imported[0].trial_id;
    ASSERT_NE(id, 0);
    const TrialRecord t = db.GetTrial(id);
    EXPECT_EQ(t.started_at, data.row->started_at);
    EXPECT_EQ(t.status, core::TrialStatus::kComplete);
    EXPECT_EQ(db.LoadSamples(id).size(), 30u);
    EXPECT_EQ(db.LoadDeviceSamples(id).size(), 1500u);
  }
  WriteRecoveryFile(RecoveryDirectory(path), data);
  Database db = Database::Open(path);
  ASSERT_EQ(db.recovery().files.imported.size(), 1u);
  EXPECT_EQ(db.recovery().files.imported[0].trial_id, id);
  EXPECT_EQ(db.recovery().files.imported[0].samples_already_stored, 30);
  EXPECT_EQ(db.recovery().files.imported[0].device_samples_already_stored, 1500);
  EXPECT_EQ(db.connection().QueryInt("SELECT count(*) FROM trials"), 1);
  EXPECT_EQ(db.LoadSamples(id).size(), 30u);
}

// A file an earlier program left (format 1, before schema 3) imports into today's database: its
// row, samples and end, with the shadow's rejected actions not recorded (NULL).
TEST(RecoveryFile, AFileOfTheProgramBeforeSchemaThreeStillImports) {
  TempDir dir("hsc-storage");
  const fs::path path = dir / "hsc.db";
  std::int64_t session = 0;
  {
    Database db = Database::Open(path);
    const StudyRecord study = MakeStudy(db);
    session = MakeSession(db, MakeParticipant(db, study.id, "P1").id).id;
  }
  fs::create_directory(RecoveryDirectory(path));
  {
    const std::vector<std::uint8_t> bytes = FormatOneFileWithRow(session);
    std::ofstream out(RecoveryDirectory(path) / "0-1.hscrec", std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
  }
  Database db = Database::Open(path);
  ASSERT_EQ(db.recovery().files.imported.size(), 1u)
      << ::testing::PrintToString(db.recovery().problems);
  const std::int64_t id = db.recovery().files.imported[0].trial_id;
  ASSERT_NE(id, 0);
  const TrialRecord t = db.GetTrial(id);
  EXPECT_EQ(t.session_id, session);
  EXPECT_EQ(t.set_number, 2);
  EXPECT_EQ(t.trial_number, 3);
  EXPECT_EQ(t.attempt, 4);
  EXPECT_EQ(t.started_at, base::ParseUtc("2026-05-28T20:26:40.125Z"));
  EXPECT_EQ(t.status, core::TrialStatus::kComplete);
  EXPECT_EQ(t.samples_dropped, 5);
  ASSERT_TRUE(t.metrics);
  EXPECT_EQ(t.metrics->actions, 900);
  EXPECT_EQ(t.metrics->shadow_pra, 0.125);
  EXPECT_FALSE(t.metrics->shadow_rejected_actions);
  EXPECT_EQ(db.LoadSamples(id).size(), 2u);
  EXPECT_FALSE(fs::exists(RecoveryDirectory(path) / "0-1.hscrec"));
}

}  // namespace
}  // namespace hsc::storage
