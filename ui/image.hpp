#pragma once

// The picture every ui function draws into: an 8-bit BGR image with contiguous rows, owned by
// the caller and allocated once. Keeping our own type keeps OpenCV out of the public headers.

#include <cstddef>
#include <cstdint>
#include <vector>

namespace hsc::ui {

/// One pixel, in OpenCV's byte order.
struct Bgr {
  std::uint8_t b = 0;
  std::uint8_t g = 0;
  std::uint8_t r = 0;
  friend bool operator==(const Bgr&, const Bgr&) = default;
};

/// A pixel position (x to the right, y down, origin top left).
struct PixelPoint {
  int x = 0;
  int y = 0;
  friend bool operator==(const PixelPoint&, const PixelPoint&) = default;
};

/// An axis-aligned pixel rectangle [x, x + width) × [y, y + height).
struct PixelRect {
  int x = 0;
  int y = 0;
  int width = 0;
  int height = 0;
  bool Contains(PixelPoint p) const {
    return p.x >= x && p.x < x + width && p.y >= y && p.y < y + height;
  }
};

/// A width × height BGR image, 3 bytes a pixel, rows without padding.
class Image {
 public:
  Image() = default;
  /// @throws std::invalid_argument if a dimension is not in 1..16384.
  Image(int width_px, int height_px, Bgr fill = {});

  int width() const { return width_; }
  int height() const { return height_; }
  bool empty() const { return bgr_.empty(); }
  std::uint8_t* data() { return bgr_.data(); }
  const std::uint8_t* data() const { return bgr_.data(); }
  std::size_t stride_bytes() const { return static_cast<std::size_t>(width_) * 3; }

  /// The pixel at (x, y); aborts when outside the image.
  Bgr At(int x, int y) const;
  /// Sets every pixel. Real-time safe.
  void Fill(Bgr colour);

 private:
  int width_ = 0;
  int height_ = 0;
  std::vector<std::uint8_t> bgr_;
};

}  // namespace hsc::ui
