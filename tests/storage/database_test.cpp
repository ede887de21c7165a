#include "hsc/storage/database.hpp"

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/stat.h>

#include <fstream>
#include <iterator>

#include "hsc/base/sha256.hpp"
#include "hsc/storage/recovery_file.hpp"
#include "hsc/storage/schema.hpp"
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

TEST(DatabaseFaults, AnotherProgramsSqliteFileIsRefusedAndLeftUntouched) {
  TempDir dir("hsc-storage");
  {
    Connection raw(dir / "other.sqlite", true);
    raw.Exec("CREATE TABLE invoices (id INTEGER PRIMARY KEY, amount REAL)");
    raw.Exec("INSERT INTO invoices (amount) VALUES (12.5)");
  }
  const std::string before = ReadBytes(dir / "other.sqlite");
  try {
    Database::Open(dir / "other.sqlite");
    FAIL() << "opened another program's database";
  } catch (const NotADatabaseError& e) {
    ExpectMessageHas(e, "not a station's");
    ExpectMessageHas(e, "invoices");
    ExpectMessageHas(e, "untouched");
  }
  EXPECT_EQ(ReadBytes(dir / "other.sqlite"), before);
  EXPECT_FALSE(fs::exists(dir / "other.sqlite-wal"));
}

TEST(DatabaseFaults, AVersionedFileWithoutTheStationsTablesIsRefused) {
  TempDir dir("hsc-storage");
  {
    Connection raw(dir / "other.sqlite", true);
    raw.Exec("CREATE TABLE studies (id INTEGER PRIMARY KEY)");
    raw.Exec("PRAGMA user_version = 1");
  }
  EXPECT_THROW(Database::Open(dir / "other.sqlite"), NotADatabaseError);
}

TEST(Database, AnEmptySqliteFileBecomesAStationDatabase) {
  TempDir dir("hsc-storage");
  { Connection raw(dir / "empty.sqlite", true); }
  Database db = Database::Open(dir / "empty.sqlite");
  EXPECT_EQ(db.schema_version(), kSchemaVersion);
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
  EXPECT_EQ(study.protocol_sha256, base::Sha256Hex(R"({"a": 1})"));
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

// A trial left running with 60 filter samples (seq 0..59) and 1,000 device samples committed.
struct RunningTrial {
  explicit RunningTrial(const fs::path& path) {
    Database db = Database::Open(path);
    const StudyRecord study = MakeStudy(db);
    session = MakeSession(db, MakeParticipant(db, study.id, "P1").id).id;
    id = db.BeginTrial(MakeTrial(session, 1, 1));
    std::vector<SampleRecord> samples;
    for (int i = 0; i < 60; ++i) samples.push_back(MakeSample(id, i));
    std::vector<DeviceSample> device;
    for (int i = 0; i < 1000; ++i) device.push_back(MakeDeviceSample(id, i));
    const DeviceSampleChunk chunk = EncodeDeviceChunk(device, DeviceEncoding::kRawFloat32);
    db.AppendSamples(id, 0, samples, &chunk, 0);
  }
  // What a writer stopped on a full disk leaves: filter seq 50..149 and device 900..2999, the
  // first ten and hundred of them committed already (a chunk whose commit was in doubt).
  RecoveryData Pending(bool with_outcome) const {
    RecoveryData data;
    data.trial_id = id;
    data.session_id = session;
    data.set_number = 1;
    data.trial_number = 1;
    data.attempt = 1;
    data.first_seq = 50;
    for (int i = 50; i < 150; ++i) data.samples.push_back(MakeSample(id, i));
    data.first_device_index = 900;
    for (int i = 900; i < 3000; ++i) data.device_samples.push_back(MakeDeviceSample(id, i));
    if (with_outcome) data.outcome = MakeOutcome(id);
    data.samples_dropped = 2;
    data.reason = "disk full";
    return data;
  }
  std::int64_t session = 0;
  std::int64_t id = 0;
};

void ExpectEverySampleOnce(Database& db, std::int64_t trial) {
  const auto samples = db.LoadSamples(trial);
  ASSERT_EQ(samples.size(), 150u);
  for (int i = 0; i < 150; ++i) EXPECT_EQ(samples[i].x_c_m, MakeSample(trial, i).x_c_m) << i;
  const auto device = db.LoadDeviceSamples(trial);
  ASSERT_EQ(device.size(), 3000u);
  for (int i = 0; i < 3000; ++i) {
    EXPECT_EQ(device[i].force_n, MakeDeviceSample(trial, i).force_n) << i;
  }
}

TEST(Database, OpenImportsARecoveryFileOnceAppliesItsEndAndDeletesIt) {
  TempDir dir("hsc-storage");
  const RunningTrial trial(dir / "hsc.db");
  const fs::path file = WriteRecoveryFile(RecoveryDirectory(dir / "hsc.db"), trial.Pending(true));
  const std::string bytes = ReadBytes(file);
  {
    Database db = Database::Open(dir / "hsc.db");
    const RecoveryFilesReport& files = db.recovery().files;
    ASSERT_EQ(files.imported.size(), 1u) << ::testing::PrintToString(db.recovery().problems);
    EXPECT_EQ(files.imported[0].samples_added, 90);
    EXPECT_EQ(files.imported[0].samples_already_stored, 10);
    EXPECT_EQ(files.imported[0].device_samples_added, 2000);
    EXPECT_EQ(files.imported[0].device_samples_already_stored, 100);
    EXPECT_TRUE(files.imported[0].outcome_applied);
    EXPECT_TRUE(db.recovery().problems.empty());
    // Its end came from the file: complete, so recovery did not mark it incomplete.
    EXPECT_TRUE(db.recovery().trials_made_incomplete.empty());
    const TrialRecord t = db.GetTrial(trial.id);
    EXPECT_EQ(t.status, TrialStatus::kComplete);
    EXPECT_EQ(t.metrics.rms_error, MakeOutcome(trial.id).metrics.rms_error);
    EXPECT_EQ(t.samples_dropped, 2);
    ExpectEverySampleOnce(db, trial.id);
    const auto events = db.ListEvents({.trial_id = trial.id, .what = "samples recovered"});
    ASSERT_EQ(events.size(), 1u);
    EXPECT_NE(events[0].why.find("recovered 2090 samples of trial " + std::to_string(trial.id) +
                                 " from " + file.string()),
              std::string::npos)
        << events[0].why;
    EXPECT_FALSE(fs::exists(file));
    EXPECT_FALSE(fs::exists(RecoveryDirectory(dir / "hsc.db")));
  }
  // The same file again (say, its deletion was lost): nothing is doubled, the end stays.
  fs::create_directory(RecoveryDirectory(dir / "hsc.db"));
  std::ofstream(file, std::ios::binary) << bytes;
  Database db = Database::Open(dir / "hsc.db");
  ASSERT_EQ(db.recovery().files.imported.size(), 1u);
  EXPECT_EQ(db.recovery().files.imported[0].samples_added, 0);
  EXPECT_EQ(db.recovery().files.imported[0].device_samples_added, 0);
  EXPECT_FALSE(db.recovery().files.imported[0].outcome_applied);
  ExpectEverySampleOnce(db, trial.id);
  EXPECT_EQ(db.GetTrial(trial.id).status, TrialStatus::kComplete);
  EXPECT_FALSE(fs::exists(file));
}

TEST(Database, RecoveryFileWithoutAnEndIsImportedBeforeTheTrialIsMarkedIncomplete) {
  TempDir dir("hsc-storage");
  const RunningTrial trial(dir / "hsc.db");
  WriteRecoveryFile(RecoveryDirectory(dir / "hsc.db"), trial.Pending(false));
  Database db = Database::Open(dir / "hsc.db");
  EXPECT_EQ(db.recovery().trials_made_incomplete, std::vector<std::int64_t>{trial.id});
  EXPECT_EQ(db.GetTrial(trial.id).status, TrialStatus::kIncomplete);
  ExpectEverySampleOnce(db, trial.id);
  const auto recovered = db.ListEvents({.trial_id = trial.id, .what = "samples recovered"});
  const auto incomplete = db.ListEvents({.trial_id = trial.id, .what = "trial incomplete"});
  ASSERT_EQ(recovered.size(), 1u);
  ASSERT_EQ(incomplete.size(), 1u);
  EXPECT_LT(recovered[0].id, incomplete[0].id);
}

TEST(Database, CorruptRecoveryFileIsSetAsideReportedAndNeverDeleted) {
  TempDir dir("hsc-storage");
  const RunningTrial trial(dir / "hsc.db");
  const fs::path file = WriteRecoveryFile(RecoveryDirectory(dir / "hsc.db"), trial.Pending(true));
  std::string bytes = ReadBytes(file);
  bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 0x01);
  std::ofstream(file, std::ios::binary | std::ios::trunc) << bytes;
  Database db = Database::Open(dir / "hsc.db");
  EXPECT_TRUE(db.recovery().files.imported.empty());
  ASSERT_EQ(db.recovery().files.set_aside, std::vector<fs::path>{file.string() + ".bad"});
  EXPECT_EQ(ReadBytes(file.string() + ".bad"), bytes);
  EXPECT_FALSE(fs::exists(file));
  ASSERT_EQ(db.recovery().problems.size(), 1u);
  EXPECT_NE(db.recovery().problems[0].find("checksum"), std::string::npos);
  EXPECT_EQ(db.ListEvents({.what = "recovery file refused"}).size(), 1u);
  EXPECT_EQ(db.LoadSamples(trial.id).size(), 60u);
  EXPECT_EQ(db.GetTrial(trial.id).status, TrialStatus::kIncomplete);
}

TEST(Database, RecoveryFileOfAnotherTrialWithTheSameIdIsKeptNotImported) {
  TempDir dir("hsc-storage");
  const RunningTrial trial(dir / "hsc.db");
  RecoveryData other = trial.Pending(true);
  other.trial_number = 2;  // e.g. a recovery directory beside a different copy of the database
  const fs::path file = WriteRecoveryFile(RecoveryDirectory(dir / "hsc.db"), other);
  Database db = Database::Open(dir / "hsc.db");
  EXPECT_TRUE(db.recovery().files.imported.empty());
  EXPECT_EQ(db.recovery().files.kept, std::vector<fs::path>{file});
  ASSERT_EQ(db.recovery().problems.size(), 1u);
  EXPECT_NE(db.recovery().problems[0].find("trial 2, attempt 1"), std::string::npos)
      << db.recovery().problems[0];
  EXPECT_TRUE(fs::exists(file));
  EXPECT_EQ(db.LoadSamples(trial.id).size(), 60u);
}

TEST(Database, RecoveryImportOnAFullDiskKeepsTheFileAndStillOpens) {
  TempDir dir("hsc-storage");
  const RunningTrial trial(dir / "hsc.db");
  std::int64_t pages = 0;
  {
    // An earlier open marked the trial incomplete (there was no file yet).
    Database db = Database::Open(dir / "hsc.db");
    pages = db.connection().QueryInt("PRAGMA page_count");
  }
  const fs::path file = WriteRecoveryFile(RecoveryDirectory(dir / "hsc.db"), trial.Pending(true));
  {
    Database db = Database::Open(dir / "hsc.db", {.max_page_count = pages});
    EXPECT_TRUE(db.recovery().files.imported.empty());
    EXPECT_EQ(db.recovery().files.kept, std::vector<fs::path>{file});
    ASSERT_FALSE(db.recovery().problems.empty());
    EXPECT_NE(db.recovery().problems[0].find("full"), std::string::npos);
    EXPECT_TRUE(fs::exists(file));
    EXPECT_EQ(db.LoadSamples(trial.id).size(), 60u);
    EXPECT_EQ(db.IntegrityCheck(), std::vector<std::string>{"ok"});
  }
  // Room again: imported, and the end is applied to the trial recovery had made incomplete.
  Database db = Database::Open(dir / "hsc.db");
  ASSERT_EQ(db.recovery().files.imported.size(), 1u);
  EXPECT_TRUE(db.recovery().files.imported[0].outcome_applied);
  EXPECT_EQ(db.GetTrial(trial.id).status, TrialStatus::kComplete);
  ExpectEverySampleOnce(db, trial.id);
  EXPECT_FALSE(fs::exists(file));
}

}  // namespace
}  // namespace hsc::storage
