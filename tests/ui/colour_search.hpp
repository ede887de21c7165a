#pragma once

// Test-side image inspection: where pixels of an exact colour are. Independent of the drawing
// code: plain loops over the bytes.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "hsc/ui/image.hpp"

namespace hsc::ui::test {

struct ColourBlob {
  std::size_t count = 0;
  double centroid_x = 0.0;
  double centroid_y = 0.0;
  int min_x = std::numeric_limits<int>::max();
  int max_x = std::numeric_limits<int>::min();
  int min_y = std::numeric_limits<int>::max();
  int max_y = std::numeric_limits<int>::min();
  double box_centre_x() const { return 0.5 * (min_x + max_x); }
  double box_centre_y() const { return 0.5 * (min_y + max_y); }
};

/// Pixels exactly equal to `colour` inside [x0, x1) × [y0, y1) of a BGR buffer.
inline ColourBlob FindColour(const std::uint8_t* bgr, int width, int height, Bgr colour, int x0 = 0,
                             int y0 = 0, int x1 = -1, int y1 = -1) {
  if (x1 < 0) x1 = width;
  if (y1 < 0) y1 = height;
  ColourBlob blob;
  double sx = 0.0;
  double sy = 0.0;
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) {
      const std::uint8_t* p = bgr + (static_cast<std::size_t>(y) * width + x) * 3;
      if (p[0] == colour.b && p[1] == colour.g && p[2] == colour.r) {
        ++blob.count;
        sx += x;
        sy += y;
        blob.min_x = std::min(blob.min_x, x);
        blob.max_x = std::max(blob.max_x, x);
        blob.min_y = std::min(blob.min_y, y);
        blob.max_y = std::max(blob.max_y, y);
      }
    }
  }
  if (blob.count > 0) {
    blob.centroid_x = sx / static_cast<double>(blob.count);
    blob.centroid_y = sy / static_cast<double>(blob.count);
  }
  return blob;
}

inline ColourBlob FindColour(const Image& image, Bgr colour) {
  return FindColour(image.data(), image.width(), image.height(), colour);
}

/// Number of pixels at which two equally sized images differ.
inline std::size_t DifferingPixels(const Image& a, const Image& b) {
  std::size_t n = 0;
  for (int y = 0; y < a.height(); ++y) {
    for (int x = 0; x < a.width(); ++x) {
      if (!(a.At(x, y) == b.At(x, y))) ++n;
    }
  }
  return n;
}

}  // namespace hsc::ui::test
