#include "hsc/ui/detail/plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace hsc::ui::detail {

namespace {

constexpr Bgr kInk{0, 0, 0};

double NiceStep(double span, int target) {
  const double raw = span / std::max(1, target);
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / magnitude;
  // The nearest of 1, 2, 5, 10 on a log scale.
  const double nice = f < 1.5 ? 1.0 : f < 3.0 ? 2.0 : f < 7.0 ? 5.0 : 10.0;
  return nice * magnitude;
}

}  // namespace

std::vector<double> NiceTicks(double* lo, double* hi, int target) {
  if (!(*hi > *lo)) {
    const double pad = std::abs(*lo) > 0.0 ? 0.5 * std::abs(*lo) : 1.0;
    *lo -= pad;
    *hi += pad;
  }
  const double step = NiceStep(*hi - *lo, target);
  *lo = std::floor(*lo / step + 1e-9) * step;
  *hi = std::ceil(*hi / step - 1e-9) * step;
  std::vector<double> ticks;
  const int n = static_cast<int>(std::lround((*hi - *lo) / step));
  for (int i = 0; i <= n; ++i) ticks.push_back(*lo + i * step);
  return ticks;
}

std::vector<double> TicksInside(double lo, double hi, int target) {
  const double step = NiceStep(hi - lo, target);
  std::vector<double> ticks;
  const double first = std::ceil(lo / step - 1e-9);
  for (int i = 0; (first + i) * step <= hi + 1e-9 * step; ++i) {
    const double t = (first + i) * step;
    ticks.push_back(std::abs(t) < 1e-12 * step ? 0.0 : t);
  }
  return ticks;
}

std::vector<double> IntegerTicks(int first, int last, int target) {
  const double step = std::max(1.0, std::round(NiceStep(std::max(1, last - first), target)));
  std::vector<double> ticks;
  for (double t = first; t <= last + 1e-9; t += step) ticks.push_back(t);
  return ticks;
}

std::string TickText(double v) {
  char buf[32];
  if (std::abs(v) < 1e-12) return "0";
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

void PutVerticalText(cv::Mat& mat, const std::string& text, int cx, int cy, double scale,
                     Bgr colour, int thickness) {
  int baseline = 0;
  const cv::Size size = cv::getTextSize(text, cv::FONT_HERSHEY_DUPLEX, scale, thickness, &baseline);
  cv::Mat strip(size.height + baseline + 4, size.width + 4, CV_8UC3);
  // Blend over what is there: take the background under the rotated box first.
  const int w = strip.rows;
  const int h = strip.cols;
  const cv::Rect target(cx - w / 2, cy - h / 2, w, h);
  const cv::Rect inside = target & cv::Rect(0, 0, mat.cols, mat.rows);
  if (inside.area() != target.area()) return;
  cv::rotate(mat(target), strip, cv::ROTATE_90_CLOCKWISE);
  cv::putText(strip, text, cv::Point(2, size.height + 2), cv::FONT_HERSHEY_DUPLEX, scale,
              ToScalar(colour), thickness, cv::LINE_AA);
  cv::Mat rotated;
  cv::rotate(strip, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
  rotated.copyTo(mat(target));
}

void DrawAxesFrame(cv::Mat& mat, const cv::Rect& plot, double x_min, double x_max,
                   const std::vector<double>& x_ticks, double y_min, double y_max,
                   const std::vector<double>& y_ticks, const std::string& x_label,
                   const std::string& y_label, double text_scale) {
  const int tick_len = std::max(4, static_cast<int>(6 * text_scale / 0.55));
  const int thick = 1;
  cv::rectangle(mat, plot, ToScalar(kInk), thick, cv::LINE_8);
  const double tick_scale = text_scale;
  for (double t : x_ticks) {
    const int px =
        static_cast<int>(std::lround(MapLinear(t, x_min, x_max, plot.x, plot.x + plot.width - 1)));
    cv::line(mat, cv::Point(px, plot.y + plot.height - 1),
             cv::Point(px, plot.y + plot.height - 1 + tick_len), ToScalar(kInk), thick);
    PutText(mat, TickText(t), px,
            plot.y + plot.height + tick_len + static_cast<int>(22 * text_scale / 0.55), tick_scale,
            kInk, 1, Align::kCentre);
  }
  int widest = 0;
  for (double t : y_ticks) {
    const int py =
        static_cast<int>(std::lround(MapLinear(t, y_min, y_max, plot.y + plot.height - 1, plot.y)));
    cv::line(mat, cv::Point(plot.x - tick_len, py), cv::Point(plot.x, py), ToScalar(kInk), thick);
    const std::string text = TickText(t);
    widest = std::max(widest, TextWidth(text, tick_scale, 1));
    PutText(mat, text, plot.x - tick_len - 4, py + static_cast<int>(7 * text_scale / 0.55),
            tick_scale, kInk, 1, Align::kRight);
  }
  PutText(mat, x_label, plot.x + plot.width / 2,
          plot.y + plot.height + tick_len + static_cast<int>(52 * text_scale / 0.55),
          text_scale * 1.1, kInk, 1, Align::kCentre);
  PutVerticalText(mat, y_label,
                  plot.x - tick_len - widest - static_cast<int>(24 * text_scale / 0.55),
                  plot.y + plot.height / 2, text_scale * 1.1, kInk, 1);
}

}  // namespace hsc::ui::detail
