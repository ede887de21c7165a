#include "hsc/ui/participant_display.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "colour_search.hpp"
#include "hsc/core/model/cart_pendulum.hpp"
#include "hsc/ui/palette.hpp"

namespace hsc::ui {
namespace {

using test::FindColour;

ParticipantScreen TrialAt(const core::State& x, double t_s = 4.0) {
  ParticipantScreen screen;
  screen.kind = ScreenKind::kTrial;
  screen.task.trial_time_s = t_s;
  screen.task.x = x;
  return screen;
}

// Where the bob must be, from the paper's picture (x_c ∓ l sin θ, l cos θ) and the scale.
void ExpectBobAt(const SceneGeometry& g, const Image& frame, double x_c, double theta,
                 double sign) {
  const test::ColourBlob bob = FindColour(frame, palette::kBob);
  ASSERT_GT(bob.count, 100u);
  const double expected_x = g.centre_x_px + (x_c + sign * 2.0 * std::sin(theta)) * g.px_per_m;
  const double expected_y = g.track_y_px - 2.0 * std::cos(theta) * g.px_per_m;
  EXPECT_NEAR(bob.centroid_x, expected_x, 1.5);
  EXPECT_NEAR(bob.centroid_y, expected_y, 1.5);
  // A filled disc of the bob's radius (its antialiased rim is not exactly the colour).
  const double r = g.bob_radius_px;
  EXPECT_NEAR(static_cast<double>(bob.count), std::numbers::pi * r * r,
              2.0 * std::numbers::pi * r * 1.5);
}

TEST(ParticipantDisplay, BobCartAndGoalAreWhereTheGeometryPredicts) {
  const ParticipantDisplay display(DisplayConfig{});
  const SceneGeometry& g = display.geometry();
  Image frame = display.MakeFrame();
  for (const core::State& x : {core::State(0.7, 0.0, 1.5, 0.0), core::State(-2.2, 1.0, -3.0, 0.0),
                               core::State(std::numbers::pi, 0.0, 0.0, 0.0)}) {
    SCOPED_TRACE(testing::Message() << "state " << x.transpose());
    display.Draw(TrialAt(x), &frame);
    ExpectBobAt(g, frame, x[core::kCartPos], x[core::kTheta], -1.0);

    const test::ColourBlob cart = FindColour(frame, palette::kCart);
    ASSERT_GT(cart.count, 100u);
    EXPECT_NEAR(cart.box_centre_x(), g.centre_x_px + x[core::kCartPos] * g.px_per_m, 1.0);
    EXPECT_NEAR(cart.box_centre_y(), g.track_y_px, 1.0);
    EXPECT_NEAR(cart.max_x - cart.min_x, 2 * g.cart_half_width_px, 1.0);
  }
  // The goal ring, free of the rod when the pendulum hangs: centred l above the pivot.
  const core::State down(std::numbers::pi, 0.0, 2.0, 0.0);
  display.Draw(TrialAt(down), &frame);
  const test::ColourBlob goal = FindColour(frame, palette::kGoal);
  ASSERT_GT(goal.count, 50u);
  EXPECT_NEAR(goal.centroid_x, g.centre_x_px + 2.0 * g.px_per_m, 1.5);
  EXPECT_NEAR(goal.centroid_y, g.track_y_px - 2.0 * g.px_per_m, 1.5);
  EXPECT_NEAR(0.5 * (goal.max_x - goal.min_x), g.goal_radius_px, 2.5);
}

TEST(ParticipantDisplay, CartFurtherRightForLargerCartPosition) {
  const ParticipantDisplay display(DisplayConfig{});
  Image frame = display.MakeFrame();
  double previous = -1.0;
  for (double x_c : {-4.0, -1.0, 0.0, 0.5, 3.0, 5.0}) {
    display.Draw(TrialAt(core::State(0.3, 0.0, x_c, 0.0)), &frame);
    const double cart_x = FindColour(frame, palette::kCart).box_centre_x();
    EXPECT_GT(cart_x, previous) << "x_c = " << x_c;
    previous = cart_x;
  }
}

// Accelerating the cart to the right from upright tips the pendulum to the left (ARCHITECTURE §3):
// integrate the chosen model from rest at θ = 0 with u > 0 and look where the bob is drawn.
TEST(ParticipantDisplay, RightwardAccelerationTipsTheDrawnBobLeftForEitherCoupling) {
  for (const core::Coupling coupling : {core::Coupling::kPaper, core::Coupling::kPhysical}) {
    SCOPED_TRACE(coupling == core::Coupling::kPaper ? "paper" : "physical");
    DisplayConfig config;
    config.params.coupling = coupling;
    config.params.damping = 0.0;
    const ParticipantDisplay display(config);
    core::State x = core::State::Zero();
    for (int i = 0; i < 30; ++i) x = core::Rk4Step(config.params, x, 8.0, 1.0 / 60.0);
    ASSERT_GT(x[core::kCartPos], 0.1);  // the cart did move right
    Image frame = display.MakeFrame();
    display.Draw(TrialAt(x), &frame);
    const double bob_x = FindColour(frame, palette::kBob).centroid_x;
    const double cart_x = FindColour(frame, palette::kCart).box_centre_x();
    EXPECT_LT(bob_x, cart_x - 10.0);
    const double sign = coupling == core::Coupling::kPaper ? -1.0 : 1.0;
    ExpectBobAt(display.geometry(), frame, x[core::kCartPos], x[core::kTheta], sign);
  }
}

TEST(ParticipantDisplay, SameStateGivesTheSameFrameWhateverWasThereBefore) {
  const ParticipantDisplay display(DisplayConfig{});
  Image a = display.MakeFrame();
  Image b = display.MakeFrame();
  b.Fill(Bgr{1, 250, 3});
  const ParticipantScreen screen = TrialAt(core::State(0.4, -2.0, 1.0, 0.5), 7.25);
  display.Draw(screen, &a);
  display.Draw(TrialAt(core::State(-1.0, 0.0, -2.0, 0.0)), &b);
  display.Draw(screen, &b);
  EXPECT_EQ(test::DifferingPixels(a, b), 0u);
}

TEST(ParticipantDisplay, ScreensDifferFromTheTrialScreenAndFromEachOther) {
  const ParticipantDisplay display(DisplayConfig{});
  const core::State start(std::numbers::pi, 0.0, 0.0, 0.0);
  std::vector<ParticipantScreen> screens;
  screens.push_back(TrialAt(start, 0.0));
  for (ScreenKind kind : {ScreenKind::kCountdown, ScreenKind::kRest, ScreenKind::kSetBreak,
                          ScreenKind::kInstructions, ScreenKind::kSessionComplete}) {
    ParticipantScreen s = TrialAt(start, 0.0);
    s.kind = kind;
    s.countdown = 3;
    s.sets_done = 1;
    s.set_count = 3;
    s.break_remaining_s = 60.0;
    screens.push_back(s);
  }
  std::vector<Image> frames;
  for (const ParticipantScreen& s : screens) {
    frames.push_back(display.MakeFrame());
    display.Draw(s, &frames.back());
  }
  for (std::size_t i = 0; i < frames.size(); ++i) {
    for (std::size_t j = i + 1; j < frames.size(); ++j) {
      EXPECT_GT(test::DifferingPixels(frames[i], frames[j]), 2000u) << i << " vs " << j;
    }
  }
  // The countdown's digits differ from each other too.
  ParticipantScreen two = screens[1];
  two.countdown = 2;
  Image frame_two = display.MakeFrame();
  display.Draw(two, &frame_two);
  EXPECT_GT(test::DifferingPixels(frames[1], frame_two), 200u);
}

// The clock shows whole seconds left: the text rows change when the second changes, not before.
TEST(ParticipantDisplay, ClockTextChangesOncePerSecond) {
  const ParticipantDisplay display(DisplayConfig{});
  const core::State x(std::numbers::pi, 0.0, 0.0, 0.0);
  Image a = display.MakeFrame();
  Image b = display.MakeFrame();
  Image c = display.MakeFrame();
  display.Draw(TrialAt(x, 12.2), &a);
  display.Draw(TrialAt(x, 12.8), &b);  // still "18 s"
  display.Draw(TrialAt(x, 13.2), &c);  // "17 s"
  const int text_bottom = 110;         // the clock's text sits above the bar (y = 120)
  auto text_diff = [&](const Image& p, const Image& q) {
    std::size_t n = 0;
    for (int y = 0; y < text_bottom; ++y) {
      for (int xx = 0; xx < p.width(); ++xx) n += !(p.At(xx, y) == q.At(xx, y));
    }
    return n;
  };
  EXPECT_EQ(text_diff(a, b), 0u);
  EXPECT_GT(text_diff(a, c), 100u);
  EXPECT_GT(FindColour(a, palette::kText).count, 300u);  // the digits are there
  EXPECT_GT(test::DifferingPixels(a, b), 0u);            // the bar moved
}

TEST(ParticipantDisplay, TextScreensShowNoScene) {
  const ParticipantDisplay display(DisplayConfig{});
  Image frame = display.MakeFrame();
  ParticipantScreen rest;
  rest.kind = ScreenKind::kRest;
  display.Draw(rest, &frame);
  EXPECT_EQ(FindColour(frame, palette::kBob).count, 0u);
  EXPECT_EQ(FindColour(frame, palette::kCart).count, 0u);
  EXPECT_GT(FindColour(frame, palette::kText).count, 1000u);  // large white text
}

TEST(ParticipantDisplay, ScalesToOtherFrameSizes) {
  DisplayConfig config;
  config.width_px = 1920;
  config.height_px = 1080;
  const ParticipantDisplay display(config);
  Image frame = display.MakeFrame();
  const core::State x(1.0, 0.0, -1.0, 0.0);
  display.Draw(TrialAt(x), &frame);
  ExpectBobAt(display.geometry(), frame, -1.0, 1.0, -1.0);
}

TEST(ParticipantDisplayDeathTest, WrongFrameSizeAborts) {
  const ParticipantDisplay display(DisplayConfig{});
  Image wrong(640, 360);
  EXPECT_DEATH(display.Draw(ParticipantScreen{}, &wrong), "frame is 640x360");
}

}  // namespace
}  // namespace hsc::ui
