#include "hsc/storage/trial_writer.hpp"

#include <gtest/gtest.h>
#include <sys/statvfs.h>

#include <algorithm>
#include <atomic>
#include <fstream>
#include <functional>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "hsc/storage/database.hpp"
#include "hsc/storage/recovery_file.hpp"
#include "hsc/storage/sqlite_connection.hpp"
#include "hsc/storage/storage_error.hpp"
#include "hsc/tests/support/allocation_counter.hpp"
#include "hsc/tests/support/child_process.hpp"
#include "hsc/tests/support/temp_dir.hpp"
#include "hsc/tests/support/wait.hpp"
#include "storage_fixture.hpp"

namespace hsc::storage {
namespace {

using namespace hsc::storage::testing;
using hsc::test::ChildProcess;
using hsc::test::TempDir;
using hsc::test::WaitUntil;

// The trial's database id once its row is written (the samples' values depend on it).
std::int64_t RowId(const TrialWriter& writer, TrialHandle trial) {
  EXPECT_TRUE(WaitUntil([&] { return writer.row(trial).state != TrialRow::State::kWaiting; },
                        std::chrono::seconds(10)));
  const TrialRow row = writer.row(trial);
  EXPECT_EQ(row.state, TrialRow::State::kWritten) << row.error;
  return row.id;
}

struct WriterSetup {
  explicit WriterSetup(const std::filesystem::path& path) : db(Database::Open(path)) {
    const StudyRecord study = MakeStudy(db);
    session = MakeSession(db, MakeParticipant(db, study.id, "P1").id);
  }
  Database db;
  SessionRecord session;
};

TEST(TrialWriter, WritesTheWholeTrialRunningFirstThenComplete) {
  TempDir dir("hsc-storage");
  WriterSetup setup(dir / "hsc.db");
  TrialWriter writer(setup.db, {.device_encoding = DeviceEncoding::kZlibFloat32});
  const TrialHandle trial = writer.BeginTrial(MakeTrial(setup.session.id, 1, 1));
  const std::int64_t id = RowId(writer, trial);
  EXPECT_EQ(setup.db.GetTrial(id).status, TrialStatus::kRunning);
  for (int i = 0; i < 150; ++i) {
    ASSERT_TRUE(writer.PushSample(trial, MakeSample(id, i)));
    for (int d = 0; d < 17; ++d)
      ASSERT_TRUE(writer.PushDeviceSample(trial, MakeDeviceSample(id, i * 17 + d)));
  }
  writer.EndTrial(trial, MakeOutcome(id));
  ASSERT_TRUE(writer.Flush(std::chrono::seconds(10))) << writer.stats().last_error;
  const TrialRecord t = setup.db.GetTrial(id);
  EXPECT_EQ(t.status, TrialStatus::kComplete);
  EXPECT_EQ(t.metrics.shadow_pra, MakeOutcome(id).metrics.shadow_pra);
  EXPECT_EQ(t.samples_dropped, 0);
  const auto samples = setup.db.LoadSamples(id);
  ASSERT_EQ(samples.size(), 150u);
  for (int i = 0; i < 150; ++i) EXPECT_EQ(samples[i].theta_rad, MakeSample(id, i).theta_rad) << i;
  const auto device = setup.db.LoadDeviceSamples(id);
  ASSERT_EQ(device.size(), 150u * 17);
  for (std::size_t i = 0; i < device.size(); ++i) {
    EXPECT_EQ(device[i].force_n, MakeDeviceSample(id, static_cast<std::int64_t>(i)).force_n) << i;
  }
  EXPECT_EQ(writer.stats().samples_committed, 150u);
  EXPECT_EQ(writer.stats().device_samples_committed, 150u * 17);
}

TEST(TrialWriter, CommitsInChunksWhileTheTrialRuns) {
  TempDir dir("hsc-storage");
  WriterSetup setup(dir / "hsc.db");
  // A long period: only the sample counts make chunks here.
  TrialWriter writer(setup.db,
                     {.chunk_period = std::chrono::seconds(60), .chunk_filter_samples = 60});
  const TrialHandle trial = writer.BeginTrial(MakeTrial(setup.session.id, 1, 1));
  const std::int64_t id = RowId(writer, trial);
  for (int i = 0; i < 130; ++i) ASSERT_TRUE(writer.PushSample(trial, MakeSample(id, i)));
  ASSERT_TRUE(
      WaitUntil([&] { return writer.stats().samples_committed >= 120; }, std::chrono::seconds(10)));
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

TEST(TrialWriter, PushAllocatesNothingAndNeverWaits) {
  TempDir dir("hsc-storage");
  WriterSetup setup(dir / "hsc.db");
  TrialWriter writer(setup.db);
  const TrialHandle trial = writer.BeginTrial(MakeTrial(setup.session.id, 1, 1));
  const std::int64_t id = RowId(writer, trial);
  const SampleRecord sample = MakeSample(id, 1);
  const DeviceSample device = MakeDeviceSample(id, 1);
  std::uint64_t accepted = 0;
  {
    hsc::test::ScopedAllocationCounter counter;
    for (int i = 0; i < 600; ++i) {
      accepted += writer.PushSample(trial, sample) ? 1 : 0;
      for (int d = 0; d < 17; ++d) accepted += writer.PushDeviceSample(trial, device) ? 1 : 0;
    }
    EXPECT_EQ(counter.allocations(), 0u);
  }
  writer.EndTrial(trial, MakeOutcome(id));
  ASSERT_TRUE(writer.Flush(std::chrono::seconds(10)));
  EXPECT_EQ(accepted, 600u * 18);
}

TEST(TrialWriter, FullQueueRefusesCountsAndFlagsTheTrial) {
  TempDir dir("hsc-storage");
  WriterSetup setup(dir / "hsc.db");
  // The writer looks at the queues only every 30 s (or when a command comes), so eight pushes
  // fill the filter queue deterministically.
  TrialWriter writer(setup.db,
                     {.filter_queue_capacity = 8, .poll_period = std::chrono::seconds(30)});
  const TrialHandle trial = writer.BeginTrial(MakeTrial(setup.session.id, 1, 1));
  const std::int64_t id = RowId(writer, trial);
  int accepted = 0;
  for (int i = 0; i < 20; ++i) accepted += writer.PushSample(trial, MakeSample(id, i)) ? 1 : 0;
  EXPECT_EQ(accepted, 8);
  EXPECT_EQ(writer.stats().samples_dropped, 12u);
  writer.EndTrial(trial, MakeOutcome(id));
  ASSERT_TRUE(writer.Flush(std::chrono::seconds(10)));
  EXPECT_EQ(setup.db.GetTrial(id).samples_dropped, 12);
  EXPECT_EQ(setup.db.LoadSamples(id).size(), 8u);
  // The next trial starts with a clean count.
  const TrialHandle next_trial = writer.BeginTrial(MakeTrial(setup.session.id, 1, 2));
  const std::int64_t next = RowId(writer, next_trial);
  writer.EndTrial(next_trial, MakeOutcome(next));
  ASSERT_TRUE(writer.Flush(std::chrono::seconds(10)));
  EXPECT_EQ(setup.db.GetTrial(next).samples_dropped, 0);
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
  EXPECT_EQ(setup.db.GetTrial(id).status, TrialStatus::kRunning);
  // Room again: the kept samples and the trial's end go in.
  writer.SetMaxPageCount(1 << 30);
  ASSERT_TRUE(writer.Flush(std::chrono::seconds(10))) << writer.stats().last_error;
  const auto samples = setup.db.LoadSamples(id);
  ASSERT_EQ(samples.size(), 900u);
  EXPECT_EQ(samples[899].u_c_m_s2, MakeSample(id, 899).u_c_m_s2);
  EXPECT_EQ(setup.db.GetTrial(id).status, TrialStatus::kComplete);
}

// The writer stops while the disk is still full: what it could not commit goes to a recovery
// file, and the next open (with room) imports it, so every sample handed over is stored once.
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
  EXPECT_EQ(t.status, TrialStatus::kComplete);
  EXPECT_EQ(t.metrics.shadow_pra, MakeOutcome(id).metrics.shadow_pra);
  const auto samples = db.LoadSamples(id);
  ASSERT_EQ(samples.size(), 300u);
  for (int i = 0; i < 300; ++i) EXPECT_EQ(samples[i].theta_rad, MakeSample(id, i).theta_rad) << i;
  const auto device = db.LoadDeviceSamples(id);
  ASSERT_EQ(device.size(), 5000u);
  for (int i = 0; i < 5000; ++i) EXPECT_EQ(device[i].flags, MakeDeviceSample(id, i).flags) << i;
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

TEST(TrialWriter, SamplesForATrialThatIsNotOpenAreCountedNotStored) {
  TempDir dir("hsc-storage");
  WriterSetup setup(dir / "hsc.db");
  TrialWriter writer(setup.db);
  EXPECT_TRUE(writer.PushSample(TrialHandle{999}, MakeSample(1, 1)));
  ASSERT_TRUE(writer.Flush(std::chrono::seconds(10)));
  EXPECT_EQ(writer.stats().orphan_samples, 1u);
  EXPECT_EQ(setup.db.connection().QueryInt("SELECT count(*) FROM samples"), 0);
}

// The runner pushes a trial's first sample right after BeginTrial returns, while the writer may
// be between registering the begun trials and draining the queues: those samples belong to the
// new trial all the same (they were once counted as orphans and lost, the trial still complete).
TEST(TrialWriterFaults, SamplesPushedRightAfterBeginTrialAreNeverOrphaned) {
  TempDir dir("hsc-storage");
  WriterSetup setup(dir / "hsc.db");
  TrialWriter writer(setup.db, {.filter_queue_capacity = 1 << 18});
  // A long trial whose samples keep the writer draining the queue while the short trials begin
  // (each short trial's end wakes the writer, which then pops the long one's samples).
  const TrialHandle background = writer.BeginTrial(MakeTrial(setup.session.id, 2, 1));
  constexpr int kTrials = 100;
  constexpr int kSamples = 3;
  std::vector<TrialHandle> trials;
  std::uint64_t background_samples = 0;
  for (int t = 0; t < kTrials; ++t) {
    const TrialHandle trial = writer.BeginTrial(MakeTrial(setup.session.id, 1, t + 1));
    for (int i = 0; i < kSamples; ++i) ASSERT_TRUE(writer.PushSample(trial, MakeSample(t, i)));
    writer.EndTrial(trial, MakeOutcome(t));
    trials.push_back(trial);
    for (int i = 0; i < 400; ++i) {
      if (writer.PushSample(background, MakeSample(0, i))) ++background_samples;
    }
  }
  writer.EndTrial(background, MakeOutcome(0));
  ASSERT_TRUE(writer.Flush(std::chrono::seconds(60))) << writer.stats().last_error;
  EXPECT_EQ(writer.stats().orphan_samples, 0u);
  EXPECT_EQ(writer.stats().samples_committed, kTrials * kSamples + background_samples);
  for (const TrialHandle trial : trials) {
    const TrialRow row = writer.row(trial);
    ASSERT_EQ(row.state, TrialRow::State::kWritten) << row.error;
    ASSERT_EQ(setup.db.LoadSamples(row.id).size(), std::size_t{kSamples}) << "trial " << row.id;
  }
}

// Messages the writer reports to the operator, collected from its thread.
struct Problems {
  std::function<void(const std::string&)> Sink() {
    return [this](const std::string& message) {
      std::lock_guard lock(mutex);
      messages.push_back(message);
    };
  }
  bool Contains(const std::string& text) {
    std::lock_guard lock(mutex);
    return std::any_of(messages.begin(), messages.end(),
                       [&](const std::string& m) { return m.find(text) != std::string::npos; });
  }
  std::mutex mutex;
  std::vector<std::string> messages;
};

// Fills the database to a page limit for both connections, down to the last trial row that fits,
// so that the writer's next trial row finds the disk full. The filler trials stay `running`.
void FillTheDisk(WriterSetup& setup, TrialWriter& writer) {
  const std::int64_t pages = setup.db.connection().QueryInt("PRAGMA page_count");
  setup.db.SetMaxPageCount(pages);
  writer.SetMaxPageCount(pages);
  int number = 100;
  for (const std::size_t padding : {2000u, 200u, 0u}) {
    for (int i = 0; i < 10000; ++i) {
      TrialRecord filler = MakeTrial(setup.session.id, 9, ++number);
      filler.assistance += std::string(padding, 'x');
      try {
        setup.db.BeginTrial(filler);
      } catch (const DiskFullError&) {
        break;
      }
    }
  }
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

// A disk that stalls (here: another connection holds the write lock, so the writer thread sits
// in SQLite's busy wait): BeginTrial still returns at once, the trial's samples wait in memory,
// and everything lands in order once the disk is back.
TEST(TrialWriter, BeginTrialReturnsAtOnceWhileTheDiskStallsAndTheSamplesLandAfterwards) {
  TempDir dir("hsc-storage");
  WriterSetup setup(dir / "hsc.db");
  TrialWriter writer(setup.db, {.chunk_filter_samples = 20});
  TrialHandle trial;
  {
    Connection other(dir / "hsc.db", false);
    const Transaction stall(other);  // BEGIN IMMEDIATE: the write lock, until rolled back
    trial = writer.BeginTrial(MakeTrial(setup.session.id, 1, 1));
    // Returned while the row cannot have been written.
    EXPECT_EQ(writer.row(trial).state, TrialRow::State::kWaiting);
    EXPECT_EQ(setup.db.connection().QueryInt("SELECT count(*) FROM trials"), 0);
    for (int i = 0; i < 90; ++i) ASSERT_TRUE(writer.PushSample(trial, MakeSample(7, i)));
    writer.EndTrial(trial, MakeOutcome(7));
    EXPECT_EQ(writer.row(trial).state, TrialRow::State::kWaiting);
  }  // rolled back: the disk is back
  ASSERT_TRUE(writer.Flush(std::chrono::seconds(10))) << writer.stats().last_error;
  const TrialRow row = writer.row(trial);
  ASSERT_EQ(row.state, TrialRow::State::kWritten) << row.error;
  const TrialRecord t = setup.db.GetTrial(row.id);
  EXPECT_EQ(t.status, TrialStatus::kComplete);
  EXPECT_EQ(t.metrics.ergodic_metric, MakeOutcome(7).metrics.ergodic_metric);
  const auto samples = setup.db.LoadSamples(row.id);
  ASSERT_EQ(samples.size(), 90u);
  for (int i = 0; i < 90; ++i) EXPECT_EQ(samples[i].theta_rad, MakeSample(7, i).theta_rad) << i;
  EXPECT_EQ(writer.stats().orphan_samples, 0u);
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
  EXPECT_EQ(setup.db.GetTrial(row.id).status, TrialStatus::kComplete);
  const auto samples = setup.db.LoadSamples(row.id);
  ASSERT_EQ(samples.size(), 300u);
  EXPECT_EQ(samples[299].u_c_m_s2, MakeSample(7, 299).u_c_m_s2);
  const auto device = setup.db.LoadDeviceSamples(row.id);
  ASSERT_EQ(device.size(), 3000u);
  EXPECT_EQ(device[2999].flags, MakeDeviceSample(7, 2999).flags);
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
  EXPECT_EQ(t.status, TrialStatus::kComplete);
  EXPECT_EQ(t.metrics.shadow_pra, MakeOutcome(7).metrics.shadow_pra);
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

TEST(TrialWriter, EndTrialCompletesTheOutcomeOnTheWriterThread) {
  TempDir dir("hsc-storage");
  WriterSetup setup(dir / "hsc.db");
  TrialWriter writer(setup.db);
  const TrialHandle trial = writer.BeginTrial(MakeTrial(setup.session.id, 1, 1));
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(writer.PushSample(trial, MakeSample(7, i)));
  std::atomic<bool> on_caller_thread{true};
  const std::thread::id caller = std::this_thread::get_id();
  TrialOutcome partial;
  partial.timing.ticks = 10.0;
  writer.EndTrial(trial, partial, [&](TrialOutcome& outcome) {
    on_caller_thread = std::this_thread::get_id() == caller;
    outcome.metrics.rms_error = 0.25;
  });
  ASSERT_TRUE(writer.Flush(std::chrono::seconds(10))) << writer.stats().last_error;
  EXPECT_FALSE(on_caller_thread.load());
  const TrialRecord t = setup.db.GetTrial(writer.row(trial).id);
  EXPECT_EQ(t.status, TrialStatus::kComplete);
  EXPECT_EQ(t.metrics.rms_error, 0.25);
  EXPECT_EQ(t.timing.ticks, 10.0);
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
  EXPECT_EQ(interrupted.status, TrialStatus::kIncomplete);
  const auto trials = db.ListTrialsOfSession(interrupted.session_id);
  ASSERT_EQ(trials.size(), 4u);
  for (const TrialRecord& t : trials) {
    if (t.id == trial) continue;
    EXPECT_EQ(t.status, TrialStatus::kComplete);
    EXPECT_EQ(t.metrics.ergodic_metric, MakeOutcome(t.id).metrics.ergodic_metric);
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
