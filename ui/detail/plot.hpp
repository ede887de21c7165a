#pragma once

// Internal to hsc_ui: axes, ticks and labels shared by the report figures and the replay's
// strip chart.

#include <string>
#include <vector>

#include "hsc/ui/detail/cv_image.hpp"

namespace hsc::ui::detail {

/// Tick positions at 1, 2 or 5 × 10^k covering [lo, hi] with about `target` intervals; lo and
/// hi are widened outward to the first and last tick.
std::vector<double> NiceTicks(double* lo, double* hi, int target);

/// Ticks at multiples of a nice step strictly inside [lo, hi] (the range is not changed).
std::vector<double> TicksInside(double lo, double hi, int target);

/// Whole-number ticks from `first` to at most `last` (blocks, trials).
std::vector<double> IntegerTicks(int first, int last, int target);

/// Maps a value linearly from [v0, v1] to [p0, p1] pixels.
inline double MapLinear(double v, double v0, double v1, double p0, double p1) {
  return p0 + (v - v0) / (v1 - v0) * (p1 - p0);
}

/// Draws the plot frame, ticks, tick labels, and the axis labels (the y label rotated).
void DrawAxesFrame(cv::Mat& mat, const cv::Rect& plot, double x_min, double x_max,
                   const std::vector<double>& x_ticks, double y_min, double y_max,
                   const std::vector<double>& y_ticks, const std::string& x_label,
                   const std::string& y_label, double text_scale);

/// "1.5", "-2", "0.25": short tick text.
std::string TickText(double v);

/// Text rotated to read bottom to top, centred on (cx, cy).
void PutVerticalText(cv::Mat& mat, const std::string& text, int cx, int cy, double scale,
                     Bgr colour, int thickness);

}  // namespace hsc::ui::detail
