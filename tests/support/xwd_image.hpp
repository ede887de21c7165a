#pragma once

// An X window dump (xwd's format, X11/XWDFile.h) read into BGR bytes, independently of OpenCV:
// what the window tests capture of the real windows with `xwd -name TITLE`.

#include <cstdint>
#include <filesystem>
#include <vector>

namespace hsc::test {

struct XwdImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> bgr;  ///< Row-major, 3 bytes a pixel.
};

/// Reads a version-7 ZPixmap dump with 32 bits a pixel (what xwd writes for a 24-bit screen).
/// @throws std::runtime_error when the file is truncated or of another kind.
XwdImage ReadXwd(const std::filesystem::path& path);

/// The number of distinct colours in the image (a uniform, e.g. never drawn, window has 1).
int DistinctColours(const XwdImage& image);

}  // namespace hsc::test
