#pragma once

// Internal to hsc_ui: an OpenCV header over an Image's pixels (no copy, no allocation) and the
// text helpers every screen uses. Not part of the public API.

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <string_view>

#include "hsc/ui/image.hpp"

namespace hsc::ui::detail {

inline cv::Mat AsMat(Image& image) {
  return cv::Mat(image.height(), image.width(), CV_8UC3, image.data());
}
inline cv::Mat AsMat(const Image& image) {
  // OpenCV's header type has no const form; callers only read through it.
  return cv::Mat(image.height(), image.width(), CV_8UC3, const_cast<std::uint8_t*>(image.data()));
}
inline cv::Scalar ToScalar(Bgr c) {
  return cv::Scalar(c.b, c.g, c.r);
}
inline cv::Point ToCv(PixelPoint p) {
  return cv::Point(p.x, p.y);
}

enum class Align { kLeft, kCentre, kRight };

/// Draws antialiased text whose baseline is at y, aligned on x.
void PutText(cv::Mat& mat, std::string_view text, int x, int y, double scale, Bgr colour,
             int thickness, Align align = Align::kLeft);

/// Width in pixels of text drawn with PutText at this scale and thickness.
int TextWidth(std::string_view text, double scale, int thickness);

}  // namespace hsc::ui::detail
