#pragma once

// The session runner's states (ARCHITECTURE §8): the runner's state machine (app/) moves through
// them, the operator console shows them and the operator's keys depend on them. Defined here,
// the lowest folder that needs them, since ui may not include app.

#include <cstdint>

namespace hsc::ui {

enum class RunnerState : std::uint8_t {
  kReady,      ///< Instructions shown; waits for the operator's start.
  kCountdown,  ///< 3-2-1 before a trial.
  kTrial,      ///< A trial is running; the filter is engaged as the protocol says.
  kRest,       ///< Between trials: the robot re-homes, the participant relaxes.
  kSetBreak,   ///< Between sets: re-homes, then waits (or continues by itself when scripted).
  kPaused,     ///< Operator pause; a trial running at the pause is aborted.
  kFaulted,    ///< Device fault (watchdog, e-stop, lost device); needs the operator's reset.
  kDone,       ///< Every planned trial is complete.
  kQuit,       ///< The operator ended the session early; the rest stays due.
};

/// "ready", "countdown", "trial", "rest", "set break", "paused", "faulted", "done", "quit".
const char* RunnerStateName(RunnerState state);

}  // namespace hsc::ui
