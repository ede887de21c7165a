#include "hsc/app/cli/session_display.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <sstream>
#include <string>

namespace hsc::app {
namespace {

RunnerSnapshot InSetUp(SetupStep step, bool waiting, const std::string& prompt) {
  RunnerSnapshot s;
  s.state = RunnerState::kReady;
  s.setup_step = static_cast<int>(step);
  s.setup_waiting = waiting;
  std::memcpy(s.setup_prompt.data(), prompt.data(), prompt.size());
  return s;
}

RunnerSnapshot WithMessage(const std::string& text, std::uint32_t count) {
  RunnerSnapshot s;
  s.state = RunnerState::kFaulted;
  std::strncpy(s.message.data(), text.c_str(), s.message.size() - 1);
  s.message_count = count;
  return s;
}

TEST(ProgressPrinterFaults, TheSameFaultTwiceIsPrintedTwice) {
  std::ostringstream out;
  ProgressPrinter printer(&out);
  printer.Update(WithMessage("device lost: its liveliness lapsed", 1));
  printer.Update(WithMessage("device lost: its liveliness lapsed", 1));  // read again
  printer.Update(WithMessage("device lost: its liveliness lapsed", 2));  // set again
  EXPECT_EQ(out.str(),
            "runner: device lost: its liveliness lapsed\n"
            "runner: device lost: its liveliness lapsed\n");
}

TEST(ProgressPrinter, ATrialStartIsALineAndNoOutputPrintsNothing) {
  std::ostringstream out;
  ProgressPrinter printer(&out);
  RunnerSnapshot s;
  s.state = RunnerState::kTrial;
  s.set_index = 1;
  s.trial_in_set = 2;
  s.attempt = 2;
  printer.Update(s);
  printer.Update(s);
  EXPECT_EQ(out.str(), "set 2 trial 3 attempt 2: running\n");
  ProgressPrinter silent(nullptr);
  silent.Update(s);
}

TEST(SessionDisplay, DuringTheSetUpTheParticipantSeesTheInstructions) {
  for (int step = 0; step <= kSetupStepCount; ++step) {
    const RunnerSnapshot s = InSetUp(static_cast<SetupStep>(step), true, "");
    EXPECT_EQ(ParticipantScreenFor(s).kind, ui::ScreenKind::kInstructions) << step;
  }
}

TEST(SessionDisplay, TheConsoleChecklistMarksDoneAwaitedAndComingSteps) {
  const RunnerSnapshot s = InSetUp(SetupStep::kWorkspace, true, "limits -0.4 .. 0.4 m");
  const ui::ConsoleStatus status = ConsoleStatusFor(s, "P01", 1, 30.0);
  ASSERT_EQ(status.setup_checklist.size(), static_cast<std::size_t>(kSetupStepCount));
  EXPECT_EQ(status.setup_checklist[0], "[x] zero force sensor");
  EXPECT_EQ(status.setup_checklist[1], "[x] arm model");
  EXPECT_EQ(status.setup_checklist[2], "[>] workspace");
  EXPECT_EQ(status.setup_checklist[3], "[ ] display check");
  EXPECT_EQ(status.setup_prompt,
            "Set-up 3/4, workspace: limits -0.4 .. 0.4 m.  Space / S: done,  Q: stop");
  const RunnerSnapshot scripted = InSetUp(SetupStep::kZeroSensor, false, "arm relaxed");
  EXPECT_EQ(ConsoleStatusFor(scripted, "P01", 1, 30.0).setup_prompt,
            "Set-up 1/4, zero force sensor: arm relaxed  (scripted)");
  const RunnerSnapshot done = InSetUp(static_cast<SetupStep>(kSetupStepCount), false, "");
  EXPECT_TRUE(ConsoleStatusFor(done, "P01", 1, 30.0).setup_checklist.empty());
  EXPECT_TRUE(ConsoleStatusFor(done, "P01", 1, 30.0).setup_prompt.empty());
}

}  // namespace
}  // namespace hsc::app
