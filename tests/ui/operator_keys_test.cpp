#include "hsc/ui/operator_keys.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>

namespace hsc::ui {
namespace {

constexpr RunnerState kAllStates[] = {
    RunnerState::kReady,   RunnerState::kCountdown, RunnerState::kTrial,
    RunnerState::kRest,    RunnerState::kSetBreak,  RunnerState::kPaused,
    RunnerState::kFaulted, RunnerState::kDone,      RunnerState::kQuit};

TEST(MapKey, EmergencyStopAndNoteWorkInEveryState) {
  for (RunnerState s : kAllStates) {
    EXPECT_EQ(MapKey('e', s), OperatorIntent::kEmergencyStop) << RunnerStateName(s);
    EXPECT_EQ(MapKey(27, s), OperatorIntent::kEmergencyStop) << RunnerStateName(s);
    EXPECT_EQ(MapKey('E', s), OperatorIntent::kEmergencyStop) << RunnerStateName(s);
    EXPECT_EQ(MapKey('n', s), OperatorIntent::kAddNote) << RunnerStateName(s);
  }
}

TEST(MapKey, EachActionOnlyWhereItMakesSense) {
  struct Case {
    int key;
    RunnerState state;
    OperatorIntent expected;
  };
  const Case cases[] = {
      {' ', RunnerState::kReady, OperatorIntent::kStartOrContinue},
      {'s', RunnerState::kPaused, OperatorIntent::kStartOrContinue},
      {'S', RunnerState::kSetBreak, OperatorIntent::kStartOrContinue},
      {' ', RunnerState::kTrial, OperatorIntent::kNone},
      {'p', RunnerState::kTrial, OperatorIntent::kPause},
      {'p', RunnerState::kCountdown, OperatorIntent::kPause},
      {'p', RunnerState::kReady, OperatorIntent::kNone},
      {'a', RunnerState::kTrial, OperatorIntent::kAbortTrial},
      {'a', RunnerState::kPaused, OperatorIntent::kAbortTrial},
      {'a', RunnerState::kSetBreak, OperatorIntent::kNone},
      {'r', RunnerState::kFaulted, OperatorIntent::kResetDevice},
      {'r', RunnerState::kTrial, OperatorIntent::kNone},
      {'q', RunnerState::kTrial, OperatorIntent::kNone},
      {'q', RunnerState::kDone, OperatorIntent::kQuit},
      {'Q', RunnerState::kReady, OperatorIntent::kQuit},
      {'x', RunnerState::kReady, OperatorIntent::kNone},
      {-1, RunnerState::kReady, OperatorIntent::kNone},
  };
  for (const Case& c : cases) {
    EXPECT_EQ(MapKey(c.key, c.state), c.expected)
        << "key " << c.key << " in " << RunnerStateName(c.state) << ": got "
        << ToString(MapKey(c.key, c.state));
  }
}

TEST(MapKey, IgnoresModifierBitsAboveTheKeyCode) {
  EXPECT_EQ(MapKey(0x100000 | 'q', RunnerState::kReady), OperatorIntent::kQuit);
}

TEST(KeyLegend, EveryActionHasOneLabelledKeyThatMapsToIt) {
  std::set<OperatorIntent> seen;
  for (const KeyBinding& b : KeyLegend()) {
    EXPECT_FALSE(std::string(b.label).empty());
    EXPECT_FALSE(std::string(b.key_name).empty());
    EXPECT_TRUE(seen.insert(b.intent).second) << ToString(b.intent);
    bool works_somewhere = false;
    for (RunnerState s : kAllStates) works_somewhere |= MapKey(b.key, s) == b.intent;
    EXPECT_TRUE(works_somewhere) << b.label;
  }
  EXPECT_EQ(seen.size(), 7u);  // start/continue, pause, abort, e-stop, reset, quit, note
  EXPECT_FALSE(seen.contains(OperatorIntent::kNone));
}

// The confirmations are the app's reading of the start key while something waits for one
// (a set-up step, a restarted device): no key states them and no key maps to them.
TEST(MapKey, NoKeyStatesAConfirmation) {
  for (const KeyBinding& b : KeyLegend()) {
    EXPECT_NE(b.intent, OperatorIntent::kConfirmEnable) << b.label;
    EXPECT_NE(b.intent, OperatorIntent::kConfirmSetupStep) << b.label;
  }
  for (RunnerState s : kAllStates) {
    for (int key = 0; key < 256; ++key) {
      const OperatorIntent intent = MapKey(key, s);
      EXPECT_NE(intent, OperatorIntent::kConfirmEnable) << key << " in " << RunnerStateName(s);
      EXPECT_NE(intent, OperatorIntent::kConfirmSetupStep) << key << " in " << RunnerStateName(s);
    }
  }
}

}  // namespace
}  // namespace hsc::ui
