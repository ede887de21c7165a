#include "hsc/storage/database.hpp"

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/stat.h>

#include <fstream>
#include <iterator>

#include "hsc/storage/schema.hpp"
#include "hsc/storage/sha256.hpp"
#include "hsc/storage/sqlite_connection.hpp"
#include "hsc/storage/storage_error.hpp"
#include "hsc/tests/support/temp_dir.hpp"
#include "storage_fixture.hpp"

namespace hsc::storage {
namespace {

namespace fs = std::filesystem;
using namespace hsc::storage::testing;
using hsc::test::TempDir;

std::string ReadBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// An independent look at the file: the sqlite3 C API directly, not our wrapper.
std::string RawQuery(const fs::path& path, const std::string& sql) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  sqlite3_stmt* statement = nullptr;
  std::string result;
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &statement, nullptr) == SQLITE_OK &&
      sqlite3_step(statement) == SQLITE_ROW) {
    const auto* text = sqlite3_column_text(statement, 0);
    result = text != nullptr ? reinterpret_cast<const char*>(text) : "NULL";
  }
  sqlite3_finalize(statement);
  sqlite3_close(db);
  return result;
}

void ExpectMessageHas(const std::exception& e, const std::string& part) {
  EXPECT_NE(std::string(e.what()).find(part), std::string::npos)
      << "message \"" << e.what() << "\" lacks \"" << part << "\"";
}

TEST(Database, NewFileGetsCurrentSchemaWalFullSyncAndForeignKeys) {
  TempDir dir("hsc-storage");
  Database db = Database::Open(dir / "hsc.db");
  EXPECT_EQ(db.schema_version(), kSchemaVersion);
  EXPECT_EQ(RawQuery(dir / "hsc.db", "PRAGMA user_version"), std::to_string(kSchemaVersion));
  EXPECT_EQ(RawQuery(dir / "hsc.db", "PRAGMA journal_mode"), "wal");
  EXPECT_EQ(db.connection().QueryInt("PRAGMA synchronous"), 2);  // FULL
  EXPECT_EQ(db.connection().QueryInt("PRAGMA foreign_keys"), 1);
  EXPECT_EQ(db.IntegrityCheck(), std::vector<std::string>{"ok"});
}

TEST(Database, DirectoryAsPathIsRefusedBeforeAnything) {
  TempDir dir("hsc-storage");
  fs::create_directory(dir / "hsc.db");
  try {
    Database::Open(dir / "hsc.db");
    FAIL() << "opened a directory";
  } catch (const StorageError& e) {
    ExpectMessageHas(e, "is a directory");
    ExpectMessageHas(e, (dir / "hsc.db").string());
  }
}

TEST(Database, MissingDirectoryIsRefused) {
  TempDir dir("hsc-storage");
  try {
    Database::Open(dir / "nowhere" / "hsc.db");
    FAIL() << "opened in a missing directory";
  } catch (const StorageError& e) {
    ExpectMessageHas(e, "does not exist");
  }
  EXPECT_FALSE(fs::exists(dir / "nowhere"));
}

TEST(Database, UnwritableDirectoryIsRefused) {
  // /proc refuses new files even to root; a chmod-ed directory refuses everyone else.
  TempDir dir("hsc-storage");
  fs::path path = "/proc/hsc-storage-test.db";
  if (geteuid() != 0) {
    fs::create_directory(dir / "ro");
    chmod((dir / "ro").c_str(), 0555);
    path = dir / "ro" / "hsc.db";
  }
  try {
    Database::Open(path);
    FAIL() << "opened " << path;
  } catch (const StorageError& e) {
    ExpectMessageHas(e, path.string());
  }
  EXPECT_FALSE(fs::exists(path));
  if (geteuid() != 0) chmod((dir / "ro").c_str(), 0755);
}

TEST(Database, FileThatIsNotADatabaseIsRefusedAndLeftUntouched) {
  TempDir dir("hsc-storage");
  const std::string text = "participant,notes\nP001,do not lose this\n";
  std::ofstream(dir / "hsc.db", std::ios::binary) << text;
  try {
    Database::Open(dir / "hsc.db");
    FAIL() << "opened a text file";
  } catch (const NotADatabaseError& e) {
    ExpectMessageHas(e, "not an SQLite database");
    ExpectMessageHas(e, "untouched");
  }
  EXPECT_EQ(ReadBytes(dir / "hsc.db"), text);
  EXPECT_FALSE(fs::exists(dir / "hsc.db-wal"));
}

TEST(Database, CorruptDatabaseIsRefusedAndLeftUntouched) {
  TempDir dir("hsc-storage");
  {
    Database db = Database::Open(dir / "hsc.db");
    const StudyRecord study = MakeStudy(db);
    for (int i = 0; i < 40; ++i) MakeParticipant(db, study.id, "P" + std::to_string(100 + i));
    db.connection().Exec("PRAGMA wal_checkpoint(TRUNCATE)");
  }
  // Keep the header and the schema page; scribble over the pages of the tables.
  std::string bytes = ReadBytes(dir / "hsc.db");
  ASSERT_GT(bytes.size(), 8192u);
  for (std::size_t i = 4096 + 16; i < bytes.size(); i += 7) bytes[i] = static_cast<char>(0xA5);
  std::ofstream(dir / "hsc.db", std::ios::binary | std::ios::trunc) << bytes;
  try {
    Database::Open(dir / "hsc.db");
    FAIL() << "opened a corrupt database";
  } catch (const NotADatabaseError& e) {
    ExpectMessageHas(e, (dir / "hsc.db").string());
    ExpectMessageHas(e, "untouched");
  }
  EXPECT_EQ(ReadBytes(dir / "hsc.db"), bytes);
}

TEST(Database, NewerSchemaIsRefusedNamingBothVersions) {
  TempDir dir("hsc-storage");
  { Database db = Database::Open(dir / "hsc.db"); }
  {
    Connection raw(dir / "hsc.db", false);
    raw.Exec("PRAGMA user_version = " + std::to_string(kSchemaVersion + 5));
  }
  const std::string before = ReadBytes(dir / "hsc.db");
  try {
    Database::Open(dir / "hsc.db");
    FAIL() << "opened a newer schema";
  } catch (const SchemaTooNewError& e) {
    EXPECT_EQ(e.found(), kSchemaVersion + 5);
    EXPECT_EQ(e.supported(), kSchemaVersion);
    ExpectMessageHas(e, "version " + std::to_string(kSchemaVersion + 5));
    ExpectMessageHas(e, "version " + std::to_string(kSchemaVersion));
  }
  EXPECT_EQ(ReadBytes(dir / "hsc.db"), before);
}

TEST(Database, SecondOpenInTheSameProgramIsInUse) {
  TempDir dir("hsc-storage");
  Database first = Database::Open(dir / "hsc.db", {.program = "hsc session run"});
  try {
    Database::Open(dir / "hsc.db");
    FAIL() << "opened twice";
  } catch (const DatabaseInUseError& e) {
    ExpectMessageHas(e, "in use by pid " + std::to_string(getpid()));
    ExpectMessageHas(e, "hsc session run");
  }
}

TEST(Database, EnrolmentRevealsExactlyTheNextRowOfTheStratumAndAuditsIt) {
  TempDir dir("hsc-storage");
  Database db = Database::Open(dir / "hsc.db");
  StudyRecord study;
  study.code = "s1";
  study.title = "t";
  study.protocol_json = R"({"a": 1})";
  study = db.CreateStudy(study, {"test", ""});
  EXPECT_EQ(study.protocol_sha256, Sha256Hex(R"({"a": 1})"));
  const std::vector<AllocationRow> rows = {{"F", 2, "control"},
                                           {"F", 1, "training"},
                                           {"M", 1, "control"},
                                           {"F", 3, "training"},
                                           {"M", 2, "training"}};
  db.ImportAllocationTable(study.id, rows, std::string(64, 'a'), {"statistician", ""});
  auto enrol = [&](const std::string& code, const std::string& stratum) {
    return MakeParticipant(db, study.id, code, stratum).group_code;
  };
  EXPECT_EQ(enrol("P1", "F"), "training");  // sequence 1 of F
  EXPECT_EQ(enrol("P2", "M"), "control");   // sequence 1 of M
  EXPECT_EQ(enrol("P3", "F"), "control");   // sequence 2 of F
  // Exactly the revealed rows carry a participant; the rest stay unrevealed.
  EXPECT_EQ(
      RawQuery(dir / "hsc.db", "SELECT count(*) FROM allocations WHERE participant_id IS NOT NULL"),
      "3");
  EXPECT_EQ(RawQuery(dir / "hsc.db",
                     "SELECT group_concat(stratum || sequence) FROM (SELECT * FROM allocations "
                     "WHERE participant_id IS NULL ORDER BY stratum, sequence)"),
            "F3,M2");
  const auto reveals = db.ListEvents({.study_id = study.id, .what = "allocation reveal"});
  ASSERT_EQ(reveals.size(), 3u);
  EXPECT_NE(reveals[2].details_json.find("\"sequence\":2"), std::string::npos);
  EXPECT_EQ(db.ListEvents({.what = "consent"}).size(), 3u);
  EXPECT_EQ(db.ListEvents({.what = "enrolment"}).size(), 3u);
  enrol("P4", "F");
  EXPECT_THROW(enrol("P5", "F"), StorageError);  // stratum F exhausted
  EXPECT_FALSE(db.FindParticipant(study.id, "P5"));
  EXPECT_THROW(enrol("P1", "M"), std::invalid_argument);  // code used
  EXPECT_THROW(db.ImportAllocationTable(study.id, rows, std::string(64, 'b'), {"x", ""}),
               std::invalid_argument);
  // A revealed row is permanent even to a direct SQL UPDATE.
  EXPECT_THROW(db.connection().Exec(
                   "UPDATE allocations SET group_code = 'x' WHERE participant_id IS NOT NULL"),
               StorageError);
  EXPECT_THROW(db.connection().Exec("DELETE FROM allocations"), StorageError);
}

TEST(Database, WithdrawalIsKeptAuditedAndBlocksNewSessions) {
  TempDir dir("hsc-storage");
  Database db = Database::Open(dir / "hsc.db");
  const StudyRecord study = MakeStudy(db);
  const ParticipantRecord p = MakeParticipant(db, study.id, "P001");
  EXPECT_THROW(db.WithdrawParticipant(p.id, {}, "", {"op", ""}), std::invalid_argument);
  db.WithdrawParticipant(p.id, {}, "participant's wish", {"op", ""});
  const auto stored = db.FindParticipant(study.id, "P001");
  ASSERT_TRUE(stored);
  EXPECT_TRUE(stored->withdrawn_at);
  EXPECT_EQ(stored->withdrawal_reason, "participant's wish");
  EXPECT_EQ(db.ListEvents({.participant_id = p.id, .what = "withdrawal"}).size(), 1u);
  EXPECT_THROW(MakeSession(db, p.id), StorageError);
  EXPECT_THROW(db.WithdrawParticipant(p.id, {}, "again", {"op", ""}), StorageError);
}

TEST(Database, SessionsAndTrialsReadBackAsWritten) {
  TempDir dir("hsc-storage");
  Database db = Database::Open(dir / "hsc.db");
  const StudyRecord study = MakeStudy(db);
  ParticipantRecord sim;
  sim.study_id = study.id;
  sim.code = "SIM01";
  sim.sex = "X";
  sim.age_band = "18-29";
  sim.handedness = "right";
  sim.stratum = "all";
  sim.consent_version = "synthetic";
  sim.synthetic_skill = 0.375;
  sim = db.EnrolParticipant(sim, {"hsc simulate", ""});
  const SessionRecord s1 = MakeSession(db, sim.id, 1);
  const std::int64_t t1 = db.BeginTrial(MakeTrial(s1.id, 1, 1));
  std::vector<SampleRecord> samples;
  for (int i = 0; i < 90; ++i) samples.push_back(MakeSample(t1, i));
  db.AppendSamples(t1, 0, std::span(samples).first(60));
  db.AppendSamples(t1, 60, std::span(samples).subspan(60));
  db.EndTrial(t1, MakeOutcome(t1));
  const std::int64_t t2 = db.BeginTrial(MakeTrial(s1.id, 1, 2));
  TrialOutcome aborted;
  aborted.status = TrialStatus::kAborted;
  aborted.reason = "participant asked to stop";
  aborted.actor = {"operator:test", ""};
  db.EndTrial(t2, aborted);
  const std::int64_t t3 = db.BeginTrial(MakeTrial(s1.id, 1, 2, 2));
  db.EndTrial(t3, MakeOutcome(t3));
  db.EndSession(s1.id, SessionStatus::kComplete, "", {"operator:test", ""});

  EXPECT_EQ(db.FindParticipant(study.id, "SIM01")->synthetic_skill, 0.375);
  EXPECT_EQ(db.FindParticipant(study.id, "P404"), std::nullopt);
  const SessionRecord read = db.GetSession(s1.id);
  EXPECT_EQ(read.status, SessionStatus::kComplete);
  EXPECT_EQ(read.setup.k_cart, 4.0);
  EXPECT_EQ(read.setup.extra_json, R"({"chair_height_cm": 48})");
  EXPECT_EQ(db.CompletedSessionNumbers(sim.id), std::vector<int>{1});

  const auto trials = db.ListTrialsOfSession(s1.id);
  ASSERT_EQ(trials.size(), 3u);
  EXPECT_EQ(trials[0].id, t1);
  EXPECT_EQ(trials[0].status, TrialStatus::kComplete);
  EXPECT_EQ(trials[0].metrics.ergodic_metric, MakeOutcome(t1).metrics.ergodic_metric);
  EXPECT_EQ(trials[0].metrics.pra, MakeOutcome(t1).metrics.pra);
  EXPECT_EQ(trials[0].timing.tick_jitter_p99_s, 2.5e-4);
  EXPECT_EQ(trials[1].status, TrialStatus::kAborted);
  EXPECT_EQ(trials[1].status_reason, "participant asked to stop");
  EXPECT_FALSE(trials[1].metrics.success);
  EXPECT_EQ(trials[2].attempt, 2);
  EXPECT_EQ(db.ListTrialsOfParticipant(sim.id).size(), 3u);
  EXPECT_EQ(db.ListEvents({.trial_id = t2, .what = "trial abort"}).size(), 1u);

  const auto loaded = db.LoadSamples(t1);
  ASSERT_EQ(loaded.size(), samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    EXPECT_EQ(loaded[i].theta_rad, samples[i].theta_rad) << i;
    EXPECT_EQ(loaded[i].accepted, samples[i].accepted) << i;
    EXPECT_EQ(loaded[i].criterion_value, samples[i].criterion_value) << i;
    EXPECT_EQ(loaded[i].shadow_accepted, samples[i].shadow_accepted) << i;
    EXPECT_EQ(loaded[i].shadow_value, samples[i].shadow_value) << i;
    EXPECT_EQ(loaded[i].handle_force_n, samples[i].handle_force_n) << i;
  }
  EXPECT_THROW(db.EndTrial(t1, MakeOutcome(t1)), StorageError);  // already ended
}

TEST(Database, BadTrialInputIsRefusedNamingTheField) {
  TempDir dir("hsc-storage");
  Database db = Database::Open(dir / "hsc.db");
  const StudyRecord study = MakeStudy(db);
  const SessionRecord s = MakeSession(db, MakeParticipant(db, study.id, "P1").id);
  TrialRecord bad = MakeTrial(s.id, 1, 1);
  bad.parameters_json = "{not json";
  try {
    db.BeginTrial(bad);
    FAIL();
  } catch (const std::invalid_argument& e) {
    ExpectMessageHas(e, "parameters_json");
  }
  bad = MakeTrial(s.id, 0, 1);
  EXPECT_THROW(db.BeginTrial(bad), std::invalid_argument);
  bad = MakeTrial(s.id + 100, 1, 1);
  EXPECT_THROW(db.BeginTrial(bad), StorageError);  // no such session: foreign key
  const std::int64_t id = db.BeginTrial(MakeTrial(s.id, 1, 1));
  TrialOutcome no_reason;
  no_reason.status = TrialStatus::kAborted;
  EXPECT_THROW(db.EndTrial(id, no_reason), std::invalid_argument);
}

TEST(Database, RecoveryMakesRunningTrialsIncompleteKeepsSamplesAndAudits) {
  TempDir dir("hsc-storage");
  std::int64_t running = 0;
  std::int64_t done = 0;
  std::int64_t session = 0;
  {
    Database db = Database::Open(dir / "hsc.db");
    const StudyRecord study = MakeStudy(db);
    session = MakeSession(db, MakeParticipant(db, study.id, "P1").id).id;
    done = db.BeginTrial(MakeTrial(session, 1, 1));
    db.EndTrial(done, MakeOutcome(done));
    running = db.BeginTrial(MakeTrial(session, 1, 2));
    std::vector<SampleRecord> samples;
    for (int i = 0; i < 120; ++i) samples.push_back(MakeSample(running, i));
    db.AppendSamples(running, 0, samples);
    // The program "dies" here: nothing ends the trial or the session.
  }
  Database db = Database::Open(dir / "hsc.db");
  EXPECT_EQ(db.recovery().trials_made_incomplete, std::vector<std::int64_t>{running});
  EXPECT_EQ(db.recovery().sessions_made_incomplete, std::vector<std::int64_t>{session});
  EXPECT_EQ(db.GetTrial(running).status, TrialStatus::kIncomplete);
  EXPECT_FALSE(db.GetTrial(running).status_reason.empty());
  EXPECT_EQ(db.GetTrial(done).status, TrialStatus::kComplete);
  EXPECT_EQ(db.LoadSamples(running).size(), 120u);
  EXPECT_EQ(db.ListEvents({.trial_id = running, .what = "trial incomplete"}).size(), 1u);
  EXPECT_EQ(db.GetSession(session).status, SessionStatus::kIncomplete);
  EXPECT_TRUE(db.CompletedSessionNumbers(db.GetSession(session).participant_id).empty());
}

TEST(Database, DiskFullIsReportedAndEarlierDataIsIntact) {
  TempDir dir("hsc-storage");
  Database db = Database::Open(dir / "hsc.db");
  const StudyRecord study = MakeStudy(db);
  const SessionRecord s = MakeSession(db, MakeParticipant(db, study.id, "P1").id);
  const std::int64_t id = db.BeginTrial(MakeTrial(s.id, 1, 1));
  std::vector<SampleRecord> chunk;
  for (int i = 0; i < 60; ++i) chunk.push_back(MakeSample(id, i));
  db.AppendSamples(id, 0, chunk);
  db.SetMaxPageCount(db.connection().QueryInt("PRAGMA page_count"));
  std::vector<SampleRecord> big;
  for (int i = 60; i < 6060; ++i) big.push_back(MakeSample(id, i));
  EXPECT_THROW(db.AppendSamples(id, 60, big), DiskFullError);
  EXPECT_EQ(db.LoadSamples(id).size(), 60u);
  EXPECT_EQ(db.IntegrityCheck(), std::vector<std::string>{"ok"});
  db.SetMaxPageCount(1 << 30);
  db.AppendSamples(id, 60, big);
  EXPECT_EQ(db.LoadSamples(id).size(), 6060u);
}

}  // namespace
}  // namespace hsc::storage
