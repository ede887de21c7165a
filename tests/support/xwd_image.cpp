#include "hsc/tests/support/xwd_image.hpp"

#include <fstream>
#include <iterator>
#include <set>
#include <stdexcept>

namespace hsc::test {

// The header is big-endian 32-bit fields, then the colour map (12 bytes an entry), then the
// pixels.
XwdImage ReadXwd(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                        std::istreambuf_iterator<char>());
  auto field = [&](int i) {
    const std::size_t o = static_cast<std::size_t>(i) * 4;
    if (o + 4 > bytes.size()) throw std::runtime_error("xwd header truncated");
    return (std::uint32_t{bytes[o]} << 24) | (std::uint32_t{bytes[o + 1]} << 16) |
           (std::uint32_t{bytes[o + 2]} << 8) | std::uint32_t{bytes[o + 3]};
  };
  const std::uint32_t header_size = field(0);
  if (field(1) != 7 || field(2) != 2 || field(11) != 32) {
    throw std::runtime_error("xwd: expected version 7, ZPixmap, 32 bits per pixel");
  }
  XwdImage image;
  image.width = static_cast<int>(field(4));
  image.height = static_cast<int>(field(5));
  const bool lsb_first = field(7) == 0;
  const std::uint32_t bytes_per_line = field(12);
  const std::uint32_t masks[3] = {field(16), field(15), field(14)};  // blue, green, red
  const std::size_t pixels = header_size + static_cast<std::size_t>(field(19)) * 12;
  if (pixels + static_cast<std::size_t>(bytes_per_line) * image.height > bytes.size()) {
    throw std::runtime_error("xwd: pixel data truncated");
  }
  image.bgr.resize(static_cast<std::size_t>(image.width) * image.height * 3);
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      const std::uint8_t* p = bytes.data() + pixels + static_cast<std::size_t>(y) * bytes_per_line +
                              static_cast<std::size_t>(x) * 4;
      const std::uint32_t v = lsb_first
                                  ? (std::uint32_t{p[3]} << 24) | (std::uint32_t{p[2]} << 16) |
                                        (std::uint32_t{p[1]} << 8) | p[0]
                                  : (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) |
                                        (std::uint32_t{p[2]} << 8) | p[3];
      for (int c = 0; c < 3; ++c) {
        std::uint32_t mask = masks[c];
        int shift = 0;
        while (mask != 0 && (mask & 1u) == 0) {
          mask >>= 1;
          ++shift;
        }
        image.bgr[(static_cast<std::size_t>(y) * image.width + x) * 3 + c] =
            static_cast<std::uint8_t>((v & masks[c]) >> shift);
      }
    }
  }
  return image;
}

int DistinctColours(const XwdImage& image) {
  std::set<std::uint32_t> colours;
  for (std::size_t i = 0; i + 2 < image.bgr.size(); i += 3) {
    colours.insert((std::uint32_t{image.bgr[i]} << 16) | (std::uint32_t{image.bgr[i + 1]} << 8) |
                   image.bgr[i + 2]);
  }
  return static_cast<int>(colours.size());
}

}  // namespace hsc::test
