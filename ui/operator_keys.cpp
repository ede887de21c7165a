#include "hsc/ui/operator_keys.hpp"

#include <array>

namespace hsc::ui {

namespace {

constexpr int kEscape = 27;

constexpr std::array<KeyBinding, 7> kBindings{{
    {"Space / S", "space", ' ', OperatorIntent::kStartOrContinue, "start / continue"},
    {"P", "p", 'p', OperatorIntent::kPause, "pause"},
    {"A", "a", 'a', OperatorIntent::kAbortTrial, "abort trial"},
    {"E / Esc", "e", 'e', OperatorIntent::kEmergencyStop, "EMERGENCY STOP"},
    {"R", "r", 'r', OperatorIntent::kResetDevice, "reset device"},
    {"N", "n", 'n', OperatorIntent::kAddNote, "add note"},
    {"Q", "q", 'q', OperatorIntent::kQuit, "quit"},
}};

OperatorIntent Bound(int key) {
  if (key < 0) return OperatorIntent::kNone;
  // highgui may report modifier bits above the key's own code.
  int k = key & 0xFFFF;
  if (k >= 'A' && k <= 'Z') k = k - 'A' + 'a';
  if (k == kEscape) return OperatorIntent::kEmergencyStop;
  if (k == 's') return OperatorIntent::kStartOrContinue;
  for (const KeyBinding& b : kBindings) {
    if (b.key == k) return b.intent;
  }
  return OperatorIntent::kNone;
}

bool Allowed(OperatorIntent intent, RunnerState state) {
  using S = RunnerState;
  const bool moving = state == S::kCountdown || state == S::kTrial || state == S::kRest;
  switch (intent) {
    case OperatorIntent::kNone:
    case OperatorIntent::kConfirmEnable:  // no key of its own: the app's reading of a key
    case OperatorIntent::kConfirmSetupStep:
      return false;
    case OperatorIntent::kStartOrContinue:
      return state == S::kReady || state == S::kPaused || state == S::kSetBreak;
    case OperatorIntent::kPause:
      return moving;
    case OperatorIntent::kAbortTrial:
      return state == S::kCountdown || state == S::kTrial || state == S::kPaused;
    case OperatorIntent::kEmergencyStop:
    case OperatorIntent::kAddNote:
      return true;
    case OperatorIntent::kResetDevice:
    case OperatorIntent::kQuit:
      return !moving;
  }
  return false;
}

}  // namespace

std::span<const KeyBinding> KeyLegend() {
  return kBindings;
}

OperatorIntent MapKey(int key, RunnerState state) {
  const OperatorIntent intent = Bound(key);
  return Allowed(intent, state) ? intent : OperatorIntent::kNone;
}

}  // namespace hsc::ui
