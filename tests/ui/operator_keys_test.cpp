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
    EXPECT_EQ(MapKey('e', s), OperatorAction::kEmergencyStop) << RunnerStateName(s);
    EXPECT_EQ(MapKey(27, s), OperatorAction::kEmergencyStop) << RunnerStateName(s);
    EXPECT_EQ(MapKey('E', s), OperatorAction::kEmergencyStop) << RunnerStateName(s);
    EXPECT_EQ(MapKey('n', s), OperatorAction::kAddNote) << RunnerStateName(s);
  }
}

TEST(MapKey, EachActionOnlyWhereItMakesSense) {
  struct Case {
    int key;
    RunnerState state;
    OperatorAction expected;
  };
  const Case cases[] = {
      {' ', RunnerState::kReady, OperatorAction::kStartOrContinue},
      {'s', RunnerState::kPaused, OperatorAction::kStartOrContinue},
      {'S', RunnerState::kSetBreak, OperatorAction::kStartOrContinue},
      {' ', RunnerState::kTrial, OperatorAction::kNone},
      {'p', RunnerState::kTrial, OperatorAction::kPause},
      {'p', RunnerState::kCountdown, OperatorAction::kPause},
      {'p', RunnerState::kReady, OperatorAction::kNone},
      {'a', RunnerState::kTrial, OperatorAction::kAbortTrial},
      {'a', RunnerState::kPaused, OperatorAction::kAbortTrial},
      {'a', RunnerState::kSetBreak, OperatorAction::kNone},
      {'r', RunnerState::kFaulted, OperatorAction::kResetDevice},
      {'r', RunnerState::kTrial, OperatorAction::kNone},
      {'q', RunnerState::kTrial, OperatorAction::kNone},
      {'q', RunnerState::kDone, OperatorAction::kQuit},
      {'Q', RunnerState::kReady, OperatorAction::kQuit},
      {'x', RunnerState::kReady, OperatorAction::kNone},
      {-1, RunnerState::kReady, OperatorAction::kNone},
  };
  for (const Case& c : cases) {
    EXPECT_EQ(MapKey(c.key, c.state), c.expected)
        << "key " << c.key << " in " << RunnerStateName(c.state) << ": got "
        << ActionName(MapKey(c.key, c.state));
  }
}

TEST(MapKey, IgnoresModifierBitsAboveTheKeyCode) {
  EXPECT_EQ(MapKey(0x100000 | 'q', RunnerState::kReady), OperatorAction::kQuit);
}

TEST(KeyLegend, EveryActionHasOneLabelledKeyThatMapsToIt) {
  std::set<OperatorAction> seen;
  for (const KeyBinding& b : KeyLegend()) {
    EXPECT_FALSE(std::string(b.label).empty());
    EXPECT_FALSE(std::string(b.key_name).empty());
    EXPECT_TRUE(seen.insert(b.action).second) << ActionName(b.action);
    bool works_somewhere = false;
    for (RunnerState s : kAllStates) works_somewhere |= MapKey(b.key, s) == b.action;
    EXPECT_TRUE(works_somewhere) << b.label;
  }
  EXPECT_EQ(seen.size(), 7u);  // start/continue, pause, abort, e-stop, reset, quit, note
  EXPECT_FALSE(seen.contains(OperatorAction::kNone));
}

}  // namespace
}  // namespace hsc::ui
