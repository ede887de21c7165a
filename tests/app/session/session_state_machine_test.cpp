#include "hsc/app/session/session_state_machine.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <iterator>
#include <stdexcept>
#include <string>

namespace hsc::app {
namespace {

std::vector<PlannedTrial> TwoSetsOfTwo() {
  return {{0, 0}, {0, 1}, {1, 0}, {1, 1}};
}

RunnerTimings Timings() {
  RunnerTimings timings;
  timings.countdown_s = 3.0;
  timings.trial_s = 30.0;
  timings.rest_between_trials_s = 5.0;
  timings.rest_between_sets_s = 60.0;
  return timings;
}

// Operator start at −5 s, re-homed by 0 s (a 5-s rest): the countdown begins at 0 s.
void StartAtZero(SessionStateMachine& machine) {
  machine.Handle(OperatorIntent::kStartOrContinue, -5.0);
  machine.Advance(0.0, true);
  ASSERT_EQ(machine.state(), RunnerState::kCountdown);
}

TEST(SessionStateMachine, WaitsForTheOperatorThenReHomesCountsDownAndStartsTheFirstTrial) {
  SessionStateMachine machine(TwoSetsOfTwo(), Timings());
  EXPECT_EQ(machine.state(), RunnerState::kReady);
  EXPECT_FALSE(machine.Advance(100.0, true).trial_started);
  EXPECT_EQ(machine.state(), RunnerState::kReady);
  machine.Handle(OperatorIntent::kStartOrContinue, 100.0);
  EXPECT_EQ(machine.state(), RunnerState::kRest) << "re-homes before the first trial";
  EXPECT_EQ(machine.filter_mode(), device::FilterMode::kRehome);
  machine.Advance(105.0, false);
  EXPECT_EQ(machine.state(), RunnerState::kRest);
  machine.Advance(106.0, true);
  ASSERT_EQ(machine.state(), RunnerState::kCountdown);
  EXPECT_FALSE(machine.Advance(108.9, true).trial_started);
  const RunnerEvents events = machine.Advance(109.0, true);
  EXPECT_TRUE(events.trial_started);
  EXPECT_EQ(events.plan_index, 0);
  EXPECT_EQ(events.attempt, 1);
  EXPECT_EQ(machine.state(), RunnerState::kTrial);
  EXPECT_EQ(machine.filter_mode(), device::FilterMode::kTrial);
}

TEST(SessionStateMachine, RestLastsUntilBothTheRestTimeAndReHomingAreDone) {
  SessionStateMachine machine(TwoSetsOfTwo(), Timings());
  StartAtZero(machine);
  machine.Advance(3.0, true);
  const RunnerEvents done = machine.Advance(33.0, false);
  EXPECT_TRUE(done.trial_completed);
  EXPECT_EQ(machine.state(), RunnerState::kRest);
  EXPECT_EQ(machine.filter_mode(), device::FilterMode::kRehome);
  machine.Advance(40.0, false);
  EXPECT_EQ(machine.state(), RunnerState::kRest) << "the arm is not home yet";
  machine.Advance(40.0, true);
  EXPECT_EQ(machine.state(), RunnerState::kCountdown);
  EXPECT_EQ(machine.plan_index(), 1);
}

TEST(SessionStateMachine, ASetBreakSeparatesSetsAndWaitsForTheOperatorUnlessScripted) {
  for (bool scripted : {false, true}) {
    RunnerTimings timings = Timings();
    timings.auto_continue = scripted;
    SessionStateMachine machine(TwoSetsOfTwo(), timings);
    StartAtZero(machine);
    machine.Advance(3.0, true);
    machine.Advance(33.0, true);
    machine.Advance(38.0, true);
    machine.Advance(41.0, true);
    machine.Advance(71.0, true);
    ASSERT_EQ(machine.state(), RunnerState::kSetBreak);
    machine.Advance(131.0, true);
    if (scripted) {
      EXPECT_EQ(machine.state(), RunnerState::kCountdown);
    } else {
      EXPECT_EQ(machine.state(), RunnerState::kSetBreak);
      machine.Handle(OperatorIntent::kStartOrContinue, 140.0);
      EXPECT_EQ(machine.state(), RunnerState::kCountdown);
    }
    EXPECT_EQ(machine.current().set_index, 1);
  }
}

TEST(SessionStateMachine, AnAbortedTrialIsRunAgainAsTheNextAttemptOfTheSamePosition) {
  SessionStateMachine machine(TwoSetsOfTwo(), Timings());
  StartAtZero(machine);
  machine.Advance(3.0, true);
  const RunnerEvents aborted = machine.Handle(OperatorIntent::kAbortTrial, 10.0);
  EXPECT_TRUE(aborted.trial_aborted);
  EXPECT_EQ(aborted.plan_index, 0);
  EXPECT_EQ(aborted.attempt, 1);
  EXPECT_EQ(aborted.abort_reason, "aborted by the operator");
  EXPECT_EQ(machine.state(), RunnerState::kRest);
  machine.Advance(15.0, true);
  const RunnerEvents again = machine.Advance(18.0, true);
  EXPECT_TRUE(again.trial_started);
  EXPECT_EQ(again.plan_index, 0);
  EXPECT_EQ(again.attempt, 2);
}

TEST(SessionStateMachine, AFaultAbortsTheTrialAndOnlyTheOperatorsResetLeavesIt) {
  SessionStateMachine machine(TwoSetsOfTwo(), Timings());
  StartAtZero(machine);
  machine.Advance(3.0, true);
  const RunnerEvents fault = machine.OnFault("watchdog: no command for 100 ms", 5.0);
  EXPECT_TRUE(fault.trial_aborted);
  EXPECT_EQ(fault.abort_reason, "watchdog: no command for 100 ms");
  EXPECT_EQ(machine.state(), RunnerState::kFaulted);
  EXPECT_EQ(machine.filter_mode(), device::FilterMode::kIdle);
  EXPECT_TRUE(machine.Handle(OperatorIntent::kStartOrContinue, 6.0).refused);
  machine.Advance(100.0, true);
  EXPECT_EQ(machine.state(), RunnerState::kFaulted);
  EXPECT_FALSE(machine.Handle(OperatorIntent::kResetDevice, 101.0).refused);
  EXPECT_EQ(machine.state(), RunnerState::kReady);
  machine.Handle(OperatorIntent::kStartOrContinue, 102.0);
  EXPECT_EQ(machine.state(), RunnerState::kRest) << "re-homes after the reset";
  machine.Advance(107.0, true);
  EXPECT_TRUE(machine.Advance(110.0, true).trial_started);
  EXPECT_EQ(machine.attempt(), 2);
}

TEST(SessionStateMachine, PauseDuringATrialAbortsItAndStartResumesAfterReHoming) {
  SessionStateMachine machine(TwoSetsOfTwo(), Timings());
  StartAtZero(machine);
  machine.Advance(3.0, true);
  EXPECT_TRUE(machine.Handle(OperatorIntent::kPause, 4.0).trial_aborted);
  EXPECT_EQ(machine.state(), RunnerState::kPaused);
  machine.Handle(OperatorIntent::kStartOrContinue, 50.0);
  EXPECT_EQ(machine.state(), RunnerState::kRest);
  machine.Advance(55.0, true);
  EXPECT_EQ(machine.state(), RunnerState::kCountdown);
}

TEST(SessionStateMachine, RunsEveryPlannedTrialOnceAndEndsDone) {
  RunnerTimings timings = Timings();
  timings.auto_continue = true;
  SessionStateMachine machine(TwoSetsOfTwo(), timings);
  StartAtZero(machine);
  int started = 0;
  int completed = 0;
  for (int step = 0; step < 100000 && !machine.finished(); ++step) {
    const RunnerEvents events = machine.Advance(step * 0.1, true);
    started += events.trial_started ? 1 : 0;
    completed += events.trial_completed ? 1 : 0;
  }
  EXPECT_EQ(machine.state(), RunnerState::kDone);
  EXPECT_EQ(started, 4);
  EXPECT_EQ(completed, 4);
}

TEST(SessionStateMachine, QuitEndsEarlyAndAbortsARunningTrial) {
  SessionStateMachine machine(TwoSetsOfTwo(), Timings());
  StartAtZero(machine);
  machine.Advance(3.0, true);
  const RunnerEvents events = machine.Handle(OperatorIntent::kQuit, 4.0);
  EXPECT_TRUE(events.trial_aborted);
  EXPECT_EQ(machine.state(), RunnerState::kQuit);
  EXPECT_TRUE(machine.Handle(OperatorIntent::kQuit, 5.0).refused);
}

// E-stop, the confirmations, notes and "none" are the runner's or the display's: in every state
// the machine refuses them by name, and neither its state nor a running trial changes.
TEST(SessionStateMachine, RefusesByNameTheIntentsThatAreNotAChangeOfState) {
  const OperatorIntent not_its_business[] = {
      OperatorIntent::kNone, OperatorIntent::kEmergencyStop, OperatorIntent::kConfirmEnable,
      OperatorIntent::kConfirmSetupStep, OperatorIntent::kAddNote};
  const char* const names[] = {"none", "emergency_stop", "confirm_enable", "confirm_setup_step",
                               "add_note"};
  // Ready; the rest before the first trial; a countdown; a trial; paused; faulted; quit.
  const std::function<void(SessionStateMachine&)> reach[] = {
      [](SessionStateMachine&) {},
      [](SessionStateMachine& m) { m.Handle(OperatorIntent::kStartOrContinue, -5.0); },
      [](SessionStateMachine& m) { StartAtZero(m); },
      [](SessionStateMachine& m) {
        StartAtZero(m);
        m.Advance(3.0, true);
      },
      [](SessionStateMachine& m) {
        StartAtZero(m);
        m.Handle(OperatorIntent::kPause, 1.0);
      },
      [](SessionStateMachine& m) { m.OnFault("e-stop pressed", 0.0); },
      [](SessionStateMachine& m) { m.Handle(OperatorIntent::kQuit, 0.0); },
  };
  for (const auto& to : reach) {
    for (std::size_t i = 0; i < std::size(not_its_business); ++i) {
      SessionStateMachine machine(TwoSetsOfTwo(), Timings());
      to(machine);
      const RunnerState before = machine.state();
      const int attempt = machine.attempt();
      const RunnerEvents events = machine.Handle(not_its_business[i], 4.0);
      EXPECT_TRUE(events.refused) << names[i];
      EXPECT_EQ(events.refusal, std::string(names[i]) + ": not a change of the session's state" +
                                    " (state: " + ui::RunnerStateName(before) + ")");
      EXPECT_FALSE(events.trial_started || events.trial_completed || events.trial_aborted);
      EXPECT_EQ(machine.state(), before) << names[i];
      EXPECT_EQ(machine.attempt(), attempt) << names[i];
    }
  }
}

TEST(SessionStateMachine, ResumedSessionStartsAtTheGivenPositionAndAttempt) {
  SessionStateMachine machine(TwoSetsOfTwo(), Timings(), 2, 3);
  StartAtZero(machine);
  const RunnerEvents events = machine.Advance(3.0, true);
  EXPECT_EQ(events.plan_index, 2);
  EXPECT_EQ(events.attempt, 3);
}

TEST(SessionStateMachine, RefusesAnEmptyPlanAStartOutsideItAndAZeroTrialDuration) {
  EXPECT_THROW(SessionStateMachine({}, Timings()), std::invalid_argument);
  EXPECT_THROW(SessionStateMachine(TwoSetsOfTwo(), Timings(), 4), std::invalid_argument);
  RunnerTimings zero = Timings();
  zero.trial_s = 0.0;
  EXPECT_THROW(SessionStateMachine(TwoSetsOfTwo(), zero), std::invalid_argument);
}

}  // namespace
}  // namespace hsc::app
