#include "hsc/app/session/session_state_machine.hpp"

#include <stdexcept>
#include <utility>

namespace hsc::app {

SessionStateMachine::SessionStateMachine(std::vector<PlannedTrial> plan,
                                         const RunnerTimings& timings, int first, int first_attempt)
    : plan_(std::move(plan)), timings_(timings), index_(first), attempt_(first_attempt) {
  if (plan_.empty()) throw std::invalid_argument("session plan: no trials to run");
  if (first < 0 || first >= static_cast<int>(plan_.size())) {
    throw std::invalid_argument("session plan: start index " + std::to_string(first) +
                                " is outside the plan of " + std::to_string(plan_.size()) +
                                " trials");
  }
  if (first_attempt < 1) throw std::invalid_argument("session plan: attempt numbers start at 1");
  if (!(timings_.trial_s > 0.0) || timings_.countdown_s < 0.0 ||
      timings_.rest_between_trials_s < 0.0 || timings_.rest_between_sets_s < 0.0) {
    throw std::invalid_argument(
        "session timings: the trial duration must be > 0 s and countdown and rests >= 0 s");
  }
}

device::FilterMode SessionStateMachine::filter_mode() const {
  switch (state_) {
    case RunnerState::kTrial:
      return device::FilterMode::kTrial;
    case RunnerState::kRest:
    case RunnerState::kSetBreak:
      return device::FilterMode::kRehome;
    default:
      return device::FilterMode::kIdle;
  }
}

namespace {
// Session time is a sum of tick lengths; a tolerance far below one device tick keeps a
// duration of exactly N ticks from ending one tick late through rounding.
constexpr double kTimeTolerance_s = 1e-9;
}  // namespace

bool SessionStateMachine::Elapsed(double now_s, double duration_s) const {
  return time_in_state(now_s) + kTimeTolerance_s >= duration_s;
}

double SessionStateMachine::remaining_s(double now_s) const {
  double length = 0.0;
  switch (state_) {
    case RunnerState::kCountdown:
      length = timings_.countdown_s;
      break;
    case RunnerState::kTrial:
      length = timings_.trial_s;
      break;
    case RunnerState::kRest:
      length = timings_.rest_between_trials_s;
      break;
    case RunnerState::kSetBreak:
      length = timings_.rest_between_sets_s;
      break;
    default:
      return 0.0;
  }
  const double left = length - time_in_state(now_s);
  return left > 0.0 ? left : 0.0;
}

void SessionStateMachine::Enter(RunnerState state, double now_s) {
  state_ = state;
  entered_s_ = now_s;
}

RunnerEvents SessionStateMachine::AbortRunningTrial(const std::string& reason) {
  RunnerEvents events;
  if (state_ != RunnerState::kTrial) return events;
  events.trial_aborted = true;
  events.abort_reason = reason;
  events.plan_index = index_;
  events.attempt = attempt_;
  // The same plan position is run again as a new attempt; the aborted row stays as it is.
  ++attempt_;
  return events;
}

RunnerEvents SessionStateMachine::CompleteTrial(double now_s) {
  RunnerEvents events;
  events.trial_completed = true;
  events.plan_index = index_;
  events.attempt = attempt_;
  const int next = index_ + 1;
  if (next >= static_cast<int>(plan_.size())) {
    Enter(RunnerState::kDone, now_s);
    return events;
  }
  const bool new_set = plan_[static_cast<std::size_t>(next)].set_index !=
                       plan_[static_cast<std::size_t>(index_)].set_index;
  index_ = next;
  attempt_ = 1;
  after_set_break_wait_ = false;
  Enter(new_set ? RunnerState::kSetBreak : RunnerState::kRest, now_s);
  return events;
}

RunnerEvents SessionStateMachine::Advance(double now_s, bool rehome_done) {
  RunnerEvents events;
  switch (state_) {
    case RunnerState::kCountdown:
      if (Elapsed(now_s, timings_.countdown_s)) {
        Enter(RunnerState::kTrial, now_s);
        events.trial_started = true;
        events.plan_index = index_;
        events.attempt = attempt_;
      }
      break;
    case RunnerState::kTrial:
      if (Elapsed(now_s, timings_.trial_s)) events = CompleteTrial(now_s);
      break;
    case RunnerState::kRest:
      if (Elapsed(now_s, timings_.rest_between_trials_s) && rehome_done) {
        Enter(RunnerState::kCountdown, now_s);
      }
      break;
    case RunnerState::kSetBreak:
      if (Elapsed(now_s, timings_.rest_between_sets_s) && rehome_done) {
        if (timings_.auto_continue) {
          Enter(RunnerState::kCountdown, now_s);
        } else {
          after_set_break_wait_ = true;
        }
      }
      break;
    default:
      break;
  }
  return events;
}

RunnerEvents SessionStateMachine::Handle(OperatorIntent intent, double now_s) {
  RunnerEvents events;
  auto refuse = [&](const std::string& why) {
    events.refused = true;
    events.refusal = why + " (state: " + ui::RunnerStateName(state_) + ")";
    return events;
  };
  switch (intent) {
    case OperatorIntent::kStartOrContinue:
      if (state_ == RunnerState::kReady || state_ == RunnerState::kPaused) {
        // The arm may be anywhere (the previous session, a pause, a fault): re-home first, so
        // every trial starts from the start position.
        Enter(RunnerState::kRest, now_s);
        return events;
      }
      if (state_ == RunnerState::kSetBreak && after_set_break_wait_) {
        Enter(RunnerState::kCountdown, now_s);
        return events;
      }
      if (state_ == RunnerState::kFaulted) return refuse("start: reset the device first");
      return refuse("start: nothing is waiting for the operator");
    case OperatorIntent::kPause:
      if (state_ == RunnerState::kCountdown || state_ == RunnerState::kTrial ||
          state_ == RunnerState::kRest || state_ == RunnerState::kSetBreak) {
        events = AbortRunningTrial("paused by the operator");
        Enter(RunnerState::kPaused, now_s);
        return events;
      }
      return refuse("pause: nothing is running");
    case OperatorIntent::kAbortTrial:
      if (state_ != RunnerState::kTrial) return refuse("abort trial: no trial is running");
      events = AbortRunningTrial("aborted by the operator");
      Enter(RunnerState::kRest, now_s);
      return events;
    case OperatorIntent::kResetDevice:
      if (state_ != RunnerState::kFaulted) return refuse("reset: there is no fault to reset");
      fault_reason_.clear();
      Enter(RunnerState::kReady, now_s);
      return events;
    case OperatorIntent::kQuit:
      if (finished()) return refuse("quit: the session has already ended");
      events = AbortRunningTrial("session ended by the operator");
      Enter(RunnerState::kQuit, now_s);
      return events;
    case OperatorIntent::kNone:
    case OperatorIntent::kEmergencyStop:
    case OperatorIntent::kConfirmEnable:
    case OperatorIntent::kConfirmSetupStep:
    case OperatorIntent::kAddNote:
      // The runner's (the device's e-stop, enabling, the set-up walk-through) or the display's
      // (notes): nothing the session's state does.
      return refuse(std::string(ui::ToString(intent)) + ": not a change of the session's state");
  }
  return refuse("unknown operator intent");
}

RunnerEvents SessionStateMachine::OnFault(const std::string& reason, double now_s) {
  if (finished()) return {};
  RunnerEvents events = AbortRunningTrial(reason);
  fault_reason_ = reason;
  Enter(RunnerState::kFaulted, now_s);
  return events;
}

}  // namespace hsc::app
