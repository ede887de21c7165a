// Tests of storage/trial_writer_thread.cpp: chunks, failures and retries, rows, free space.
#include "hsc/storage/trial_writer.hpp"

#include <gtest/gtest.h>
#include <sys/statvfs.h>

#include <sstream>
#include <string>
#include <vector>

#include "hsc/tests/support/child_process.hpp"
#include "hsc/tests/support/temp_dir.hpp"
#include "trial_writer_rig.hpp"

namespace hsc::storage {
namespace {

using namespace hsc::storage::testing;
using hsc::test::ChildProcess;
using hsc::test::TempDir;
using hsc::test::WaitUntil;

TEST(TrialWriter, CommitsInChunksWhileTheTrialRuns) {
  TempDir dir("hsc-storage");
  WriterSetup setup(dir / "hsc.db");
  // A long period: only the sample counts make chunks here.
  TrialWriter writer(setup.db,
                     {.chunk_period = std::chrono::seconds(60), .chunk_filter_samples = 60});
  const TrialHandle trial = writer.BeginTrial(MakeTrial(setup.session.id, 1, 1));
  const std::int64_t id = RowId(writer, trial);
  for (int i = 0; i < 130; ++i) ASSERT_TRUE(writer.PushSample(trial, MakeSample(id, i)));
  // The counters are each atomic, not one snapshot: a chunk counts as committed a moment before
  // it stops counting as pending.
  ASSERT_TRUE(WaitUntil(
      [&] {
        const TrialWriterStats s = writer.stats();
        return s.samples_committed >= 120 && s.samples_pending <= 10;
      },
      std::chrono::seconds(10)));
  // Another program sees the committed chunks while the trial still runs.
  {
    Connection reader(dir / "hsc.db", false);
    EXPECT_EQ(
        reader.QueryInt("SELECT count(*) FROM samples WHERE trial_id = " + std::to_string(id)),
        120);
    EXPECT_EQ(reader.QueryInt("SELECT max(seq) FROM samples"), 119);
  }
  EXPECT_EQ(writer.stats().chunks_committed, 2u);
  EXPECT_EQ(writer.stats().samples_pending, 10u);
  writer.EndTrial(trial, MakeOutcome(id));
  ASSERT_TRUE(writer.Flush(std::chrono::seconds(10)));
  EXPECT_EQ(setup.db.LoadSamples(id).size(), 130u);
}

TEST(TrialWriter, DiskFullKeepsPendingSamplesAndRetriesUntilThereIsRoom) {
  TempDir dir("hsc-storage");
  WriterSetup setup(dir / "hsc.db");
  TrialWriter writer(setup.db, {.chunk_period = std::chrono::milliseconds(100)});
  const TrialHandle trial = writer.BeginTrial(MakeTrial(setup.session.id, 1, 1));
  const std::int64_t id = RowId(writer, trial);
  for (int i = 0; i < 60; ++i) ASSERT_TRUE(writer.PushSample(trial, MakeSample(id, i)));
  ASSERT_TRUE(writer.Flush(std::chrono::seconds(10)));
  const auto pages = setup.db.connection().QueryInt("PRAGMA page_count");
  writer.SetMaxPageCount(pages);
  for (int i = 60; i < 900; ++i) ASSERT_TRUE(writer.PushSample(trial, MakeSample(id, i)));
  ASSERT_TRUE(
      WaitUntil([&] { return writer.stats().commit_failures >= 2; }, std::chrono::seconds(10)));
  const TrialWriterStats full = writer.stats();
  EXPECT_NE(full.last_error.find("full"), std::string::npos) << full.last_error;
  EXPECT_EQ(full.samples_committed, 60u);
  EXPECT_EQ(full.samples_pending, 840u);
  EXPECT_EQ(setup.db.LoadSamples(id).size(), 60u);  // earlier data untouched
  EXPECT_EQ(setup.db.IntegrityCheck(), std::vector<std::string>{"ok"});
  writer.EndTrial(trial, MakeOutcome(id));
  EXPECT_FALSE(writer.Flush(std::chrono::milliseconds(300)));
  EXPECT_EQ(setup.db.GetTrial(id).status, core::TrialStatus::kRunning);
  // Room again: the kept samples and the trial's end go in.
  writer.SetMaxPageCount(1 << 30);
  ASSERT_TRUE(writer.Flush(std::chrono::seconds(10))) << writer.stats().last_error;
  const auto samples = setup.db.LoadSamples(id);
  ASSERT_EQ(samples.size(), 900u);
  EXPECT_EQ(samples[899].u_c_m_s2, MakeSample(id, 899).u_c_m_s2);
  EXPECT_EQ(setup.db.GetTrial(id).status, core::TrialStatus::kComplete);
}

// A chunk that finds the disk full is said to the operator at once (not only at the stop), once
// per run of failures, and so is the end of it.
TEST(TrialWriterFaults, AFailingCommitIsReportedAtOnceAndOnceAndSoIsItsEnd) {
  TempDir dir("hsc-storage");
  WriterSetup setup(dir / "hsc.db");
  Problems problems;
  TrialWriter writer(
      setup.db, {.chunk_period = std::chrono::milliseconds(100), .on_problem = problems.Sink()});
  const TrialHandle trial = writer.BeginTrial(MakeTrial(setup.session.id, 1, 1));
  const std::int64_t id = RowId(writer, trial);
  writer.SetMaxPageCount(setup.db.connection().QueryInt("PRAGMA page_count"));
  for (int i = 0; i < 900; ++i) ASSERT_TRUE(writer.PushSample(trial, MakeSample(id, i)));
  ASSERT_TRUE(
      WaitUntil([&] { return writer.stats().commit_failures >= 3; }, std::chrono::seconds(10)));
  EXPECT_TRUE(problems.Contains("storage: a commit failed (")) << writer.stats().last_error;
  {
    std::lock_guard lock(problems.mutex);
    EXPECT_EQ(problems.messages.size(), 1u) << "one message for a run of failures";
  }
  writer.SetMaxPageCount(1 << 30);
  ASSERT_TRUE(writer.Flush(std::chrono::seconds(10))) << writer.stats().last_error;
  EXPECT_TRUE(problems.Contains("storage: commits succeed again"));
  EXPECT_EQ(setup.db.LoadSamples(id).size(), 900u);
}

TEST(TrialWriter, FreeBytesAreThoseOfTheDatabasesFileSystem) {
  TempDir dir("hsc-storage");
  WriterSetup setup(dir / "hsc.db");
  TrialWriter writer(setup.db, {.free_space_period = std::chrono::milliseconds(10)});
  ASSERT_TRUE(WaitUntil([&] { return writer.free_bytes() >= 0; }, std::chrono::seconds(10)));
  struct statvfs fs {};
  ASSERT_EQ(statvfs(dir.path().c_str(), &fs), 0);
  const double total = static_cast<double>(fs.f_blocks) * static_cast<double>(fs.f_frsize);
  const double free_now = static_cast<double>(fs.f_bavail) * static_cast<double>(fs.f_frsize);
  EXPECT_GT(writer.free_bytes(), 0);
  EXPECT_LE(static_cast<double>(writer.free_bytes()), total);
  // Other programs write meanwhile; the two readings agree to well within a gigabyte.
  EXPECT_NEAR(static_cast<double>(writer.free_bytes()), free_now, 1e9);
}

// A full disk at the trial's start: the row is retried like a chunk, the operator is told, the
// samples are kept, and all of it goes in once there is room.
TEST(TrialWriter, RowThatFindsTheDiskFullIsRetriedAndReportedWithNothingLost) {
  TempDir dir("hsc-storage");
  WriterSetup setup(dir / "hsc.db");
  Problems problems;
  TrialWriter writer(
      setup.db, {.chunk_period = std::chrono::milliseconds(100), .on_problem = problems.Sink()});
  FillTheDisk(setup, writer);
  const std::int64_t trials_before = setup.db.connection().QueryInt("SELECT count(*) FROM trials");
  const TrialHandle trial = writer.BeginTrial(MakeTrial(setup.session.id, 1, 1));
  for (int i = 0; i < 300; ++i) ASSERT_TRUE(writer.PushSample(trial, MakeSample(7, i)));
  for (int i = 0; i < 3000; ++i)
    ASSERT_TRUE(writer.PushDeviceSample(trial, MakeDeviceSample(7, i)));
  writer.EndTrial(trial, MakeOutcome(7));
  ASSERT_TRUE(
      WaitUntil([&] { return writer.stats().commit_failures >= 2; }, std::chrono::seconds(10)));
  EXPECT_EQ(writer.row(trial).state, TrialRow::State::kWaiting);
  EXPECT_EQ(writer.stats().rows_waiting, 1u);
  EXPECT_TRUE(problems.Contains("waits for room")) << writer.stats().last_error;
  EXPECT_FALSE(writer.Flush(std::chrono::milliseconds(300)));
  EXPECT_EQ(setup.db.connection().QueryInt("SELECT count(*) FROM trials"), trials_before);
  writer.SetMaxPageCount(1 << 30);
  ASSERT_TRUE(writer.Flush(std::chrono::seconds(10))) << writer.stats().last_error;
  const TrialRow row = writer.row(trial);
  ASSERT_EQ(row.state, TrialRow::State::kWritten);
  EXPECT_TRUE(problems.Contains("written after all"));
  EXPECT_EQ(writer.stats().rows_waiting, 0u);
  EXPECT_EQ(setup.db.GetTrial(row.id).status, core::TrialStatus::kComplete);
  const auto samples = setup.db.LoadSamples(row.id);
  ASSERT_EQ(samples.size(), 300u);
  EXPECT_EQ(samples[299].u_c_m_s2, MakeSample(7, 299).u_c_m_s2);
  const auto device = setup.db.LoadDeviceSamples(row.id);
  ASSERT_EQ(device.size(), 3000u);
  EXPECT_EQ(device[2999].faults, MakeDeviceSample(7, 2999).faults);
  EXPECT_EQ(device[2999].mode, MakeDeviceSample(7, 2999).mode);
}

// A writer killed with SIGKILL mid-trial: the file stays sound, finished trials intact, the
// interrupted one becomes incomplete, and at most one chunk of what it had handed over is lost.
TEST(TrialWriter, KilledWriterLosesAtMostOneChunk) {
  TempDir dir("hsc-storage");
  const auto path = dir / "hsc.db";
  auto child = ChildProcess::Start({HSC_STORAGE_PROBE, "write", path.string(), "3"});
  const auto running = child->WaitForLine("running ", std::chrono::seconds(20));
  ASSERT_TRUE(running) << child->Output();
  const std::int64_t trial = std::stoll(running->substr(running->find(' ') + 1));
  ASSERT_TRUE(child->WaitForLine("handed 150 ", std::chrono::seconds(20))) << child->Output();
  ASSERT_EQ(kill(child->pid(), SIGKILL), 0);
  const auto status = child->WaitForExit(std::chrono::seconds(10));
  ASSERT_TRUE(status);
  EXPECT_EQ(status->signal, SIGKILL) << status->Describe();
  // The last report before the kill: handed over for certain.
  long long filter = 0;
  long long device = 0;
  {
    std::istringstream lines(child->Output());
    std::string line;
    while (std::getline(lines, line)) {
      if (line.rfind("handed ", 0) == 0 && line.find(' ', 7) != std::string::npos) {
        std::istringstream fields(line.substr(7));
        long long f = 0;
        long long d = 0;
        if (fields >> f >> d) {
          filter = f;
          device = d;
        }
      }
    }
  }
  ASSERT_GE(filter, 150);

  Database db = Database::Open(path);
  EXPECT_EQ(db.IntegrityCheck(), std::vector<std::string>{"ok"});
  EXPECT_EQ(db.recovery().trials_made_incomplete, std::vector<std::int64_t>{trial});
  const TrialRecord interrupted = db.GetTrial(trial);
  EXPECT_EQ(interrupted.status, core::TrialStatus::kIncomplete);
  const auto trials = db.ListTrialsOfSession(interrupted.session_id);
  ASSERT_EQ(trials.size(), 4u);
  for (const TrialRecord& t : trials) {
    if (t.id == trial) continue;
    EXPECT_EQ(t.status, core::TrialStatus::kComplete);
    ASSERT_TRUE(t.metrics);
    EXPECT_EQ(t.metrics->ergodic_metric, MakeOutcome(t.id).metrics->ergodic_metric);
    const auto samples = db.LoadSamples(t.id);
    ASSERT_EQ(samples.size(), 120u);
    for (int i = 0; i < 120; ++i) EXPECT_EQ(samples[i].x_c_m, MakeSample(t.id, i).x_c_m);
    EXPECT_EQ(db.LoadDeviceSamples(t.id).size(), 120u * 17);
  }
  const auto samples = db.LoadSamples(trial);
  const auto device_samples = db.LoadDeviceSamples(trial);
  EXPECT_GE(static_cast<long long>(samples.size()), filter - 60);
  EXPECT_GE(static_cast<long long>(device_samples.size()), device - 1000);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    EXPECT_EQ(samples[i].theta_rad, MakeSample(trial, static_cast<std::int64_t>(i)).theta_rad);
  }
}

}  // namespace
}  // namespace hsc::storage
