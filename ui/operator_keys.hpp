#pragma once

// The operator's keys and what each does in each runner state: a pure function the app calls
// with the key code its window returned, testable without a window.

#include <span>

#include "hsc/ui/runner_state.hpp"

namespace hsc::ui {

enum class OperatorAction {
  kNone,
  kStartOrContinue,
  kPause,
  kAbortTrial,
  kEmergencyStop,
  kResetDevice,
  kQuit,
  kAddNote,
};

/// One line of the on-screen key legend.
struct KeyBinding {
  const char* key_name;      ///< As printed: "Space / S".
  const char* xdotool_name;  ///< The X keysym name that types it: "space".
  int key;                   ///< The code highgui's waitKey returns for it.
  OperatorAction action;
  const char* label;  ///< "start / continue".
};

/// Every binding, in legend order. Letters also work in upper case; Esc is a second e-stop key.
std::span<const KeyBinding> KeyLegend();

/// What pressing `key` (a waitKey code; −1 for none) asks for in `state`; kNone when the key is
/// unbound or the action makes no sense there (e.g. quit during a trial: pause or abort first).
/// E-stop and add-note work in every state. Real-time safe.
OperatorAction MapKey(int key, RunnerState state);

/// "start_or_continue", "pause", … ; "none".
const char* ActionName(OperatorAction action);

}  // namespace hsc::ui
