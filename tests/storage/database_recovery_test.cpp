// Tests of storage/database_recovery.cpp: what an open repairs (running trials and sessions,
// recovery files).
#include <gtest/gtest.h>

#include "hsc/storage/database.hpp"
#include "hsc/storage/recovery_file.hpp"
#include "hsc/storage/sqlite_connection.hpp"
#include "hsc/storage/storage_error.hpp"
#include "hsc/tests/support/temp_dir.hpp"
#include "storage_fixture.hpp"
#include "test_util.hpp"

namespace hsc::storage {
namespace {

namespace fs = std::filesystem;
using namespace hsc::storage::testing;
using hsc::test::TempDir;

TEST(Database, RecoveryMakesRunningTrialsIncompleteKeepsSamplesAndAudits) {
  TempDir dir("hsc-storage");
  std::int64_t running = 0;
  std::int64_t done = 0;
  std::int64_t participant = 0;
  std::int64_t session = 0;
  {
    Database db = Database::Open(dir / "hsc.db");
    const StudyRecord study = MakeStudy(db);
    MakeParticipant(db, study.id, "P0");  // so that the participant's id is not the session's
    participant = MakeParticipant(db, study.id, "P1").id;
    session = MakeSession(db, participant).id;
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
  EXPECT_EQ(db.GetTrial(running).status, core::TrialStatus::kIncomplete);
  EXPECT_FALSE(db.GetTrial(running).status_reason.empty());
  EXPECT_EQ(db.GetTrial(done).status, core::TrialStatus::kComplete);
  EXPECT_EQ(db.LoadSamples(running).size(), 120u);
  EXPECT_EQ(db.ListEvents({.trial_id = running, .what = "trial incomplete"}).size(), 1u);
  EXPECT_EQ(db.GetSession(session).status, SessionStatus::kIncomplete);
  EXPECT_TRUE(db.CompletedSessionNumbers(db.GetSession(session).participant_id).empty());
  // Each row made incomplete has its reason and one audit event naming it and what it belongs
  // to: a trial and its session, a session and its participant.
  EXPECT_EQ(db.GetTrial(running).status_reason,
            "the program ended during the trial; samples committed before are kept");
  EXPECT_EQ(db.GetSession(session).status_reason, "the program ended during the session");
  const auto only_event = [&](const char* what) {
    const std::vector<AuditEvent> events = db.ListEvents({.what = what});
    EXPECT_EQ(events.size(), 1u) << what;
    return events.empty() ? AuditEvent{} : events.front();
  };
  const AuditEvent trial_event = only_event("trial incomplete");
  const AuditEvent session_event = only_event("session incomplete");
  for (const AuditEvent& e : {trial_event, session_event}) {
    EXPECT_EQ(e.who, "hsc recovery") << e.what;
    EXPECT_EQ(e.why, "found running when the database was opened") << e.what;
  }
  EXPECT_EQ(trial_event.trial_id, running);
  EXPECT_EQ(trial_event.session_id, session);
  EXPECT_FALSE(trial_event.participant_id);
  EXPECT_EQ(session_event.session_id, session);
  EXPECT_EQ(session_event.participant_id, participant);
  EXPECT_FALSE(session_event.trial_id);
  ASSERT_NE(participant, session);
  EXPECT_EQ(session_event.at, trial_event.at) << "one repair, one time";
  EXPECT_LT(trial_event.id, session_event.id) << "trials first, then sessions";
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
    std::vector<core::DeviceSample> device;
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
    EXPECT_EQ(device[i].force_n[0], MakeDeviceSample(trial, i).force_n[0]) << i;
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
    EXPECT_EQ(t.status, core::TrialStatus::kComplete);
    ASSERT_TRUE(t.metrics);
    EXPECT_EQ(t.metrics->rms_error, MakeOutcome(trial.id).metrics->rms_error);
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
  EXPECT_EQ(db.GetTrial(trial.id).status, core::TrialStatus::kComplete);
  EXPECT_FALSE(fs::exists(file));
}

TEST(Database, RecoveryFileWithoutAnEndIsImportedBeforeTheTrialIsMarkedIncomplete) {
  TempDir dir("hsc-storage");
  const RunningTrial trial(dir / "hsc.db");
  WriteRecoveryFile(RecoveryDirectory(dir / "hsc.db"), trial.Pending(false));
  Database db = Database::Open(dir / "hsc.db");
  EXPECT_EQ(db.recovery().trials_made_incomplete, std::vector<std::int64_t>{trial.id});
  EXPECT_EQ(db.GetTrial(trial.id).status, core::TrialStatus::kIncomplete);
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
  EXPECT_EQ(db.GetTrial(trial.id).status, core::TrialStatus::kIncomplete);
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
  EXPECT_EQ(db.GetTrial(trial.id).status, core::TrialStatus::kComplete);
  ExpectEverySampleOnce(db, trial.id);
  EXPECT_FALSE(fs::exists(file));
}

}  // namespace
}  // namespace hsc::storage
