#include "hsc/ui/operator_keys.hpp"

#include <array>

namespace hsc::ui {

namespace {

constexpr int kEscape = 27;

constexpr std::array<KeyBinding, 7> kBindings{{
    {"Space / S", "space", ' ', OperatorAction::kStartOrContinue, "start / continue"},
    {"P", "p", 'p', OperatorAction::kPause, "pause"},
    {"A", "a", 'a', OperatorAction::kAbortTrial, "abort trial"},
    {"E / Esc", "e", 'e', OperatorAction::kEmergencyStop, "EMERGENCY STOP"},
    {"R", "r", 'r', OperatorAction::kResetDevice, "reset device"},
    {"N", "n", 'n', OperatorAction::kAddNote, "add note"},
    {"Q", "q", 'q', OperatorAction::kQuit, "quit"},
}};

OperatorAction Bound(int key) {
  if (key < 0) return OperatorAction::kNone;
  // highgui may report modifier bits above the key's own code.
  int k = key & 0xFFFF;
  if (k >= 'A' && k <= 'Z') k = k - 'A' + 'a';
  if (k == kEscape) return OperatorAction::kEmergencyStop;
  if (k == 's') return OperatorAction::kStartOrContinue;
  for (const KeyBinding& b : kBindings) {
    if (b.key == k) return b.action;
  }
  return OperatorAction::kNone;
}

bool Allowed(OperatorAction action, RunnerState state) {
  using S = RunnerState;
  const bool moving = state == S::kCountdown || state == S::kTrial || state == S::kRest;
  switch (action) {
    case OperatorAction::kNone:
      return false;
    case OperatorAction::kStartOrContinue:
      return state == S::kReady || state == S::kPaused || state == S::kSetBreak;
    case OperatorAction::kPause:
      return moving;
    case OperatorAction::kAbortTrial:
      return state == S::kCountdown || state == S::kTrial || state == S::kPaused;
    case OperatorAction::kEmergencyStop:
    case OperatorAction::kAddNote:
      return true;
    case OperatorAction::kResetDevice:
    case OperatorAction::kQuit:
      return !moving;
  }
  return false;
}

}  // namespace

std::span<const KeyBinding> KeyLegend() {
  return kBindings;
}

OperatorAction MapKey(int key, RunnerState state) {
  const OperatorAction action = Bound(key);
  return Allowed(action, state) ? action : OperatorAction::kNone;
}

const char* ActionName(OperatorAction action) {
  switch (action) {
    case OperatorAction::kNone:
      return "none";
    case OperatorAction::kStartOrContinue:
      return "start_or_continue";
    case OperatorAction::kPause:
      return "pause";
    case OperatorAction::kAbortTrial:
      return "abort_trial";
    case OperatorAction::kEmergencyStop:
      return "emergency_stop";
    case OperatorAction::kResetDevice:
      return "reset_device";
    case OperatorAction::kQuit:
      return "quit";
    case OperatorAction::kAddNote:
      return "add_note";
  }
  return "none";
}

}  // namespace hsc::ui
