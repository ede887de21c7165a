#pragma once

// The operator's keys and the intent each states in each runner state: a pure function the app
// calls with the key code its window returned, testable without a window.

#include <span>

#include "hsc/ui/operator_intent.hpp"
#include "hsc/ui/runner_state.hpp"

namespace hsc::ui {

/// One line of the on-screen key legend.
struct KeyBinding {
  const char* key_name;      ///< As printed: "Space / S".
  const char* xdotool_name;  ///< The X keysym name that types it: "space".
  int key;                   ///< The code highgui's waitKey returns for it.
  OperatorIntent intent;
  const char* label;  ///< "start / continue".
};

/// Every binding, in legend order: start / continue, pause, abort trial, e-stop, reset device,
/// add note, quit (the other intents are the app's: a confirmation is the start key's meaning
/// while a set-up step or a restarted device waits). Letters also work in upper case; Esc is a
/// second e-stop key.
std::span<const KeyBinding> KeyLegend();

/// What pressing `key` (a waitKey code; −1 for none) asks for in `state`; kNone when the key is
/// unbound or the intent makes no sense there (e.g. quit during a trial: pause or abort first).
/// E-stop and add-note work in every state. Real-time safe.
OperatorIntent MapKey(int key, RunnerState state);

}  // namespace hsc::ui
