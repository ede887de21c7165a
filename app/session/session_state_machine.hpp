#pragma once

// The session runner's state machine (ARCHITECTURE §8): ready → re-home → countdown → trial →
// rest/re-home →
// … → set break → … → done, with paused, faulted and aborted trials reachable from every
// running state. Pure logic on a clock the caller supplies (wall time in real time, simulated
// time in lockstep), so every transition is testable without a device, a display or a disk.

#include <cstdint>
#include <string>
#include <vector>

#include "hsc/device/messages.hpp"
#include "hsc/ui/operator_intent.hpp"
#include "hsc/ui/runner_state.hpp"

namespace hsc::app {

/// The runner's states are the console's (ui/runner_state.hpp): one definition for both.
using RunnerState = ui::RunnerState;
/// What the operator asks is the console's too (ui/operator_intent.hpp): the keys state it, the
/// runner's queue carries it and the state machine acts on its part of it.
using OperatorIntent = ui::OperatorIntent;

/// One planned trial position of the session (0-based indices).
struct PlannedTrial {
  int set_index = 0;
  int trial_in_set = 0;
};

struct RunnerTimings {
  double countdown_s = 3.0;
  double trial_s = 30.0;
  double rest_between_trials_s = 5.0;
  double rest_between_sets_s = 60.0;
  /// After a set break, go on without the operator's start (scripted and simulated sessions).
  bool auto_continue = false;
};

/// What a call changed, for the runner to act on (open or close a trial row, tell the operator).
struct RunnerEvents {
  bool trial_started = false;
  bool trial_completed = false;
  bool trial_aborted = false;
  std::string abort_reason;
  /// The plan position the started, completed or aborted trial belongs to.
  int plan_index = -1;
  int attempt = 0;
  /// The intent was not valid in the current state, or not the state machine's to act on (and so
  /// did nothing).
  bool refused = false;
  std::string refusal;
};

class SessionStateMachine {
 public:
  /// @param plan      the trials of this session in order (from the protocol's schedule).
  /// @param first     the plan index to start at (a resumed session starts past its done trials).
  /// @param first_attempt the attempt number of the first trial (> 1 when it is a re-run).
  /// @throws std::invalid_argument for an empty plan, a start outside it or non-positive
  ///         durations.
  SessionStateMachine(std::vector<PlannedTrial> plan, const RunnerTimings& timings, int first = 0,
                      int first_attempt = 1);

  /// Advances by time: ends countdowns, trials and rests. `rehome_done` is the device's report
  /// that the arm is back at the start position (a rest lasts until both the rest time has
  /// passed and the arm is home).
  RunnerEvents Advance(double now_s, bool rehome_done);

  /// The operator's start / continue, pause, abort trial, quit, or the reset of a fault (once the
  /// runner has reset the device). The other intents (none, e-stop, confirm enable, confirm
  /// set-up step, add note) are the runner's or the display's, not a change of state: they are
  /// refused, naming the intent.
  RunnerEvents Handle(OperatorIntent intent, double now_s);

  /// A device fault: aborts a running trial with `reason` and waits for the operator's reset.
  RunnerEvents OnFault(const std::string& reason, double now_s);

  RunnerState state() const { return state_; }
  /// The filter mode the runner commands in this state.
  device::FilterMode filter_mode() const;
  int plan_index() const { return index_; }
  int attempt() const { return attempt_; }
  const PlannedTrial& current() const { return plan_[static_cast<std::size_t>(index_)]; }
  int plan_size() const { return static_cast<int>(plan_.size()); }
  /// Seconds since the current state was entered.
  double time_in_state(double now_s) const { return now_s - entered_s_; }
  /// Seconds left of the countdown, trial, rest or break (0 in untimed states).
  double remaining_s(double now_s) const;
  const std::string& fault_reason() const { return fault_reason_; }
  /// Whether nothing happens until the operator acts (ready, paused, a set break that has
  /// ended, a fault).
  bool waiting_for_operator() const {
    return state_ == RunnerState::kReady || state_ == RunnerState::kPaused ||
           state_ == RunnerState::kFaulted ||
           (state_ == RunnerState::kSetBreak && after_set_break_wait_);
  }
  bool finished() const { return state_ == RunnerState::kDone || state_ == RunnerState::kQuit; }

 private:
  void Enter(RunnerState state, double now_s);
  bool Elapsed(double now_s, double duration_s) const;
  RunnerEvents AbortRunningTrial(const std::string& reason);
  RunnerEvents CompleteTrial(double now_s);

  std::vector<PlannedTrial> plan_;
  RunnerTimings timings_;
  RunnerState state_ = RunnerState::kReady;
  int index_ = 0;
  int attempt_ = 1;
  double entered_s_ = 0.0;
  bool after_set_break_wait_ = false;
  std::string fault_reason_;
};

}  // namespace hsc::app
