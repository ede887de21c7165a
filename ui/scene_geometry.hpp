#pragma once

// Where the task scene's parts land on the participant's screen: metres of the task to pixels.
// The tests predict the drawn positions from these numbers and find the parts by colour.

#include "hsc/core/model/cart_pendulum.hpp"
#include "hsc/ui/image.hpp"

namespace hsc::ui {

/// What the participant display draws and how big.
struct DisplayConfig {
  int width_px = 1280;
  int height_px = 720;
  core::CartPendulumParams params;   ///< length_m and coupling decide the drawing.
  double track_half_length_m = 5.0;  ///< The cart track's ends (display units, ARCHITECTURE §3).
  double trial_duration_s = 30.0;    ///< For the trial clock.
};

/// The scene's scale and placement for one DisplayConfig.
struct SceneGeometry {
  double px_per_m = 0.0;   ///< Same scale both ways.
  int centre_x_px = 0;     ///< x_c = 0.
  int track_y_px = 0;      ///< Height of the track and of the pivot on the cart.
  int track_left_px = 0;   ///< −track_half_length_m.
  int track_right_px = 0;  ///< +track_half_length_m.
  int cart_half_width_px = 0;
  int cart_half_height_px = 0;
  int bob_radius_px = 0;
  int goal_radius_px = 0;  ///< The faint ring where the bob sits when upright.
  int rod_thickness_px = 0;
  double length_m = 0.0;
  core::CartPendulumParams params;
};

/// Scale and placement so that the track, both ends and a pendulum hanging or standing at either
/// end fit with margins, leaving the top band for the clock.
/// @throws std::invalid_argument naming the field if the config is unusable (size below
/// 320×240, non-positive length or track, non-finite values).
SceneGeometry MakeSceneGeometry(const DisplayConfig& config);

/// Pixel column of a cart position x_c (m). Real-time safe.
int CartPixelX(const SceneGeometry& g, double cart_position_m);
/// The cart position x_c (m) drawn at pixel column `x_px` (CartPixelX's inverse). Real-time safe.
double CartPositionAtPixelX(const SceneGeometry& g, double x_px);
/// Centre of the cart's body (the pivot is at its centre). Real-time safe.
PixelPoint CartPixel(const SceneGeometry& g, const core::State& x);
/// Centre of the bob: (x_c + BobOffsetX(θ), l cos θ) above the pivot. Real-time safe.
PixelPoint BobPixel(const SceneGeometry& g, const core::State& x);
/// Centre of the upright goal marker: the bob's place at θ = 0 over the current cart.
PixelPoint GoalPixel(const SceneGeometry& g, const core::State& x);

}  // namespace hsc::ui
