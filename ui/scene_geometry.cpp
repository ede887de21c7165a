#include "hsc/ui/scene_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace hsc::ui {

namespace {

void Require(bool ok, const std::string& what, double value, const char* expected) {
  if (!ok) {
    throw std::invalid_argument("display config " + what + " = " + std::to_string(value) +
                                ": expected " + expected);
  }
}

int Round(double v) {
  return static_cast<int>(std::lround(v));
}

}  // namespace

SceneGeometry MakeSceneGeometry(const DisplayConfig& config) {
  Require(config.width_px >= 320 && config.width_px <= 16384, "width_px", config.width_px,
          "320..16384");
  Require(config.height_px >= 240 && config.height_px <= 16384, "height_px", config.height_px,
          "240..16384");
  Require(std::isfinite(config.params.length_m) && config.params.length_m > 0.0, "params.length_m",
          config.params.length_m, "a finite length > 0 m");
  Require(std::isfinite(config.track_half_length_m) && config.track_half_length_m > 0.0,
          "track_half_length_m", config.track_half_length_m, "a finite length > 0 m");
  Require(std::isfinite(config.trial_duration_s) && config.trial_duration_s > 0.0,
          "trial_duration_s", config.trial_duration_s, "a finite duration > 0 s");

  const double w = config.width_px;
  const double h = config.height_px;
  const double l = config.params.length_m;
  // Horizontally: the track plus a pendulum lying flat beyond either end, with 3 % margins.
  const double scale_x = 0.94 * w / (2.0 * (config.track_half_length_m + l));
  // Vertically: below the top 18 % (clock), the pendulum up and down plus the bob, 4 % margin.
  const double scale_y = 0.78 * h / (2.0 * l * 1.12);
  SceneGeometry g;
  g.px_per_m = std::min(scale_x, scale_y);
  g.centre_x_px = Round(w / 2.0);
  // The pivot in the middle of the band below the clock.
  g.track_y_px = Round(0.59 * h);
  g.track_left_px = CartPixelX(g, -config.track_half_length_m);
  g.track_right_px = CartPixelX(g, config.track_half_length_m);
  g.bob_radius_px = std::max(6, Round(0.11 * l * g.px_per_m));
  g.goal_radius_px = g.bob_radius_px + std::max(4, Round(0.03 * h));
  g.cart_half_width_px = std::max(12, Round(0.035 * w));
  g.cart_half_height_px = std::max(8, Round(0.03 * h));
  g.rod_thickness_px = std::max(3, Round(0.009 * h));
  g.length_m = l;
  g.params = config.params;
  return g;
}

int CartPixelX(const SceneGeometry& g, double cart_position_m) {
  return g.centre_x_px + Round(cart_position_m * g.px_per_m);
}

double CartPositionAtPixelX(const SceneGeometry& g, double x_px) {
  return (x_px - g.centre_x_px) / g.px_per_m;
}

PixelPoint CartPixel(const SceneGeometry& g, const core::State& x) {
  return PixelPoint{CartPixelX(g, x[core::kCartPos]), g.track_y_px};
}

PixelPoint BobPixel(const SceneGeometry& g, const core::State& x) {
  const double theta = x[core::kTheta];
  const double bob_x_m = x[core::kCartPos] + core::BobOffsetX(g.params, theta);
  const double bob_up_m = g.length_m * std::cos(theta);
  return PixelPoint{g.centre_x_px + Round(bob_x_m * g.px_per_m),
                    g.track_y_px - Round(bob_up_m * g.px_per_m)};
}

PixelPoint GoalPixel(const SceneGeometry& g, const core::State& x) {
  return PixelPoint{CartPixelX(g, x[core::kCartPos]),
                    g.track_y_px - Round(g.length_m * g.px_per_m)};
}

}  // namespace hsc::ui
