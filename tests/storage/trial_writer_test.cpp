#include "hsc/storage/trial_writer.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

#include "hsc/tests/support/allocation_counter.hpp"
#include "hsc/tests/support/temp_dir.hpp"
#include "trial_writer_rig.hpp"

namespace hsc::storage {
namespace {

using namespace hsc::storage::testing;
using hsc::test::TempDir;

TEST(TrialWriter, WritesTheWholeTrialRunningFirstThenComplete) {
  TempDir dir("hsc-storage");
  WriterSetup setup(dir / "hsc.db");
  TrialWriter writer(setup.db, {.device_encoding = DeviceEncoding::kZlibFloat32});
  const TrialHandle trial = writer.BeginTrial(MakeTrial(setup.session.id, 1, 1));
  const std::int64_t id = RowId(writer, trial);
  EXPECT_EQ(setup.db.GetTrial(id).status, core::TrialStatus::kRunning);
  for (int i = 0; i < 150; ++i) {
    ASSERT_TRUE(writer.PushSample(trial, MakeSample(id, i)));
    for (int d = 0; d < 17; ++d)
      ASSERT_TRUE(writer.PushDeviceSample(trial, MakeDeviceSample(id, i * 17 + d)));
  }
  writer.EndTrial(trial, MakeOutcome(id));
  ASSERT_TRUE(writer.Flush(std::chrono::seconds(10))) << writer.stats().last_error;
  const TrialRecord t = setup.db.GetTrial(id);
  EXPECT_EQ(t.status, core::TrialStatus::kComplete);
  ASSERT_TRUE(t.metrics);
  EXPECT_EQ(t.metrics->shadow_pra, MakeOutcome(id).metrics->shadow_pra);
  EXPECT_EQ(t.samples_dropped, 0);
  const auto samples = setup.db.LoadSamples(id);
  ASSERT_EQ(samples.size(), 150u);
  for (int i = 0; i < 150; ++i) EXPECT_EQ(samples[i].theta_rad, MakeSample(id, i).theta_rad) << i;
  const auto device = setup.db.LoadDeviceSamples(id);
  ASSERT_EQ(device.size(), 150u * 17);
  for (std::size_t i = 0; i < device.size(); ++i) {
    EXPECT_EQ(device[i].force_n[0], MakeDeviceSample(id, static_cast<std::int64_t>(i)).force_n[0])
        << i;
  }
  EXPECT_EQ(writer.stats().samples_committed, 150u);
  EXPECT_EQ(writer.stats().device_samples_committed, 150u * 17);
}

TEST(TrialWriter, PushAllocatesNothingAndNeverWaits) {
  TempDir dir("hsc-storage");
  WriterSetup setup(dir / "hsc.db");
  TrialWriter writer(setup.db);
  const TrialHandle trial = writer.BeginTrial(MakeTrial(setup.session.id, 1, 1));
  const std::int64_t id = RowId(writer, trial);
  const SampleRecord sample = MakeSample(id, 1);
  const core::DeviceSample device = MakeDeviceSample(id, 1);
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
  EXPECT_EQ(t.status, core::TrialStatus::kComplete);
  ASSERT_TRUE(t.metrics);
  EXPECT_EQ(t.metrics->ergodic_metric, MakeOutcome(7).metrics->ergodic_metric);
  const auto samples = setup.db.LoadSamples(row.id);
  ASSERT_EQ(samples.size(), 90u);
  for (int i = 0; i < 90; ++i) EXPECT_EQ(samples[i].theta_rad, MakeSample(7, i).theta_rad) << i;
  EXPECT_EQ(writer.stats().orphan_samples, 0u);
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
    outcome.metrics.emplace().rms_error = 0.25;
  });
  ASSERT_TRUE(writer.Flush(std::chrono::seconds(10))) << writer.stats().last_error;
  EXPECT_FALSE(on_caller_thread.load());
  const TrialRecord t = setup.db.GetTrial(writer.row(trial).id);
  EXPECT_EQ(t.status, core::TrialStatus::kComplete);
  ASSERT_TRUE(t.metrics);
  EXPECT_EQ(t.metrics->rms_error, 0.25);
  EXPECT_EQ(t.timing.ticks, 10.0);
}

}  // namespace
}  // namespace hsc::storage
