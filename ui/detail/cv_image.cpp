#include "hsc/ui/detail/cv_image.hpp"

#include <string>

namespace hsc::ui::detail {

namespace {
constexpr int kFont = cv::FONT_HERSHEY_DUPLEX;
}

int TextWidth(std::string_view text, double scale, int thickness) {
  int baseline = 0;
  return cv::getTextSize(std::string(text), kFont, scale, thickness, &baseline).width;
}

void PutText(cv::Mat& mat, std::string_view text, int x, int y, double scale, Bgr colour,
             int thickness, Align align) {
  const std::string s(text);
  int left = x;
  if (align != Align::kLeft) {
    int baseline = 0;
    const int width = cv::getTextSize(s, kFont, scale, thickness, &baseline).width;
    left = align == Align::kCentre ? x - width / 2 : x - width;
  }
  cv::putText(mat, s, cv::Point(left, y), kFont, scale, ToScalar(colour), thickness, cv::LINE_AA);
}

}  // namespace hsc::ui::detail
