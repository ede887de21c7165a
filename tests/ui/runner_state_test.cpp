#include "hsc/ui/runner_state.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>

namespace hsc::ui {
namespace {

TEST(RunnerState, EveryStateHasItsOwnName) {
  const std::set<std::string> names = {
      RunnerStateName(RunnerState::kReady),    RunnerStateName(RunnerState::kCountdown),
      RunnerStateName(RunnerState::kTrial),    RunnerStateName(RunnerState::kRest),
      RunnerStateName(RunnerState::kSetBreak), RunnerStateName(RunnerState::kPaused),
      RunnerStateName(RunnerState::kFaulted),  RunnerStateName(RunnerState::kDone),
      RunnerStateName(RunnerState::kQuit)};
  EXPECT_EQ(names.size(), 9u);
  EXPECT_EQ(names.count("unknown"), 0u);
}

TEST(RunnerState, NamesAreTheOnesTheConsoleAndTheRefusalsPrint) {
  EXPECT_STREQ(RunnerStateName(RunnerState::kReady), "ready");
  EXPECT_STREQ(RunnerStateName(RunnerState::kCountdown), "countdown");
  EXPECT_STREQ(RunnerStateName(RunnerState::kTrial), "trial");
  EXPECT_STREQ(RunnerStateName(RunnerState::kRest), "rest");
  EXPECT_STREQ(RunnerStateName(RunnerState::kSetBreak), "set break");
  EXPECT_STREQ(RunnerStateName(RunnerState::kPaused), "paused");
  EXPECT_STREQ(RunnerStateName(RunnerState::kFaulted), "faulted");
  EXPECT_STREQ(RunnerStateName(RunnerState::kDone), "done");
  EXPECT_STREQ(RunnerStateName(RunnerState::kQuit), "quit");
}

TEST(RunnerState, AValueOutsideTheStatesIsUnknown) {
  EXPECT_STREQ(RunnerStateName(static_cast<RunnerState>(200)), "unknown");
}

}  // namespace
}  // namespace hsc::ui
