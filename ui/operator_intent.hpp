#pragma once

// What the operator asks of a running session (ARCHITECTURE §8): the console's keys map to it
// (operator_keys.hpp), the session runner's request queue carries it, and the runner's state
// machine acts on the part that changes the session's state. Defined here, the lowest folder that
// needs it, since ui may not include app (as runner_state.hpp).

#include <cstdint>

namespace hsc::ui {

enum class OperatorIntent : std::uint8_t {
  kNone,              ///< Nothing: an unbound key, or a key that makes no sense in the state.
  kStartOrContinue,   ///< Start, or continue after a pause or a set break.
  kPause,             ///< Pause; a trial running at the pause is aborted.
  kAbortTrial,        ///< Abort the running trial; its position runs again as the next attempt.
  kEmergencyStop,     ///< The device's e-stop (latched until the operator's reset).
  kResetDevice,       ///< Clear a latched fault (and re-enable the device).
  kConfirmEnable,     ///< Enable a restarted device (it comes up disabled).
  kQuit,              ///< End the session; what was not run stays due.
  kConfirmSetupStep,  ///< The set-up step shown on the console is done / its values are right.
  kAddNote,           ///< A marker note in the audit log (the display loop writes it).
};

/// "none", "start_or_continue", "pause", "abort_trial", "emergency_stop", "reset_device",
/// "confirm_enable", "quit", "confirm_setup_step", "add_note"; "unknown" for a value outside
/// the enumerators. Real-time safe.
const char* ToString(OperatorIntent intent);

}  // namespace hsc::ui
