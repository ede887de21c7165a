#include "hsc/ui/operator_console.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "colour_search.hpp"
#include "hsc/ui/palette.hpp"
#include "hsc/ui/participant_display.hpp"

namespace hsc::ui {
namespace {

using test::FindColour;

struct Fixture {
  ParticipantDisplay display{DisplayConfig{}};
  Image participant = display.MakeFrame();
  OperatorConsole console;
  Image out = console.MakeFrame();
};

TEST(OperatorConsole, MirrorsTheParticipantViewScaledIntoItsRectangle) {
  Fixture f;
  ParticipantScreen screen;
  screen.task.x = core::State(0.8, 0.0, 2.0, 0.0);
  f.display.Draw(screen, &f.participant);
  f.console.Draw(ConsoleStatus{}, f.participant, &f.out);

  const PixelRect m = f.console.mirror_rect();
  const double scale = static_cast<double>(m.width) / f.participant.width();
  const test::ColourBlob big = FindColour(f.participant, palette::kBob);
  const test::ColourBlob small = FindColour(f.out.data(), f.out.width(), f.out.height(),
                                            palette::kBob, m.x, m.y, m.x + m.width, m.y + m.height);
  ASSERT_GT(small.count, 20u);
  EXPECT_NEAR(small.centroid_x, m.x + (big.centroid_x + 0.5) * scale - 0.5, 1.5);
  EXPECT_NEAR(small.centroid_y, m.y + (big.centroid_y + 0.5) * scale - 0.5, 1.5);
  // Nothing of the bob's colour outside the mirror.
  EXPECT_EQ(FindColour(f.out, palette::kBob).count, small.count);
}

TEST(OperatorConsole, LegendHighlightsOnlyTheKeysUsableNow) {
  Fixture f;
  ConsoleStatus ready;
  ready.runner_state = RunnerState::kReady;
  ConsoleStatus trial = ready;
  trial.runner_state = RunnerState::kTrial;
  Image in_trial = f.console.MakeFrame();
  f.console.Draw(ready, f.participant, &f.out);
  f.console.Draw(trial, f.participant, &in_trial);
  // The legend is drawn differently (start is usable in ready, pause in trial) ...
  const PixelRect l = f.console.legend_rect();
  std::size_t legend_diff = 0;
  for (int y = l.y; y < l.y + l.height; ++y) {
    for (int x = l.x; x < l.x + l.width; ++x) legend_diff += !(f.out.At(x, y) == in_trial.At(x, y));
  }
  EXPECT_GT(legend_diff, 500u);
}

TEST(OperatorConsole, FaultTextChangesThePicture) {
  Fixture f;
  ConsoleStatus ok;
  ok.device_mode = "admittance";
  ConsoleStatus fault = ok;
  fault.fault_text = "force limit 80 N exceeded";
  Image with_fault = f.console.MakeFrame();
  f.console.Draw(ok, f.participant, &f.out);
  f.console.Draw(fault, f.participant, &with_fault);
  EXPECT_GT(test::DifferingPixels(f.out, with_fault), 300u);
}

TEST(OperatorConsole, TheSetUpChecklistAndPromptLeaveTheMirrorAndTheKeysAlone) {
  Fixture f;
  ConsoleStatus plain;
  plain.runner_state = RunnerState::kReady;
  ConsoleStatus setup = plain;
  setup.setup_checklist = {"[x] zero force sensor", "[>] arm model", "[ ] workspace",
                           "[ ] display check"};
  setup.setup_prompt = "Set-up 2/4, arm model: arm mass 2 kg, inertia 3 kg.  Space / S: done";
  Image with_setup = f.console.MakeFrame();
  f.console.Draw(plain, f.participant, &f.out);
  f.console.Draw(setup, f.participant, &with_setup);
  EXPECT_GT(test::DifferingPixels(f.out, with_setup), 1000u);
  const PixelRect l = f.console.legend_rect();
  const PixelRect m = f.console.mirror_rect();
  std::size_t legend_diff = 0;
  std::size_t mirror_diff = 0;
  // The keys fill the legend's upper part; the prompt goes under them.
  const int keys_bottom = l.y + l.height * 6 / 10;
  std::size_t under_keys = 0;
  for (int y = l.y; y < l.y + l.height; ++y) {
    for (int x = l.x; x < l.x + l.width; ++x) {
      const bool differs = !(f.out.At(x, y) == with_setup.At(x, y));
      (y < keys_bottom ? legend_diff : under_keys) += differs ? 1 : 0;
    }
  }
  EXPECT_GT(under_keys, 500u) << "the prompt is drawn under the keys";
  for (int y = m.y; y < m.y + m.height; ++y) {
    for (int x = m.x; x < m.x + m.width; ++x)
      mirror_diff += !(f.out.At(x, y) == with_setup.At(x, y));
  }
  EXPECT_EQ(legend_diff, 0u) << "the checklist and the prompt leave the keys alone";
  EXPECT_EQ(mirror_diff, 0u) << "and beside the participant's mirror";
}

TEST(OperatorConsole, RejectsATooSmallLayout) {
  EXPECT_THROW(OperatorConsole(ConsoleLayout{640, 480}), std::invalid_argument);
}

}  // namespace
}  // namespace hsc::ui
