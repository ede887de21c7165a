#include "hsc/ui/scene_geometry.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace hsc::ui {
namespace {

TEST(SceneGeometry, TrackEndsSitAtPlusMinusHalfLengthAndEverythingFits) {
  const DisplayConfig config;
  const SceneGeometry g = MakeSceneGeometry(config);
  EXPECT_NEAR(g.track_right_px - g.centre_x_px, 5.0 * g.px_per_m, 0.5);
  EXPECT_NEAR(g.centre_x_px - g.track_left_px, 5.0 * g.px_per_m, 0.5);
  // A pendulum lying flat beyond either end stays on screen, as does one standing or hanging.
  const double reach_px = (5.0 + config.params.length_m) * g.px_per_m + g.bob_radius_px;
  EXPECT_LE(g.centre_x_px + reach_px, config.width_px);
  EXPECT_GE(g.centre_x_px - reach_px, 0.0);
  const double up_px = config.params.length_m * g.px_per_m + g.goal_radius_px;
  EXPECT_GE(g.track_y_px - up_px, 0.15 * config.height_px);  // below the clock band
  EXPECT_LE(g.track_y_px + config.params.length_m * g.px_per_m + g.bob_radius_px, config.height_px);
}

TEST(SceneGeometry, BobFollowsTheCouplingsOffset) {
  DisplayConfig config;
  const core::State x(0.5, 0.0, 1.0, 0.0);
  for (const core::Coupling coupling : {core::Coupling::kPaper, core::Coupling::kPhysical}) {
    config.params.coupling = coupling;
    const SceneGeometry g = MakeSceneGeometry(config);
    const double sign = coupling == core::Coupling::kPaper ? -1.0 : 1.0;
    const double expected_x = g.centre_x_px + (1.0 + sign * 2.0 * std::sin(0.5)) * g.px_per_m;
    const double expected_y = g.track_y_px - 2.0 * std::cos(0.5) * g.px_per_m;
    const PixelPoint bob = BobPixel(g, x);
    EXPECT_NEAR(bob.x, expected_x, 0.5);
    EXPECT_NEAR(bob.y, expected_y, 0.5);
  }
}

TEST(SceneGeometry, HangingBobIsBelowThePivotAndGoalAboveIt) {
  const SceneGeometry g = MakeSceneGeometry(DisplayConfig{});
  const core::State down(std::numbers::pi, 0.0, -2.0, 0.0);
  const PixelPoint cart = CartPixel(g, down);
  const PixelPoint bob = BobPixel(g, down);
  const PixelPoint goal = GoalPixel(g, down);
  EXPECT_EQ(bob.x, cart.x);
  EXPECT_NEAR(bob.y - cart.y, 2.0 * g.px_per_m, 0.5);
  EXPECT_EQ(goal.x, cart.x);
  EXPECT_NEAR(cart.y - goal.y, 2.0 * g.px_per_m, 0.5);
}

TEST(SceneGeometry, RejectsUnusableConfigNamingTheField) {
  DisplayConfig config;
  config.params.length_m = -1.0;
  try {
    MakeSceneGeometry(config);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("params.length_m"), std::string::npos) << e.what();
  }
  config = DisplayConfig{};
  config.width_px = 100;
  EXPECT_THROW(MakeSceneGeometry(config), std::invalid_argument);
  config = DisplayConfig{};
  config.track_half_length_m = std::nan("");
  EXPECT_THROW(MakeSceneGeometry(config), std::invalid_argument);
}

}  // namespace
}  // namespace hsc::ui
