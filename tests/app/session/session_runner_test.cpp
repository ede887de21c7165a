#include "hsc/app/session/session_runner.hpp"

#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "hsc/device/in_process_device_link.hpp"

namespace hsc::app {
namespace {

// Records what the runner hands to storage.
class RecordingSink : public TrialSink {
 public:
  struct Trial {
    TrialBegin begin;
    std::vector<TickRecord> ticks;
    TrialEnd end;
    std::optional<core::TrialMetrics> metrics;  ///< From the samples handed over at the end.
    std::size_t metric_samples = 0;             ///< How many samples were handed over.
    const TrialSamples* buffer = nullptr;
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
    Trial& trial = trials.back();
    trial.end = end;
    trial.ended = true;
    trial.buffer = end.samples.get();
    trial.metrics = end.samples->ComputeMetrics();
    trial.metric_samples = end.samples->samples.size();
    if (release_samples) end.samples->in_use.store(false, std::memory_order_release);
    trial.end.samples.reset();  // as a sink that is done with them
  }
  bool TakeProblem(std::array<char, 160>* out) override {
    if (problem.empty()) return false;
    out->fill('\0');
    problem.copy(out->data(), out->size() - 1);
    problem.clear();
    return true;
  }
  bool HasRoom(std::uint32_t device_samples) override {
    return !has_room || has_room(device_samples);
  }
  std::vector<Trial> trials;
  std::function<void(const Trial&)> on_push;
  std::function<bool(std::uint32_t)> has_room;  ///< Unset: always room.
  bool release_samples = true;
  std::string problem;  ///< Reported once, at the next tick.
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
    EXPECT_EQ(trial.end.status, core::TrialStatus::kComplete);
    EXPECT_EQ(trial.ticks.size(), 120u) << "2 s at 60 Hz, trial " << i;
    EXPECT_EQ(trial.end.timing.device_ticks, 2000) << "2 s at 1 kHz, trial " << i;
    ASSERT_TRUE(trial.metrics.has_value());
    EXPECT_EQ(trial.metric_samples, 120u) << "the metrics cover the whole 2 s, trial " << i;
    EXPECT_EQ(trial.begin.set_index, static_cast<int>(i / 2));
    EXPECT_EQ(trial.begin.attempt, 1);
    // The trial starts hanging down at rest, with the arm re-homed to the start position.
    EXPECT_NEAR(std::abs(trial.ticks.front().x[core::kTheta]), 3.14159, 0.05);
    EXPECT_NEAR(trial.ticks.front().x[core::kCartPos], 0.0, 0.05) << "trial " << i;
  }
  // Set 1: unassisted, shadow MIG evaluated; set 2: MIG applied, no shadow.
  EXPECT_FALSE(sink.trials[0].ticks[10].criterion_evaluated);
  EXPECT_TRUE(sink.trials[0].ticks[10].decision.shadow_evaluated);
  EXPECT_FALSE(sink.trials[0].metrics->pra.has_value());
  EXPECT_TRUE(sink.trials[0].metrics->shadow_pra.has_value());
  EXPECT_TRUE(sink.trials[2].ticks[10].criterion_evaluated);
  EXPECT_TRUE(sink.trials[2].metrics->pra.has_value());
}

// The samples handed over at a trial's end are the trial's, one per tick, with the plan's metric
// parameters; a buffer is filled again only once the sink has released it.
// In lockstep a decision travels in the next step's command and governs that step's first tick:
// it reaches the handle one device tick after the newest sample it judged, every time. Each
// trial period's decision is timed but the last (no command follows it in the trial).
TEST(SessionRunner, EveryTrialDecisionIsTimedToTheTickItReachesTheHandle) {
  auto link = LockstepDevice("none");
  RecordingSink sink;
  SessionRunner runner(ShortPlan(), *link, sink, Scripted());
  const SessionResult result = runner.Run();
  ASSERT_EQ(result.trials_completed, 4);
  EXPECT_GE(result.decisions_timed, 4 * 119);
  EXPECT_LE(result.decisions_timed, 4 * 120);
  EXPECT_NEAR(result.decision_latency_p50_s, 1e-3, 1e-9);
  EXPECT_NEAR(result.decision_latency_p99_s, 1e-3, 1e-9);
  EXPECT_NEAR(result.decision_latency_max_s, 1e-3, 1e-9);
}

TEST(SessionRunner, HandsEachTrialsSamplesToTheSinkAndReusesABufferOnlyOnceReleased) {
  for (const bool release : {true, false}) {
    auto link = LockstepDevice("none");
    RecordingSink sink;
    sink.release_samples = release;
    SessionPlan plan = ShortPlan();
    plan.trials.insert(plan.trials.end(), plan.trials.begin(), plan.trials.end());  // 8 trials
    SessionRunner runner(plan, *link, sink, Scripted());
    runner.Run();
    ASSERT_EQ(sink.trials.size(), 8u);
    std::vector<const TrialSamples*> distinct;
    for (const RecordingSink::Trial& trial : sink.trials) {
      ASSERT_TRUE(trial.metrics.has_value());
      // Against the metrics of the ticks the sink received, computed independently.
      std::vector<core::MetricSample> samples;
      for (const TickRecord& tick : trial.ticks) {
        core::MetricSample m;
        m.x = tick.x;
        m.u_user = tick.u_user;
        m.criterion_evaluated = tick.criterion_evaluated;
        m.accepted = tick.decision.accepted;
        m.shadow_evaluated = tick.decision.shadow_evaluated;
        m.shadow_accepted = tick.decision.shadow_accepted;
        samples.push_back(m);
      }
      const core::TrialMetrics expected = core::ComputeTrialMetrics(samples, plan.metrics);
      EXPECT_EQ(trial.metrics->ergodic_metric, expected.ergodic_metric);
      EXPECT_EQ(trial.metrics->rms_error, expected.rms_error);
      EXPECT_EQ(trial.metrics->balance_time_s, expected.balance_time_s);
      EXPECT_EQ(trial.metrics->shadow_pra, expected.shadow_pra);
      EXPECT_EQ(trial.metrics->pra, expected.pra);
      if (std::find(distinct.begin(), distinct.end(), trial.buffer) == distinct.end()) {
        distinct.push_back(trial.buffer);
      }
    }
    if (release) {
      EXPECT_EQ(distinct.size(), 1u) << "released at once: the same buffer every trial";
    } else {
      EXPECT_EQ(distinct.size(), 8u) << "never released: never filled again";
    }
  }
}

TEST(SessionRunner, AProblemOfTheSinksStorageReachesTheOperatorsMessage) {
  auto link = LockstepDevice("none");
  RecordingSink sink;
  bool reported = false;
  sink.on_push = [&](const RecordingSink::Trial& trial) {
    if (!reported && trial.ticks.size() == 10) {
      reported = true;
      sink.problem = "the row of trial (session 1, set 1, trial 1, attempt 1) waits for room";
    }
  };
  SessionRunner runner(ShortPlan(), *link, sink, Scripted());
  runner.Run();
  RunnerSnapshot snapshot;
  ASSERT_TRUE(runner.ReadSnapshot(&snapshot));
  EXPECT_STREQ(snapshot.message.data(),
               "the row of trial (session 1, set 1, trial 1, attempt 1) waits for room");
}

TEST(SessionRunner, EachTrialSplitsItsDeviceTicksIntoFilterPeriodsCountedFromItsOwnStart) {
  // Whatever ran before a trial, filter tick j of it covers device ticks
  // floor(j·t_s/dt) … floor((j+1)·t_s/dt) − 1 of the trial (1/60 s at 1 kHz: 16, 17, 17, …),
  // so a replayed trial meets every decision on the device tick the stored one did.
  auto link = LockstepDevice("none");
  RecordingSink sink;
  SessionRunner runner(ShortPlan(), *link, sink, Scripted());
  runner.Run();
  ASSERT_EQ(sink.trials.size(), 4u);
  for (std::size_t i = 0; i < sink.trials.size(); ++i) {
    const std::vector<TickRecord>& ticks = sink.trials[i].ticks;
    ASSERT_EQ(ticks.size(), 120u);
    for (std::uint32_t j = 0; j < ticks.size(); ++j) {
      ASSERT_EQ(ticks[j].device_ticks, (j + 1) * 50 / 3 - j * 50 / 3)
          << "filter tick " << j << " of trial " << i;
    }
  }
}

TEST(SessionRunner, UnassistedTrialsAcceptEveryInputAndAppliedEqualsSaturatedUserInput) {
  auto link = LockstepDevice("none");
  RecordingSink sink;
  SessionRunner runner(ShortPlan(), *link, sink, Scripted());
  runner.Run();
  int moving = 0;
  for (const TickRecord& tick : sink.trials[0].ticks) {
    EXPECT_TRUE(tick.decision.accepted);
    EXPECT_DOUBLE_EQ(tick.decision.u_applied, std::clamp(tick.u_user, -20.0, 20.0));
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
    ASSERT_EQ(runs[0][i].decision.accepted, runs[1][i].decision.accepted) << "tick " << i;
  }
}

// Storage back-pressure in lockstep holds the device with zero-tick steps; a held period is no
// period at all for the task: the participant sees no extra frame and the filter's last
// decision stands, so the trials are the same, bit for bit, however often storage was full.
TEST(SessionRunner, LockstepHoldsForStorageLeaveTheTrialsBitIdentical) {
  std::vector<std::vector<TickRecord>> runs;
  for (int run = 0; run < 2; ++run) {
    auto link = LockstepDevice("none");
    RecordingSink sink;
    int asked = 0;
    if (run == 1) {
      // Every third question is answered "full", then room again: many holds in every trial.
      sink.has_room = [&](std::uint32_t) { return ++asked % 3 != 0; };
    }
    SessionRunner runner(ShortPlan(), *link, sink, Scripted());
    runner.Run();
    if (run == 1) {
      EXPECT_GT(asked, 300);
    }
    std::vector<TickRecord> all;
    for (const auto& trial : sink.trials)
      all.insert(all.end(), trial.ticks.begin(), trial.ticks.end());
    runs.push_back(all);
  }
  ASSERT_EQ(runs[0].size(), runs[1].size());
  for (std::size_t i = 0; i < runs[0].size(); ++i) {
    ASSERT_EQ(runs[0][i].x, runs[1][i].x) << "tick " << i;
    ASSERT_EQ(runs[0][i].u_user, runs[1][i].u_user) << "tick " << i;
    ASSERT_EQ(runs[0][i].decision.accepted, runs[1][i].decision.accepted) << "tick " << i;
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
      runner_ptr->Post(OperatorIntent::kEmergencyStop);
    }
  };
  SessionRunner runner(ShortPlan(), *link, sink, Scripted());
  runner_ptr = &runner;
  const SessionResult result = runner.Run();
  EXPECT_EQ(result.final_state, RunnerState::kDone);
  ASSERT_EQ(sink.trials.size(), 5u);
  const RecordingSink::Trial& aborted = sink.trials[1];
  EXPECT_EQ(aborted.end.status, core::TrialStatus::kAborted);
  EXPECT_NE(aborted.end.reason.find("e-stop"), std::string::npos) << aborted.end.reason;
  EXPECT_LE(aborted.ticks.size(), 32u) << "aborted within a couple of filter ticks";
  EXPECT_EQ(sink.trials[2].begin.plan_index, 1);
  EXPECT_EQ(sink.trials[2].begin.attempt, 2);
  EXPECT_EQ(sink.trials[2].end.status, core::TrialStatus::kComplete);
  ASSERT_FALSE(result.faults.empty());
}

// None, add note (the display loop writes notes) and a set-up confirmation after the set-up are
// nothing for the runner: posted in the middle of a trial they change neither the trials, bit for
// bit, nor the operator's message (the state machine would have refused them, with a message).
TEST(SessionRunner, IntentsThatAreNotTheRunnersLeaveTheSessionAsItRuns) {
  struct Run {
    std::vector<TickRecord> ticks;
    SessionResult result;
    RunnerSnapshot last;
  };
  std::vector<Run> runs;
  for (const bool post : {false, true}) {
    auto link = LockstepDevice("none");
    RecordingSink sink;
    SessionRunner* runner_ptr = nullptr;
    int posted = 0;
    sink.on_push = [&](const RecordingSink::Trial& trial) {
      if (post && posted == 0 && trial.begin.plan_index == 1 && trial.ticks.size() == 30) {
        for (const OperatorIntent intent :
             {OperatorIntent::kNone, OperatorIntent::kAddNote, OperatorIntent::kConfirmSetupStep}) {
          posted += runner_ptr->Post(intent) ? 1 : 0;
        }
      }
    };
    SessionRunner runner(ShortPlan(), *link, sink, Scripted());
    runner_ptr = &runner;
    Run run;
    run.result = runner.Run();
    ASSERT_TRUE(runner.ReadSnapshot(&run.last));
    if (post) {
      EXPECT_EQ(posted, 3);
    }
    for (const auto& trial : sink.trials)
      run.ticks.insert(run.ticks.end(), trial.ticks.begin(), trial.ticks.end());
    runs.push_back(std::move(run));
  }
  EXPECT_EQ(runs[1].result.final_state, RunnerState::kDone);
  EXPECT_EQ(runs[1].result.trials_completed, 4);
  EXPECT_EQ(runs[1].result.trials_aborted, 0);
  EXPECT_TRUE(runs[1].result.faults.empty());
  EXPECT_EQ(runs[1].last.message_count, runs[0].last.message_count);
  EXPECT_STREQ(runs[1].last.message.data(), runs[0].last.message.data());
  ASSERT_EQ(runs[0].ticks.size(), runs[1].ticks.size());
  for (std::size_t i = 0; i < runs[0].ticks.size(); ++i) {
    ASSERT_EQ(runs[0].ticks[i].x, runs[1].ticks[i].x) << "tick " << i;
    ASSERT_EQ(runs[0].ticks[i].u_user, runs[1].ticks[i].u_user) << "tick " << i;
    ASSERT_EQ(runs[0].ticks[i].decision.accepted, runs[1].ticks[i].decision.accepted)
        << "tick " << i;
  }
}

// The link to a device with a switch that drops the app's real-time FilterCommands (a frozen
// app, a cut cable) while the device keeps running.
class DroppingLink final : public device::DeviceLink {
 public:
  explicit DroppingLink(device::DeviceLink& inner) : inner_(inner) {}
  void DropFor(std::chrono::milliseconds span) {
    drop_until_ns_ = NowNs() + span.count() * 1000000;
  }
  /// Any thread.
  bool dropping() const { return NowNs() < drop_until_ns_; }
  bool lockstep() const override { return inner_.lockstep(); }
  device::LinkResult WaitForDevice(std::chrono::milliseconds timeout) override {
    return inner_.WaitForDevice(timeout);
  }
  device::ControlAck SendControl(const device::DeviceControl& control,
                                 std::chrono::milliseconds timeout) override {
    controls.push_back(control.kind);
    return inner_.SendControl(control, timeout);
  }
  device::LinkResult Step(const device::FilterCommand& command, device::DeviceSampleBatch* reply,
                          std::chrono::milliseconds timeout) override {
    return inner_.Step(command, reply, timeout);
  }
  device::LinkResult SendCommand(const device::FilterCommand& command) override {
    if (dropping()) return device::LinkResult::kOk;
    return inner_.SendCommand(command);
  }
  void SendTaskState(const core::TaskState& state) override { inner_.SendTaskState(state); }
  std::uint32_t TakeSamples(device::DeviceSampleBatch* batch) override {
    return inner_.TakeSamples(batch);
  }
  device::DeviceStatus Status() const override { return inner_.Status(); }
  device::LinkHealth Health() const override { return inner_.Health(); }

  std::vector<device::ControlKind> controls;  // runner thread only

 private:
  static std::int64_t NowNs() {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(
               std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }
  device::DeviceLink& inner_;
  std::atomic<std::int64_t> drop_until_ns_{0};
};

// One set of two 1-s trials.
SessionPlan OneShortSet() {
  SessionPlan plan = ShortPlan();
  plan.timings.trial_s = 1.0;
  plan.trials.resize(2);
  return plan;
}

// A person at the console: confirms each set-up step and starts or continues whenever the
// runner waits, presses e-stop when asked to, and resets a latched device fault only once
// `reset_allowed` is set. Reads only the runner's snapshots and posts requests (the console's
// view; the one thread that posts).
class ConsoleOperator {
 public:
  ConsoleOperator(SessionRunner& runner, std::uint32_t fault_bit)
      : runner_(runner), fault_bit_(fault_bit) {
    thread_ = std::thread([this] { Loop(); });
  }
  ~ConsoleOperator() {
    stop_ = true;
    thread_.join();
  }
  std::atomic<bool> press_estop{false};
  std::atomic<bool> reset_allowed{false};
  std::atomic<bool> fault_seen{false};
  std::atomic<int> faulted_snapshots{0};
  std::atomic<int> held_snapshots{0};  ///< Faulted, device in safe hold with the fault latched.
  std::atomic<int> setup_confirmations{0};

 private:
  void Loop() {
    int confirmed_step = -1;
    int last_start = -100;
    for (int i = 0; i < 12000 && !stop_; ++i) {  // at most 60 s
      RunnerSnapshot s;
      if (press_estop) {
        runner_.Post(OperatorIntent::kEmergencyStop);
        press_estop = false;
      }
      if (runner_.ReadSnapshot(&s)) {
        if (s.setup_waiting && s.setup_step > confirmed_step) {
          confirmed_step = s.setup_step;
          ++setup_confirmations;
          runner_.Post(OperatorIntent::kConfirmSetupStep);
        } else if (s.state == RunnerState::kFaulted) {
          fault_seen = true;
          ++faulted_snapshots;
          if (s.device_mode == device::DeviceMode::kSafeHold && (s.device_faults & fault_bit_)) {
            ++held_snapshots;
          }
          if (reset_allowed.exchange(false)) runner_.Post(OperatorIntent::kResetDevice);
        } else if (s.setup_step == kSetupStepCount && s.waiting_for_operator &&
                   i - last_start > 10) {
          last_start = i;
          runner_.Post(OperatorIntent::kStartOrContinue);
        }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  SessionRunner& runner_;
  std::uint32_t fault_bit_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

RunnerOptions AtTheConsole() {
  RunnerOptions options;
  options.scripted = false;
  options.setup.participant_spec = "synthetic:skill=0.6,seed=11";
  return options;
}

// A latched fault mid-trial aborts the trial with the device's reason, leaves the device in
// safe hold and the runner faulted, and nothing continues until the operator resets the
// device; then the trial runs again as a new attempt and the session goes on.
void ExpectAbortedAndHeldUntilTheOperatorResets(DroppingLink& link,
                                                const std::function<void(ConsoleOperator&)>& trip,
                                                const std::string& reason_part,
                                                std::uint32_t fault_bit) {
  // (For the watchdog: the operator resets once the app's commands flow again; a reset while
  // they are still lost would only trip the watchdog again.)
  RecordingSink sink;
  SessionRunner runner(OneShortSet(), link, sink, AtTheConsole());
  ConsoleOperator console(runner, fault_bit);
  bool tripped = false;
  sink.on_push = [&](const RecordingSink::Trial& trial) {
    if (!tripped && trial.begin.plan_index == 0 && trial.ticks.size() == 20) {
      tripped = true;
      trip(console);
    }
  };
  // The fault stands (the runner keeps looping, nothing goes on) until the console has seen
  // the held device 25 times; only then may the operator reset it.
  constexpr int kHeldLooks = 25;
  std::thread gate([&] {
    for (int i = 0; i < 6000 && (console.held_snapshots < kHeldLooks || link.dropping()); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    console.reset_allowed = true;
  });
  const SessionResult result = runner.Run();
  gate.join();
  EXPECT_TRUE(tripped);
  EXPECT_EQ(console.setup_confirmations.load(), kSetupStepCount);
  EXPECT_EQ(result.final_state, RunnerState::kDone);
  ASSERT_EQ(sink.trials.size(), 3u) << "the aborted trial, its new attempt, the second trial";
  const RecordingSink::Trial& aborted = sink.trials[0];
  EXPECT_EQ(aborted.end.status, core::TrialStatus::kAborted);
  EXPECT_NE(aborted.end.reason.find(reason_part), std::string::npos) << aborted.end.reason;
  EXPECT_EQ(sink.trials[1].begin.plan_index, 0);
  EXPECT_EQ(sink.trials[1].begin.attempt, 2);
  EXPECT_EQ(sink.trials[1].end.status, core::TrialStatus::kComplete);
  EXPECT_EQ(sink.trials[2].end.status, core::TrialStatus::kComplete);
  EXPECT_GE(console.held_snapshots.load(), kHeldLooks)
      << "the console saw the device in safe hold with the fault latched, the runner faulted";
  ASSERT_FALSE(result.faults.empty());
  EXPECT_NE(result.faults.front().find("safe hold"), std::string::npos) << result.faults.front();
  EXPECT_NE(result.faults.front().find(reason_part), std::string::npos) << result.faults.front();
  // The reset was the operator's: exactly one went to the device.
  int resets = 0;
  for (const device::ControlKind kind : link.controls) {
    resets += kind == device::ControlKind::kReset ? 1 : 0;
  }
  EXPECT_EQ(resets, 1);
}

TEST(SessionRunner, AWatchdogTripMidTrialAbortsItHoldsTheDeviceUntilTheOperatorResets) {
  device::DeviceHostOptions options;
  options.config.clock_mode = device::ClockMode::kRealTime;
  device::InProcessDeviceLink device(options);
  DroppingLink link(device);
  // 400 ms without a FilterCommand: four times the device's 100 ms lease.
  ExpectAbortedAndHeldUntilTheOperatorResets(
      link, [&](ConsoleOperator&) { link.DropFor(std::chrono::milliseconds(400)); }, "watchdog",
      device::kFaultWatchdog);
}

TEST(SessionRunner, AnEStopMidTrialAbortsItHoldsTheDeviceUntilTheOperatorResets) {
  auto device = LockstepDevice("none");
  DroppingLink link(*device);
  ExpectAbortedAndHeldUntilTheOperatorResets(
      link,
      [](ConsoleOperator& console) {
        // Lockstep runs faster than a console polls: hold the runner here until the key went
        // in, so the e-stop lands in this trial.
        console.press_estop = true;
        for (int i = 0; i < 2000 && console.press_estop; ++i) {
          std::this_thread::sleep_for(std::chrono::milliseconds(1));
        }
      },
      "e-stop", device::kFaultEStop);
}

// The filter thread asks for SCHED_FIFO in real time (granted as root, refused otherwise, and
// said either way); a lockstep run has no real-time path.
TEST(SessionRunner, TheFilterThreadsSchedulingIsRecordedWithTheSetUp) {
  device::DeviceHostOptions options;
  options.config.clock_mode = device::ClockMode::kRealTime;
  device::InProcessDeviceLink real_time(options);
  RecordingSink sink;
  SessionPlan plan = OneShortSet();
  plan.trials.resize(1);
  std::string recorded;
  std::pair<int, int> policy;
  std::thread filter([&] {  // its own thread: a granted SCHED_FIFO ends with it
    SessionRunner runner(plan, real_time, sink, Scripted());
    runner.Run();
    recorded = runner.setup_report().filter_thread;
    sched_param param{};
    pthread_getschedparam(pthread_self(), &policy.first, &param);
    policy.second = param.sched_priority;
  });
  filter.join();
  if (recorded.rfind("SCHED_FIFO ", 0) == 0) {
    EXPECT_EQ(recorded, "SCHED_FIFO " + std::to_string(device::kFilterThreadPriority));
    EXPECT_EQ(policy, std::make_pair(SCHED_FIFO, device::kFilterThreadPriority));
  } else {
    EXPECT_EQ(recorded.rfind("SCHED_OTHER (SCHED_FIFO refused: ", 0), 0u) << recorded;
    EXPECT_EQ(policy.first, SCHED_OTHER);
  }
  auto lockstep = LockstepDevice("none");
  SessionRunner runner(plan, *lockstep, sink, Scripted());
  runner.Run();
  EXPECT_EQ(runner.setup_report().filter_thread, "lockstep");
}

RunnerOptions ScriptedSetUp() {
  RunnerOptions options = Scripted();
  options.setup.arm_mass_kg = 3.5;
  options.setup.inertia_kg = 4.0;
  options.setup.shoulder_m = {0.02, -0.28, 0.01};
  options.setup.limits.x_min_m = -0.35;
  options.setup.limits.x_max_m = 0.4;
  return options;
}

TEST(SessionRunner, TheSetUpRunsEveryStepBeforeTheFirstTrialAndReportsWhatTheDeviceHolds) {
  auto device = LockstepDevice("none");
  DroppingLink link(*device);
  RecordingSink sink;
  RunnerOptions options = ScriptedSetUp();
  int reports = 0;
  SetupReport reported;
  std::size_t trials_at_report = 99;
  device::DeviceMode mode_at_report = device::DeviceMode::kEnabled;
  options.on_setup = [&](const SetupReport& report) {
    ++reports;
    reported = report;
    trials_at_report = sink.trials.size();
    mode_at_report = device->Status().mode;
  };
  SessionRunner runner(OneShortSet(), link, sink, options);
  const SessionResult result = runner.Run();
  EXPECT_EQ(result.final_state, RunnerState::kDone);
  ASSERT_EQ(reports, 1);
  EXPECT_EQ(trials_at_report, 0u) << "reported before the first trial";
  EXPECT_EQ(mode_at_report, device::DeviceMode::kDisabled) << "and before the enable";
  // The device's own account, after the session: the values it holds and the zeroing.
  const device::DeviceStatus status = device->Status();
  EXPECT_EQ(status.zero_count, 1u);
  EXPECT_EQ(reported.force_offset_n, status.force_offset_n);
  EXPECT_TRUE(reported.sensor_zeroed);
  EXPECT_DOUBLE_EQ(reported.acknowledged.arm_mass_kg, 3.5);
  EXPECT_DOUBLE_EQ(status.arm_mass_kg, 3.5);
  EXPECT_DOUBLE_EQ(reported.acknowledged.inertia_kg, 4.0);
  EXPECT_DOUBLE_EQ(status.inertia_kg, 4.0);
  EXPECT_EQ(reported.acknowledged.shoulder_m, status.shoulder_m);
  EXPECT_DOUBLE_EQ(status.shoulder_m[1], -0.28);
  EXPECT_DOUBLE_EQ(reported.acknowledged.limits.x_min_m, -0.35);
  EXPECT_DOUBLE_EQ(status.limits.x_max_m, 0.4);
  EXPECT_EQ(reported.incarnation_id, device->Health().incarnation_id);
  // Every step, in order, scripted, each with the controls the device acknowledged.
  ASSERT_EQ(reported.steps.size(), static_cast<std::size_t>(kSetupStepCount));
  const std::size_t controls_per_step[] = {1, 2, 1, 0};
  for (int i = 0; i < kSetupStepCount; ++i) {
    const SetupStepRecord& step = reported.steps[static_cast<std::size_t>(i)];
    EXPECT_EQ(step.step, static_cast<SetupStep>(i));
    EXPECT_TRUE(step.scripted);
    EXPECT_EQ(step.command_ids.size(), controls_per_step[i]) << SetupStepName(step.step);
    EXPECT_FALSE(step.confirmed_at_utc.empty());
    EXPECT_FALSE(step.acknowledged_at_utc.empty());
  }
  EXPECT_NE(reported.steps[1].values_json.find("\"arm_mass_kg\":3.5"), std::string::npos)
      << reported.steps[1].values_json;
  // The controls in the walk-through's order, the enable last.
  const std::vector<device::ControlKind> expected = {
      device::ControlKind::kDisable,    device::ControlKind::kSetParticipantModel,
      device::ControlKind::kZeroSensor, device::ControlKind::kSetArmMass,
      device::ControlKind::kSetInertia, device::ControlKind::kSetWorkspace,
      device::ControlKind::kEnable};
  ASSERT_GE(link.controls.size(), expected.size());
  EXPECT_TRUE(std::equal(expected.begin(), expected.end(), link.controls.begin()));
  // The trials run with the set-up the device acknowledged.
  ASSERT_EQ(sink.trials.size(), 2u);
  EXPECT_EQ(sink.trials[0].end.status, core::TrialStatus::kComplete);
}

TEST(SessionRunner, ARefusedSetUpStepStopsBeforeAnyTrialWithTheDevicesReasonAndReportsNothing) {
  struct Case {
    std::function<void(DeviceSetup&)> change;
    std::string expected;  // in the error
    device::ControlKind last_sent;
  };
  const std::vector<Case> cases = {
      {[](DeviceSetup& s) { s.limits.x_max_m = 0.9; }, "set shoulder and limits: refused",
       device::ControlKind::kSetWorkspace},
      {[](DeviceSetup& s) { s.arm_mass_kg = 25.0; }, "set arm mass: refused",
       device::ControlKind::kSetArmMass},
      {[](DeviceSetup& s) {
         s.shoulder_m = {0.0, 0.2, 0.0};
       },
       "set shoulder and limits: refused", device::ControlKind::kSetWorkspace},
  };
  for (const Case& c : cases) {
    auto device = LockstepDevice("none");
    DroppingLink link(*device);
    RecordingSink sink;
    RunnerOptions options = ScriptedSetUp();
    c.change(options.setup);
    int reports = 0;
    options.on_setup = [&](const SetupReport&) { ++reports; };
    SessionRunner runner(OneShortSet(), link, sink, options);
    try {
      runner.Run();
      ADD_FAILURE() << "a refused set-up ran the session: " << c.expected;
    } catch (const std::runtime_error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(c.expected), std::string::npos) << what;
      EXPECT_NE(what.find("expected"), std::string::npos) << "names the accepted range: " << what;
    }
    EXPECT_EQ(reports, 0) << c.expected;
    EXPECT_TRUE(sink.trials.empty()) << c.expected;
    EXPECT_EQ(device->Status().mode, device::DeviceMode::kDisabled) << c.expected;
    ASSERT_FALSE(link.controls.empty());
    EXPECT_EQ(link.controls.back(), c.last_sent) << "nothing sent after the refusal";
  }
}

TEST(SessionRunner, AtTheConsoleEachSetUpStepWaitsForTheOperatorAndQuittingSendsNoMore) {
  auto device = LockstepDevice("none");
  DroppingLink link(*device);
  RecordingSink sink;
  RunnerOptions options = AtTheConsole();
  int reports = 0;
  options.on_setup = [&](const SetupReport&) { ++reports; };
  SessionRunner runner(OneShortSet(), link, sink, options);
  std::atomic<int> waits_seen_at_workspace{0};
  std::thread console([&] {
    int confirmed = -1;
    bool quit = false;
    for (int i = 0; i < 4000 && !quit; ++i) {
      RunnerSnapshot s;
      if (runner.ReadSnapshot(&s) && s.setup_waiting) {
        EXPECT_EQ(s.state, RunnerState::kReady) << "the participant sees the instructions";
        if (s.setup_step == static_cast<int>(SetupStep::kWorkspace)) {
          // Let the step wait a while, then quit instead of confirming.
          if (++waits_seen_at_workspace == 20) {
            runner.Post(OperatorIntent::kQuit);
            quit = true;
          }
        } else if (s.setup_step > confirmed) {
          confirmed = s.setup_step;
          runner.Post(OperatorIntent::kConfirmSetupStep);
        }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });
  try {
    runner.Run();
    ADD_FAILURE() << "the session ran although the operator quit during the set-up";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("set-up stopped by the operator at step 'workspace'"),
              std::string::npos)
        << e.what();
  }
  console.join();
  EXPECT_EQ(waits_seen_at_workspace.load(), 20);
  EXPECT_EQ(reports, 0);
  EXPECT_TRUE(sink.trials.empty());
  // The confirmed steps ran; the workspace step's controls and the enable were never sent.
  const std::vector<device::ControlKind> expected = {
      device::ControlKind::kDisable, device::ControlKind::kSetParticipantModel,
      device::ControlKind::kZeroSensor, device::ControlKind::kSetArmMass,
      device::ControlKind::kSetInertia};
  EXPECT_EQ(link.controls, expected);
  EXPECT_EQ(device->Status().mode, device::DeviceMode::kDisabled);
}

TEST(SessionRunner, ConfirmedAtTheConsoleTheStepsAreRecordedAsTheOperatorsNotScripted) {
  auto device = LockstepDevice("none");
  DroppingLink link(*device);
  RecordingSink sink;
  SessionRunner runner(OneShortSet(), link, sink, AtTheConsole());
  ConsoleOperator console(runner, 0);
  const SessionResult result = runner.Run();
  EXPECT_EQ(result.final_state, RunnerState::kDone);
  EXPECT_EQ(console.setup_confirmations.load(), kSetupStepCount);
  ASSERT_EQ(runner.setup_report().steps.size(), static_cast<std::size_t>(kSetupStepCount));
  for (const SetupStepRecord& step : runner.setup_report().steps) EXPECT_FALSE(step.scripted);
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

// The loss is reported with the time the step really waited (here none: the link answers at
// once), not with the step timeout.
TEST(SessionRunnerFaults, ALostStepIsReportedWithTheTimeItWaitedNotTheTimeout) {
  auto device = LockstepDevice("none");
  MissingStepsLink link(*device);
  RecordingSink sink;
  sink.on_push = [&](const RecordingSink::Trial& trial) {
    if (trial.begin.plan_index == 0 && trial.begin.attempt == 1 && trial.ticks.size() == 60) {
      link.MissNext(1);
    }
  };
  RunnerOptions options = Scripted();
  options.step_timeout = std::chrono::milliseconds(60000);
  SessionRunner runner(ShortPlan(), link, sink, options);
  const SessionResult result = runner.Run();
  std::vector<std::string> lost;
  for (const std::string& fault : result.faults) {
    if (fault.find("device lost") != std::string::npos) lost.push_back(fault);
  }
  ASSERT_EQ(lost.size(), 1u);
  EXPECT_EQ(lost[0].find("60000 ms"), std::string::npos) << lost[0];
  const std::size_t after = lost[0].rfind(" after ");
  ASSERT_NE(after, std::string::npos) << lost[0];
  EXPECT_LT(std::stoi(lost[0].substr(after + 7)), 30000) << lost[0];
}

// A device that dies and comes back as a new process (a new incarnation), over and over: each
// Lose() makes the link report it gone (liveliness lapsed) for a few health polls, then the next
// of `devices` answers. LoseDuringSetUp() makes the next restarted device die again as soon as
// the runner re-applies the session's set-up to it.
class RestartingLink final : public device::DeviceLink {
 public:
  explicit RestartingLink(int devices) {
    for (int i = 0; i < devices; ++i) devices_.push_back(LockstepDevice("none"));
  }
  void Lose() { lost_polls_ = 0, lost_ = true; }
  void LoseDuringSetUp() { lose_in_setup_ = true; }
  int restarts() const { return current_; }

  bool lockstep() const override { return true; }
  device::LinkResult WaitForDevice(std::chrono::milliseconds timeout) override {
    return Device().WaitForDevice(timeout);
  }
  device::ControlAck SendControl(const device::DeviceControl& control,
                                 std::chrono::milliseconds timeout) override {
    if (lose_in_setup_ && current_ > 0 && control.kind == device::ControlKind::kSetArmMass) {
      lose_in_setup_ = false;
      Lose();
    }
    if (lost_) return {};  // as the DDS link: no answer from a lost device
    return Device().SendControl(control, timeout);
  }
  device::LinkResult Step(const device::FilterCommand& command, device::DeviceSampleBatch* reply,
                          std::chrono::milliseconds timeout) override {
    if (lost_) return device::LinkResult::kDeviceLost;
    return Device().Step(command, reply, timeout);
  }
  device::LinkResult SendCommand(const device::FilterCommand&) override {
    return device::LinkResult::kWrongMode;
  }
  void SendTaskState(const core::TaskState&) override {}
  std::uint32_t TakeSamples(device::DeviceSampleBatch* batch) override {
    batch->count = 0;
    return 0;
  }
  device::DeviceStatus Status() const override { return Device().Status(); }
  device::LinkHealth Health() const override {
    if (lost_ && ++lost_polls_ > 20) {
      lost_ = false;
      ++current_;
    }
    device::LinkHealth health = Device().Health();
    health.connected = !lost_;
    return health;
  }

 private:
  device::DeviceLink& Device() const {
    return *devices_[std::min<std::size_t>(static_cast<std::size_t>(current_),
                                           devices_.size() - 1)];
  }
  std::vector<std::unique_ptr<device::InProcessDeviceLink>> devices_;
  mutable int current_ = 0;
  mutable bool lost_ = false;
  mutable int lost_polls_ = 0;
  bool lose_in_setup_ = false;
};

// The restarted device dies again while its set-up is being re-applied: one more loss, waited
// out like the first, and the session goes on with the next device (it used to stop the
// session: "device setup: disable: device lost").
TEST(SessionRunnerFaults, ADeviceLostAgainWhileItsSetUpIsReappliedIsAnotherLossNotTheEnd) {
  RestartingLink link(3);
  RecordingSink sink;
  sink.on_push = [&](const RecordingSink::Trial& trial) {
    if (trial.begin.plan_index == 1 && trial.begin.attempt == 1 && trial.ticks.size() == 30) {
      link.LoseDuringSetUp();
      link.Lose();
    }
  };
  RunnerOptions options = Scripted();
  options.confirm_enable = true;
  SessionRunner runner(ShortPlan(), link, sink, options);
  const SessionResult result = runner.Run();
  EXPECT_EQ(result.final_state, RunnerState::kDone);
  EXPECT_EQ(link.restarts(), 2) << "the first restarted device died in its set-up";
  int again = 0;
  for (const std::string& fault : result.faults) {
    again += fault.find("device lost again while its set-up was re-applied") != std::string::npos;
  }
  EXPECT_EQ(again, 1) << ::testing::PrintToString(result.faults);
  EXPECT_EQ(result.trials_aborted, 1);
  EXPECT_EQ(result.trials_completed, static_cast<int>(ShortPlan().trials.size()));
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
