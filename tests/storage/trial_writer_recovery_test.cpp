// Tests of storage/trial_writer_recovery.cpp: what a stopped writer keeps in recovery files.
#include "hsc/storage/trial_writer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <string>

#include "hsc/tests/support/temp_dir.hpp"
#include "trial_writer_rig.hpp"

namespace hsc::storage {
namespace {

using namespace hsc::storage::testing;
using hsc::test::TempDir;

TEST(TrialWriter, DiskFullAtStopLeavesARecoveryFileThatTheNextOpenImports) {
  TempDir dir("hsc-storage");
  std::int64_t id = 0;
  {
    WriterSetup setup(dir / "hsc.db");
    TrialWriter writer(setup.db, {.chunk_period = std::chrono::milliseconds(100)});
    const TrialHandle trial = writer.BeginTrial(MakeTrial(setup.session.id, 1, 1));
    id = RowId(writer, trial);
    for (int i = 0; i < 60; ++i) ASSERT_TRUE(writer.PushSample(trial, MakeSample(id, i)));
    for (int i = 0; i < 1000; ++i)
      ASSERT_TRUE(writer.PushDeviceSample(trial, MakeDeviceSample(id, i)));
    ASSERT_TRUE(writer.Flush(std::chrono::seconds(10)));
    writer.SetMaxPageCount(setup.db.connection().QueryInt("PRAGMA page_count"));
    for (int i = 60; i < 300; ++i) ASSERT_TRUE(writer.PushSample(trial, MakeSample(id, i)));
    for (int i = 1000; i < 5000; ++i) {
      ASSERT_TRUE(writer.PushDeviceSample(trial, MakeDeviceSample(id, i)));
    }
    writer.EndTrial(trial, MakeOutcome(id));
    EXPECT_FALSE(writer.Flush(std::chrono::milliseconds(300)));
    const TrialWriterStats stopped = writer.Stop();
    EXPECT_EQ(stopped.recovery_files, 1u) << stopped.last_error;
    EXPECT_EQ(stopped.samples_to_recovery_file, 240u);
    EXPECT_EQ(stopped.device_samples_to_recovery_file, 4000u);
    EXPECT_EQ(stopped.outcomes_to_recovery_file, 1u);
    EXPECT_EQ(stopped.samples_lost + stopped.device_samples_lost + stopped.outcomes_lost, 0u);
    EXPECT_FALSE(writer.PushSample(trial, MakeSample(id, 300)));
    EXPECT_THROW(writer.EndTrial(trial, MakeOutcome(id)), StorageError);
    EXPECT_EQ(setup.db.LoadSamples(id).size(), 60u);
  }
  const auto file = RecoveryDirectory(dir / "hsc.db") / (std::to_string(id) + "-1.hscrec");
  ASSERT_TRUE(std::filesystem::exists(file));
  Database db = Database::Open(dir / "hsc.db");
  ASSERT_EQ(db.recovery().files.imported.size(), 1u);
  EXPECT_FALSE(std::filesystem::exists(file));
  const TrialRecord t = db.GetTrial(id);
  EXPECT_EQ(t.status, core::TrialStatus::kComplete);
  ASSERT_TRUE(t.metrics);
  EXPECT_EQ(t.metrics->shadow_pra, MakeOutcome(id).metrics->shadow_pra);
  const auto samples = db.LoadSamples(id);
  ASSERT_EQ(samples.size(), 300u);
  for (int i = 0; i < 300; ++i) EXPECT_EQ(samples[i].theta_rad, MakeSample(id, i).theta_rad) << i;
  const auto device = db.LoadDeviceSamples(id);
  ASSERT_EQ(device.size(), 5000u);
  for (int i = 0; i < 5000; ++i) {
    EXPECT_EQ(device[i].faults, MakeDeviceSample(id, i).faults) << i;
    EXPECT_EQ(device[i].mode, MakeDeviceSample(id, i).mode) << i;
  }
  EXPECT_EQ(db.ListEvents({.trial_id = id, .what = "samples recovered"}).size(), 1u);
}

TEST(TrialWriter, RecoveryFileThatCannotBeWrittenEitherIsReportedAsLost) {
  TempDir dir("hsc-storage");
  WriterSetup setup(dir / "hsc.db");
  std::ofstream(RecoveryDirectory(dir / "hsc.db")) << "a file where the directory would go";
  TrialWriter writer(setup.db, {.chunk_period = std::chrono::milliseconds(100)});
  const TrialHandle trial = writer.BeginTrial(MakeTrial(setup.session.id, 1, 1));
  const std::int64_t id = RowId(writer, trial);
  writer.SetMaxPageCount(setup.db.connection().QueryInt("PRAGMA page_count"));
  for (int i = 0; i < 90; ++i) ASSERT_TRUE(writer.PushSample(trial, MakeSample(id, i)));
  EXPECT_FALSE(writer.Flush(std::chrono::milliseconds(300)));
  const TrialWriterStats stopped = writer.Stop();
  EXPECT_EQ(stopped.recovery_files, 0u);
  EXPECT_EQ(stopped.samples_lost, 90u);
  EXPECT_EQ(stopped.last_error.rfind("LOST 90 samples", 0), 0u) << stopped.last_error;
  EXPECT_NE(stopped.last_error.find("hsc.db.recovery"), std::string::npos) << stopped.last_error;
}

// Still no room when the writer stops: the trial, row and all, goes to a recovery file, and the
// next open inserts the row, then its samples and its end.
TEST(TrialWriter, RowNeverWrittenGoesToTheRecoveryFileAndTheNextOpenInsertsIt) {
  TempDir dir("hsc-storage");
  std::int64_t session = 0;
  {
    WriterSetup setup(dir / "hsc.db");
    session = setup.session.id;
    TrialWriter writer(setup.db, {.chunk_period = std::chrono::milliseconds(100)});
    FillTheDisk(setup, writer);
    const TrialHandle trial = writer.BeginTrial(MakeTrial(session, 2, 3));
    for (int i = 0; i < 120; ++i) ASSERT_TRUE(writer.PushSample(trial, MakeSample(7, i)));
    for (int i = 0; i < 2000; ++i) {
      ASSERT_TRUE(writer.PushDeviceSample(trial, MakeDeviceSample(7, i)));
    }
    writer.EndTrial(trial, MakeOutcome(7));
    EXPECT_FALSE(writer.Flush(std::chrono::milliseconds(300)));
    const TrialWriterStats stopped = writer.Stop();
    EXPECT_EQ(stopped.recovery_files, 1u) << stopped.last_error;
    EXPECT_EQ(stopped.samples_to_recovery_file, 120u);
    EXPECT_EQ(stopped.device_samples_to_recovery_file, 2000u);
    EXPECT_EQ(stopped.outcomes_to_recovery_file, 1u);
    EXPECT_EQ(stopped.samples_lost + stopped.device_samples_lost + stopped.outcomes_lost, 0u);
  }
  ASSERT_TRUE(std::filesystem::exists(RecoveryDirectory(dir / "hsc.db") / "0-1.hscrec"));
  Database db = Database::Open(dir / "hsc.db");
  ASSERT_EQ(db.recovery().files.imported.size(), 1u)
      << ::testing::PrintToString(db.recovery().problems);
  const std::int64_t id = db.recovery().files.imported[0].trial_id;
  const TrialRecord t = db.GetTrial(id);
  EXPECT_EQ(t.session_id, session);
  EXPECT_EQ(t.set_number, 2);
  EXPECT_EQ(t.trial_number, 3);
  EXPECT_EQ(t.parameters_json, MakeTrial(session, 2, 3).parameters_json);
  EXPECT_EQ(t.status, core::TrialStatus::kComplete);
  ASSERT_TRUE(t.metrics);
  EXPECT_EQ(t.metrics->shadow_pra, MakeOutcome(7).metrics->shadow_pra);
  const auto samples = db.LoadSamples(id);
  ASSERT_EQ(samples.size(), 120u);
  for (int i = 0; i < 120; ++i) EXPECT_EQ(samples[i].x_c_m, MakeSample(7, i).x_c_m) << i;
  EXPECT_EQ(db.LoadDeviceSamples(id).size(), 2000u);
  const auto& incomplete = db.recovery().trials_made_incomplete;  // the filler trials only
  EXPECT_EQ(std::count(incomplete.begin(), incomplete.end(), id), 0);
}

// A row the database refuses (here: an unknown session; a bad record alike) is reported at once,
// and the trial's samples and end are kept in a recovery file with the row at the trial's end.
TEST(TrialWriter, RefusedRowIsReportedAndTheTrialIsKeptInARecoveryFile) {
  TempDir dir("hsc-storage");
  WriterSetup setup(dir / "hsc.db");
  Problems problems;
  TrialWriter writer(setup.db, {.on_problem = problems.Sink()});
  TrialRecord bad = MakeTrial(setup.session.id, 1, 1);
  bad.parameters_json = "[]";
  const TrialHandle refused_json = writer.BeginTrial(bad);
  const TrialHandle unknown = writer.BeginTrial(MakeTrial(setup.session.id + 50, 1, 2));
  for (int i = 0; i < 30; ++i) ASSERT_TRUE(writer.PushSample(unknown, MakeSample(7, i)));
  writer.EndTrial(unknown, MakeOutcome(7));
  ASSERT_TRUE(writer.Flush(std::chrono::seconds(10))) << writer.stats().last_error;
  EXPECT_EQ(writer.row(refused_json).state, TrialRow::State::kRefused);
  EXPECT_NE(writer.row(refused_json).error.find("not a JSON object"), std::string::npos);
  EXPECT_EQ(writer.row(unknown).state, TrialRow::State::kRefused);
  EXPECT_EQ(writer.stats().rows_refused, 2u);
  EXPECT_TRUE(problems.Contains("refused the row of trial (session " +
                                std::to_string(setup.session.id + 50) + ", set 1, trial 2"));
  EXPECT_EQ(setup.db.connection().QueryInt("SELECT count(*) FROM trials"), 0);
  // The ended one is on disk already; the other at the stop.
  EXPECT_EQ(writer.stats().recovery_files, 1u);
  const RecoveryData kept = ReadRecoveryFile(RecoveryDirectory(dir / "hsc.db") / "0-1.hscrec");
  EXPECT_EQ(kept.trial_id, 0);
  ASSERT_TRUE(kept.row.has_value());
  EXPECT_EQ(kept.row->session_id, setup.session.id + 50);
  ASSERT_EQ(kept.samples.size(), 30u);
  EXPECT_EQ(kept.samples[29].theta_rad, MakeSample(7, 29).theta_rad);
  ASSERT_TRUE(kept.outcome.has_value());
  EXPECT_NE(kept.reason.find("refused"), std::string::npos) << kept.reason;
  const TrialWriterStats stopped = writer.Stop();
  EXPECT_EQ(stopped.recovery_files, 2u);
  EXPECT_EQ(stopped.samples_lost + stopped.outcomes_lost, 0u);
}

}  // namespace
}  // namespace hsc::storage
