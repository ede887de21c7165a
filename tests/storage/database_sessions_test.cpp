// Tests of storage/database_sessions.cpp: sessions, trials and their samples.
#include <gtest/gtest.h>

#include <span>
#include <stdexcept>
#include <thread>

#include "hsc/storage/database.hpp"
#include "hsc/storage/sqlite_connection.hpp"
#include "hsc/storage/storage_error.hpp"
#include "hsc/tests/support/temp_dir.hpp"
#include "storage_fixture.hpp"
#include "test_util.hpp"

namespace hsc::storage {
namespace {

using namespace hsc::storage::testing;
using hsc::test::TempDir;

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
  aborted.status = core::TrialStatus::kAborted;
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
  EXPECT_EQ(trials[0].status, core::TrialStatus::kComplete);
  ASSERT_TRUE(trials[0].metrics);
  EXPECT_EQ(trials[0].metrics->ergodic_metric, MakeOutcome(t1).metrics->ergodic_metric);
  EXPECT_EQ(trials[0].metrics->pra, MakeOutcome(t1).metrics->pra);
  EXPECT_EQ(trials[0].timing.tick_jitter_p99_s, 2.5e-4);
  EXPECT_EQ(trials[1].status, core::TrialStatus::kAborted);
  EXPECT_EQ(trials[1].status_reason, "participant asked to stop");
  EXPECT_FALSE(trials[1].metrics);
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
  no_reason.status = core::TrialStatus::kAborted;
  EXPECT_THROW(db.EndTrial(id, no_reason), std::invalid_argument);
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

TEST(Database, ASampleReaderOnAnotherThreadReadsWhatIsCommittedWhileTheDatabaseWrites) {
  TempDir dir("hsc-storage");
  Database db = Database::Open(dir / "hsc.db");
  const StudyRecord study = MakeStudy(db);
  const ParticipantRecord p = MakeParticipant(db, study.id, "P001");
  const SessionRecord s = MakeSession(db, p.id, 1);
  const std::int64_t first = db.BeginTrial(MakeTrial(s.id, 1, 1));
  std::vector<SampleRecord> samples;
  for (int i = 0; i < 600; ++i) samples.push_back(MakeSample(first, i));
  std::vector<core::DeviceSample> device;
  for (int i = 0; i < 1000; ++i) device.push_back(MakeDeviceSample(first, i));
  const DeviceSampleChunk chunk = EncodeDeviceChunk(device, DeviceEncoding::kZlibFloat32);
  db.AppendSamples(first, 0, samples, &chunk, 0);
  db.EndTrial(first, MakeOutcome(first));

  SampleReader reader = db.OpenSampleReader();
  std::vector<SampleRecord> read;
  std::vector<core::DeviceSample> read_device;
  // The reader's thread reads the first trial again and again while this thread writes another.
  std::thread other([&] {
    for (int round = 0; round < 20; ++round) {
      read = reader.LoadSamples(first);
      read_device = reader.LoadDeviceSamples(first);
    }
  });
  const std::int64_t second = db.BeginTrial(MakeTrial(s.id, 1, 2));
  for (int chunk_index = 0; chunk_index < 10; ++chunk_index) {
    std::vector<SampleRecord> more;
    for (int i = 0; i < 60; ++i) more.push_back(MakeSample(second, 60 * chunk_index + i));
    db.AppendSamples(second, 60 * chunk_index, more);
  }
  other.join();

  EXPECT_EQ(read.size(), samples.size());
  for (std::size_t i = 0; i < std::min(read.size(), samples.size()); ++i) {
    EXPECT_EQ(read[i].theta_rad, samples[i].theta_rad) << i;
    EXPECT_EQ(read[i].u_c_m_s2, samples[i].u_c_m_s2) << i;
    EXPECT_EQ(read[i].criterion_value, samples[i].criterion_value) << i;
  }
  const std::vector<core::DeviceSample> expected_device = db.LoadDeviceSamples(first);
  ASSERT_EQ(read_device.size(), expected_device.size());
  for (std::size_t i = 0; i < read_device.size(); ++i) {
    EXPECT_EQ(read_device[i].force_n[0], expected_device[i].force_n[0]) << i;
    EXPECT_EQ(read_device[i].p_m, expected_device[i].p_m) << i;
  }
  // Committed on the other connection: the reader sees it on its next read.
  EXPECT_EQ(reader.LoadSamples(second).size(), 600u);
  EXPECT_TRUE(reader.LoadSamples(first + 99).empty());
}

}  // namespace
}  // namespace hsc::storage
