#include "hsc/app/session/session_runner.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "hsc/device/dds/in_process_device_link.hpp"

namespace hsc::app {
namespace {

// Records what the runner hands to storage.
class RecordingSink : public TrialSink {
 public:
  struct Trial {
    TrialBegin begin;
    std::vector<TickRecord> ticks;
    TrialEnd end;
    bool ended = false;
  };
  void BeginTrial(const TrialBegin& begin) override {
    trials.push_back({});
    trials.back().begin = begin;
  }
  bool Push(const TickRecord& record) override {
    trials.back().ticks.push_back(record);
    if (on_push) on_push(trials.back());
    return true;
  }
  void EndTrial(const TrialEnd& end) override {
    trials.back().end = end;
    trials.back().ended = true;
  }
  std::vector<Trial> trials;
  std::function<void(const Trial&)> on_push;
};

// Two sets of two 2-s trials: set 1 unassisted with a MIG shadow, set 2 with MIG applied.
SessionPlan ShortPlan() {
  SessionPlan plan;
  plan.participant_code = "T01";
  plan.timings.countdown_s = 0.5;
  plan.timings.trial_s = 2.0;
  plan.timings.rest_between_trials_s = 0.5;
  plan.timings.rest_between_sets_s = 1.0;
  core::SharedControlParams unassisted;
  unassisted.controller = core::NominalControllerDefaults();
  unassisted.shadow.kind = core::CriterionKind::kMig;
  core::SharedControlParams mig = unassisted;
  mig.criterion.kind = core::CriterionKind::kMig;
  mig.shadow.kind = core::CriterionKind::kNone;
  plan.set_controls = {unassisted, mig};
  for (int set = 0; set < 2; ++set) {
    for (int trial = 0; trial < 2; ++trial) {
      plan.trials.push_back({{set, trial}, set, set == 0 ? "none" : "mig"});
    }
  }
  return plan;
}

std::unique_ptr<device::InProcessDeviceLink> LockstepDevice(const std::string& participant) {
  device::DeviceHostOptions options;
  options.config.clock_mode = device::ClockMode::kLockstep;
  options.participant_spec = participant;
  return std::make_unique<device::InProcessDeviceLink>(options);
}

RunnerOptions Scripted() {
  RunnerOptions options;
  options.scripted = true;
  options.setup.participant_spec = "synthetic:skill=0.6,seed=11";
  return options;
}

TEST(SessionRunner, RunsEveryPlannedTrialWithExactlyOneSamplePerFilterPeriod) {
  auto link = LockstepDevice("none");
  RecordingSink sink;
  SessionRunner runner(ShortPlan(), *link, sink, Scripted());
  const SessionResult result = runner.Run();
  EXPECT_EQ(result.final_state, RunnerState::kDone);
  EXPECT_EQ(result.trials_completed, 4);
  EXPECT_EQ(result.trials_aborted, 0);
  ASSERT_EQ(sink.trials.size(), 4u);
  for (std::size_t i = 0; i < sink.trials.size(); ++i) {
    const RecordingSink::Trial& trial = sink.trials[i];
    EXPECT_TRUE(trial.ended);
    EXPECT_EQ(trial.end.status, TrialStatus::kComplete);
    EXPECT_EQ(trial.ticks.size(), 120u) << "2 s at 60 Hz, trial " << i;
    EXPECT_EQ(trial.end.timing.device_ticks, 2000) << "2 s at 1 kHz, trial " << i;
    ASSERT_TRUE(trial.end.metrics.has_value());
    EXPECT_DOUBLE_EQ(trial.end.metrics->duration_s, 2.0);
    EXPECT_EQ(trial.begin.set_index, static_cast<int>(i / 2));
    EXPECT_EQ(trial.begin.attempt, 1);
    // The trial starts hanging down at rest, with the arm re-homed to the start position.
    EXPECT_NEAR(std::abs(trial.ticks.front().x[core::kTheta]), 3.14159, 0.05);
    EXPECT_NEAR(trial.ticks.front().x[core::kCartPos], 0.0, 0.05) << "trial " << i;
  }
  // Set 1: unassisted, shadow MIG evaluated; set 2: MIG applied, no shadow.
  EXPECT_FALSE(sink.trials[0].ticks[10].criterion_evaluated);
  EXPECT_TRUE(sink.trials[0].ticks[10].shadow_evaluated);
  EXPECT_FALSE(sink.trials[0].end.metrics->pra.has_value());
  EXPECT_TRUE(sink.trials[0].end.metrics->shadow_pra.has_value());
  EXPECT_TRUE(sink.trials[2].ticks[10].criterion_evaluated);
  EXPECT_TRUE(sink.trials[2].end.metrics->pra.has_value());
}

TEST(SessionRunner, UnassistedTrialsAcceptEveryInputAndAppliedEqualsSaturatedUserInput) {
  auto link = LockstepDevice("none");
  RecordingSink sink;
  SessionRunner runner(ShortPlan(), *link, sink, Scripted());
  runner.Run();
  int moving = 0;
  for (const TickRecord& tick : sink.trials[0].ticks) {
    EXPECT_TRUE(tick.accepted);
    EXPECT_DOUBLE_EQ(tick.u_applied, std::clamp(tick.u_user, -20.0, 20.0));
    moving += std::abs(tick.u_user) > 0.5 ? 1 : 0;
  }
  EXPECT_GT(moving, 10) << "the synthetic participant pushes";
}

TEST(SessionRunner, TheSameSeedsGiveBitIdenticalTrials) {
  std::vector<std::vector<TickRecord>> runs;
  for (int run = 0; run < 2; ++run) {
    auto link = LockstepDevice("none");
    RecordingSink sink;
    SessionRunner runner(ShortPlan(), *link, sink, Scripted());
    runner.Run();
    std::vector<TickRecord> all;
    for (const auto& trial : sink.trials)
      all.insert(all.end(), trial.ticks.begin(), trial.ticks.end());
    runs.push_back(all);
  }
  ASSERT_EQ(runs[0].size(), runs[1].size());
  for (std::size_t i = 0; i < runs[0].size(); ++i) {
    ASSERT_EQ(runs[0][i].x, runs[1][i].x) << "tick " << i;
    ASSERT_EQ(runs[0][i].u_user, runs[1][i].u_user) << "tick " << i;
    ASSERT_EQ(runs[0][i].accepted, runs[1][i].accepted) << "tick " << i;
  }
}

TEST(SessionRunner, EStopDuringATrialAbortsItAndAfterTheResetTheTrialRunsAgainAsAttemptTwo) {
  auto link = LockstepDevice("none");
  RecordingSink sink;
  SessionRunner* runner_ptr = nullptr;
  bool sent = false;
  sink.on_push = [&](const RecordingSink::Trial& trial) {
    if (!sent && trial.begin.plan_index == 1 && trial.ticks.size() == 30) {
      sent = true;
      runner_ptr->Post(OperatorRequest::kEStop);
    }
  };
  SessionRunner runner(ShortPlan(), *link, sink, Scripted());
  runner_ptr = &runner;
  const SessionResult result = runner.Run();
  EXPECT_EQ(result.final_state, RunnerState::kDone);
  ASSERT_EQ(sink.trials.size(), 5u);
  const RecordingSink::Trial& aborted = sink.trials[1];
  EXPECT_EQ(aborted.end.status, TrialStatus::kAborted);
  EXPECT_NE(aborted.end.reason.find("e-stop"), std::string::npos) << aborted.end.reason;
  EXPECT_LE(aborted.ticks.size(), 32u) << "aborted within a couple of filter ticks";
  EXPECT_EQ(sink.trials[2].begin.plan_index, 1);
  EXPECT_EQ(sink.trials[2].begin.attempt, 2);
  EXPECT_EQ(sink.trials[2].end.status, TrialStatus::kComplete);
  ASSERT_FALSE(result.faults.empty());
}

// A device that stays alive (liveliness, status) but misses a run of lockstep steps: every
// call goes to the real in-process device except the next `n` steps after MissNext(n).
class MissingStepsLink : public device::DeviceLink {
 public:
  explicit MissingStepsLink(device::DeviceLink& inner) : inner_(inner) {}
  void MissNext(int n) { to_miss_ = n; }
  bool lockstep() const override { return inner_.lockstep(); }
  device::LinkResult WaitForDevice(std::chrono::milliseconds timeout) override {
    return inner_.WaitForDevice(timeout);
  }
  device::ControlAck SendControl(const device::DeviceControl& control,
                                 std::chrono::milliseconds timeout) override {
    return inner_.SendControl(control, timeout);
  }
  device::LinkResult Step(const device::FilterCommand& command, device::DeviceSampleBatch* reply,
                          std::chrono::milliseconds timeout) override {
    if (to_miss_ > 0) {
      --to_miss_;
      return device::LinkResult::kTimeout;
    }
    return inner_.Step(command, reply, timeout);
  }
  device::LinkResult SendCommand(const device::FilterCommand& command) override {
    return inner_.SendCommand(command);
  }
  void SendTaskState(const core::TaskState& state) override { inner_.SendTaskState(state); }
  std::uint32_t TakeSamples(device::DeviceSampleBatch* batch) override {
    return inner_.TakeSamples(batch);
  }
  device::DeviceStatus Status() const override { return inner_.Status(); }
  device::LinkHealth Health() const override { return inner_.Health(); }

 private:
  device::DeviceLink& inner_;
  int to_miss_ = 0;
};

TEST(SessionRunner, ARunOfMissedLockstepStepsIsOneFaultAndTheTrialRunsAgain) {
  auto device = LockstepDevice("none");
  MissingStepsLink link(*device);
  RecordingSink sink;
  sink.on_push = [&](const RecordingSink::Trial& trial) {
    if (trial.begin.plan_index == 0 && trial.begin.attempt == 1 && trial.ticks.size() == 60) {
      link.MissNext(6);
    }
  };
  SessionRunner runner(ShortPlan(), link, sink, Scripted());
  const SessionResult result = runner.Run();
  EXPECT_EQ(result.final_state, RunnerState::kDone);
  int lost = 0;
  for (const std::string& fault : result.faults) {
    lost += fault.find("device lost") != std::string::npos ? 1 : 0;
  }
  EXPECT_EQ(lost, 1) << "six missed steps in a row are one loss";
  EXPECT_EQ(result.trials_completed, 4);
  EXPECT_EQ(result.trials_aborted, 1);
}

TEST(SessionRunner, RefusesAPlanWhoseTrialNamesAMissingSetControl) {
  auto link = LockstepDevice("none");
  RecordingSink sink;
  SessionPlan plan = ShortPlan();
  plan.trials[0].control_index = 5;
  EXPECT_THROW(SessionRunner(plan, *link, sink, Scripted()), std::invalid_argument);
}

}  // namespace
}  // namespace hsc::app
