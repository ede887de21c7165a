#include "hsc/ui/image.hpp"

#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace hsc::ui {

namespace {
constexpr int kMaxSidePx = 16384;
}

Image::Image(int width_px, int height_px, Bgr fill) {
  if (width_px < 1 || width_px > kMaxSidePx || height_px < 1 || height_px > kMaxSidePx) {
    throw std::invalid_argument("image size " + std::to_string(width_px) + "x" +
                                std::to_string(height_px) + " px: expected each side in 1.." +
                                std::to_string(kMaxSidePx));
  }
  width_ = width_px;
  height_ = height_px;
  bgr_.resize(static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_) * 3);
  Fill(fill);
}

Bgr Image::At(int x, int y) const {
  if (x < 0 || x >= width_ || y < 0 || y >= height_) {
    std::fprintf(stderr, "Image::At(%d, %d) outside a %dx%d image\n", x, y, width_, height_);
    std::abort();
  }
  const std::size_t i = (static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) +
                         static_cast<std::size_t>(x)) *
                        3;
  return Bgr{bgr_[i], bgr_[i + 1], bgr_[i + 2]};
}

void Image::Fill(Bgr colour) {
  for (std::size_t i = 0; i + 2 < bgr_.size(); i += 3) {
    bgr_[i] = colour.b;
    bgr_[i + 1] = colour.g;
    bgr_[i + 2] = colour.r;
  }
}

}  // namespace hsc::ui
