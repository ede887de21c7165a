#include "hsc/app/session/storage_sink.hpp"

#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "../../storage/storage_fixture.hpp"  // a study, participant and session row
#include "hsc/app/session/trial_parameters.hpp"
#include "hsc/core/filter/shared_control.hpp"
#include "hsc/storage/database.hpp"
#include "hsc/storage/sqlite_connection.hpp"
#include "hsc/tests/support/temp_dir.hpp"
#include "hsc/tests/support/wait.hpp"

namespace hsc::app {
namespace {

using hsc::test::TempDir;
using hsc::test::WaitUntil;

struct SinkSetup {
  explicit SinkSetup(const std::filesystem::path& path) : db(storage::Database::Open(path)) {
    const storage::StudyRecord study = storage::testing::MakeStudy(db);
    session =
        storage::testing::MakeSession(db, storage::testing::MakeParticipant(db, study.id, "P1").id)
            .id;
    control.controller = core::NominalControllerDefaults();
    control.criterion.kind = core::CriterionKind::kMig;
  }
  TrialBegin Begin() const {
    TrialBegin begin;
    begin.assistance = "mig";
    begin.control = &control;
    begin.metrics = &metrics;
    return begin;
  }
  storage::Database db;
  std::int64_t session = 0;
  core::SharedControlParams control;
  core::MetricParams metrics;
  RunnerTimings timings;
  DeviceSetup setup;
};

// A swing-up that reaches the success region half way, with some actions, judged by an applied
// and a shadow criterion.
std::shared_ptr<TrialSamples> Samples(const core::MetricParams& params, int n) {
  auto samples = std::make_shared<TrialSamples>();
  samples->params = params;
  for (int i = 0; i < n; ++i) {
    core::MetricSample s;
    s.x[core::kTheta] = 3.0 * (1.0 - static_cast<double>(i) / (n / 2));
    if (i >= n / 2) s.x[core::kTheta] = 0.01;
    s.u_user = i % 3 == 0 ? 2.0 : 0.0;
    s.criterion_evaluated = true;
    s.accepted = i % 6 != 0;
    s.shadow_evaluated = true;
    s.shadow_accepted = i % 9 != 0;
    samples->samples.push_back(s);
  }
  samples->in_use = true;
  return samples;
}

TickRecord Tick(int i) {
  TickRecord r;
  r.period = i;
  r.t_s = (i + 1) / 60.0;
  r.u_user = 0.1 * i;
  return r;
}

// The metrics stored are ComputeTrialMetrics of the samples handed over, computed on the
// writer's thread; the buffer is released to the runner afterwards.
TEST(StorageTrialSink, StoresTheMetricsOfTheHandedOverSamplesAndReleasesTheirBuffer) {
  TempDir dir("hsc-sink");
  SinkSetup setup(dir / "hsc.db");
  storage::TrialWriter writer(setup.db);
  StorageTrialSink sink(writer, setup.session, setup.timings, setup.setup, "operator:test", false);
  sink.BeginTrial(setup.Begin());
  for (int i = 0; i < 120; ++i) ASSERT_TRUE(sink.Push(Tick(i)));
  TrialEnd end;
  end.samples = Samples(setup.metrics, 120);
  end.timing.filter_ticks = 120;
  end.timing.max_period_error_s = 0.002;
  const std::shared_ptr<TrialSamples> samples = end.samples;
  sink.EndTrial(end);
  ASSERT_TRUE(writer.Flush(std::chrono::seconds(10))) << writer.stats().last_error;
  EXPECT_FALSE(samples->in_use.load());
  const storage::TrialRow row = writer.row(sink.trial());
  ASSERT_EQ(row.state, storage::TrialRow::State::kWritten);
  const storage::TrialRecord t = setup.db.GetTrial(row.id);
  const core::TrialMetrics expected = core::ComputeTrialMetrics(samples->samples, setup.metrics);
  EXPECT_EQ(t.status, core::TrialStatus::kComplete);
  ASSERT_TRUE(t.metrics);
  EXPECT_TRUE(t.metrics->success);
  EXPECT_EQ(t.metrics->success, expected.success);
  EXPECT_EQ(t.metrics->time_to_success_s, expected.time_to_success_s);
  EXPECT_EQ(t.metrics->balance_time_s, expected.balance_time_s);
  EXPECT_EQ(t.metrics->rms_error, expected.rms_error);
  EXPECT_EQ(t.metrics->ergodic_metric, expected.ergodic_metric);
  ASSERT_TRUE(expected.pra.has_value());
  EXPECT_EQ(t.metrics->pra, expected.pra);
  EXPECT_EQ(t.metrics->rejected_actions, expected.rejected_actions);
  EXPECT_EQ(t.metrics->actions, expected.actions);
  ASSERT_TRUE(expected.shadow_rejected_actions.has_value());
  EXPECT_GT(*expected.shadow_rejected_actions, 0);
  EXPECT_EQ(t.metrics->shadow_pra, expected.shadow_pra);
  EXPECT_EQ(t.metrics->shadow_rejected_actions, expected.shadow_rejected_actions);
  EXPECT_EQ(t.timing.ticks, 120.0);
  EXPECT_EQ(t.timing.tick_jitter_max_s, 0.002);
  EXPECT_EQ(setup.db.LoadSamples(row.id).size(), 120u);
}

TEST(StorageTrialSink, ATrialWithoutSamplesIsStoredWithoutMetrics) {
  TempDir dir("hsc-sink");
  SinkSetup setup(dir / "hsc.db");
  storage::TrialWriter writer(setup.db);
  StorageTrialSink sink(writer, setup.session, setup.timings, setup.setup, "operator:test", false);
  sink.BeginTrial(setup.Begin());
  TrialEnd end;
  end.status = core::TrialStatus::kAborted;
  end.reason = "operator abort";
  end.samples = Samples(setup.metrics, 0);
  sink.EndTrial(end);
  ASSERT_TRUE(writer.Flush(std::chrono::seconds(10))) << writer.stats().last_error;
  EXPECT_FALSE(end.samples->in_use.load());
  const storage::TrialRecord t = setup.db.GetTrial(writer.row(sink.trial()).id);
  EXPECT_EQ(t.status, core::TrialStatus::kAborted);
  EXPECT_FALSE(t.metrics.has_value());
}

// A period's device batch, as the device loop fills it: ticks `first`, `first` + 1, ... at 1 kHz
// of device time, every member set.
device::DeviceSampleBatch DeviceBatch(std::int64_t first, std::uint32_t n) {
  device::DeviceSampleBatch batch;
  batch.count = n;
  for (std::uint32_t k = 0; k < n; ++k) {
    core::DeviceSample& d = batch.samples[k];
    const auto i = first + static_cast<std::int64_t>(k);
    d.tick = i;
    d.time_s = 0.001 * static_cast<double>(i);
    d.p_m = 0.001 * static_cast<double>(i);
    d.v_mps = -0.5;
    d.a_mps2 = 0.1;
    d.measured_p_m = 0.2;
    d.force_n = {1.5 * static_cast<double>(k), 9.0, -9.0};
    d.cart_pos_m = 4.0;
    d.u_user_mps2 = 0.125;
    d.mode = core::DeviceMode::kEnabled;
    d.filter_mode = core::FilterMode::kTrial;
    d.faults = k % 2 == 0 ? core::kFaultNone : core::kFaultWorkspace;
    d.command_seq = 8;
  }
  return batch;
}

// The device samples are stored as the device produced them; what the sink adds is where the
// trial starts: each trial's stored times count from its own first device tick.
TEST(StorageTrialSink, StoresDeviceSamplesAsTheyCameTimedFromEachTrialsFirstTick) {
  TempDir dir("hsc-sink");
  SinkSetup setup(dir / "hsc.db");
  storage::TrialWriter writer(setup.db);
  StorageTrialSink sink(writer, setup.session, setup.timings, setup.setup, "operator:test", true);
  std::vector<std::int64_t> trials;
  for (const std::int64_t first : {std::int64_t{5000}, std::int64_t{91000}}) {
    TrialBegin begin = setup.Begin();
    begin.trial_in_set = static_cast<int>(trials.size());
    sink.BeginTrial(begin);
    ASSERT_TRUE(sink.PushDeviceBatch(DeviceBatch(first, 17)));
    ASSERT_TRUE(sink.PushDeviceBatch(DeviceBatch(first + 17, 16)));
    TrialEnd end;
    end.samples = Samples(setup.metrics, 0);
    sink.EndTrial(end);
    ASSERT_TRUE(writer.Flush(std::chrono::seconds(10))) << writer.stats().last_error;
    ASSERT_EQ(writer.row(sink.trial()).state, storage::TrialRow::State::kWritten);
    trials.push_back(writer.row(sink.trial()).id);
  }
  for (std::size_t t = 0; t < trials.size(); ++t) {
    const std::int64_t first = t == 0 ? 5000 : 91000;
    const std::vector<core::DeviceSample> stored = setup.db.LoadDeviceSamples(trials[t]);
    ASSERT_EQ(stored.size(), 33u);
    for (std::size_t k = 0; k < stored.size(); ++k) {
      const double p_m = 0.001 * static_cast<double>(first + static_cast<std::int64_t>(k));
      const core::DeviceSample& got = stored[k];
      EXPECT_NEAR(got.time_s, 0.001 * static_cast<double>(k), 1e-7) << t << " " << k;
      EXPECT_EQ(got.p_m, static_cast<double>(static_cast<float>(p_m))) << k;
      EXPECT_EQ(got.v_mps, -0.5) << k;
      EXPECT_EQ(got.a_mps2, static_cast<double>(0.1F)) << k;
      EXPECT_EQ(got.force_n[0], 1.5 * static_cast<double>(k < 17 ? k : k - 17)) << k;
      EXPECT_EQ(got.u_user_mps2, 0.125) << k;
      EXPECT_EQ(got.mode, core::DeviceMode::kEnabled) << k;
      EXPECT_EQ(got.faults, k % 17 % 2 == 0 ? core::kFaultNone : core::kFaultWorkspace) << k;
    }
    EXPECT_EQ(stored[0].time_s, 0.0);
  }
}

// Each set's parameter JSON is built at SetSession (before the first trial, off the filter loop)
// and stored with the trials of that set: chosen by the trial's control index.
TEST(StorageTrialSink, StoresTheParameterJsonPreparedForTheTrialsSetControl) {
  TempDir dir("hsc-sink");
  SinkSetup setup(dir / "hsc.db");
  storage::TrialWriter writer(setup.db);
  StorageTrialSink sink(writer, 0, setup.timings, setup.setup, "operator:test", false);
  core::SharedControlParams unassisted = setup.control;
  unassisted.criterion.kind = core::CriterionKind::kNone;
  sink.PrepareParameters({unassisted, setup.control}, setup.metrics);
  DeviceSetup acked = setup.setup;
  acked.arm_mass_kg = 3.25;
  sink.SetSession(setup.session, acked);
  TrialBegin begin = setup.Begin();
  begin.control_index = 1;
  begin.control = &unassisted;  // not what is looked at once prepared
  sink.BeginTrial(begin);
  TrialEnd end;
  end.samples = Samples(setup.metrics, 0);
  sink.EndTrial(end);
  ASSERT_TRUE(writer.Flush(std::chrono::seconds(10))) << writer.stats().last_error;
  const storage::TrialRecord t = setup.db.GetTrial(writer.row(sink.trial()).id);
  EXPECT_EQ(t.parameters_json,
            TrialParametersJson(setup.control, setup.metrics, setup.timings, acked));
  EXPECT_NE(t.parameters_json,
            TrialParametersJson(unassisted, setup.metrics, setup.timings, acked));
  EXPECT_NE(t.parameters_json.find("3.25"), std::string::npos) << "the acknowledged setup";
}

// While another connection holds the write lock (a stalled disk), BeginTrial, the pushes and
// EndTrial all return, and the trial is stored once the lock is gone.
TEST(StorageTrialSink, TrialBoundariesDoNotWaitForAStalledDisk) {
  TempDir dir("hsc-sink");
  SinkSetup setup(dir / "hsc.db");
  storage::TrialWriter writer(setup.db);
  StorageTrialSink sink(writer, setup.session, setup.timings, setup.setup, "operator:test", false);
  const std::shared_ptr<TrialSamples> samples = Samples(setup.metrics, 30);
  {
    storage::Connection other(dir / "hsc.db", false);
    const storage::Transaction stall(other);
    sink.BeginTrial(setup.Begin());
    EXPECT_EQ(writer.row(sink.trial()).state, storage::TrialRow::State::kWaiting);
    for (int i = 0; i < 30; ++i) ASSERT_TRUE(sink.Push(Tick(i)));
    TrialEnd end;
    end.samples = samples;
    sink.EndTrial(end);
    EXPECT_EQ(writer.row(sink.trial()).state, storage::TrialRow::State::kWaiting);
  }
  ASSERT_TRUE(writer.Flush(std::chrono::seconds(10))) << writer.stats().last_error;
  const storage::TrialRecord t = setup.db.GetTrial(writer.row(sink.trial()).id);
  EXPECT_EQ(t.status, core::TrialStatus::kComplete);
  EXPECT_TRUE(t.metrics.has_value());
  EXPECT_EQ(setup.db.LoadSamples(t.id).size(), 30u);
}

// What the writer reports on its thread (here a row the database refuses) reaches the runner's
// thread through TakeProblem, once.
TEST(StorageTrialSink, AWriterProblemIsTakenOnceByTheRunner) {
  TempDir dir("hsc-sink");
  SinkSetup setup(dir / "hsc.db");
  StorageProblems problems;
  storage::TrialWriterOptions options;
  options.on_problem = [&problems](const std::string& message) { problems.Publish(message); };
  storage::TrialWriter writer(setup.db, options);
  StorageTrialSink sink(writer, setup.session + 50, setup.timings, setup.setup, "operator:test",
                        false, false, &problems);
  std::array<char, 160> message{};
  EXPECT_FALSE(sink.TakeProblem(&message));
  sink.BeginTrial(setup.Begin());
  ASSERT_TRUE(WaitUntil([&] { return sink.TakeProblem(&message); }, std::chrono::seconds(10)));
  const std::string text(message.data());
  EXPECT_NE(text.find("refused the row of trial (session " + std::to_string(setup.session + 50)),
            std::string::npos)
      << text;
  EXPECT_LE(text.size(), 159u);
  EXPECT_FALSE(sink.TakeProblem(&message)) << "each problem once";
  problems.Publish(std::string(400, 'x'));
  ASSERT_TRUE(sink.TakeProblem(&message));
  EXPECT_EQ(std::string(message.data()), std::string(159, 'x'));
}

}  // namespace
}  // namespace hsc::app
