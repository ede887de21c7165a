#include "hsc/tests/support/xwd_image.hpp"

#include <gtest/gtest.h>

#include <array>
#include <fstream>
#include <stdexcept>
#include <vector>

#include "hsc/tests/support/temp_dir.hpp"

namespace hsc::test {
namespace {

void PutBigEndian(std::vector<std::uint8_t>* out, std::uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8)
    out->push_back(static_cast<std::uint8_t>(v >> shift));
}

// A 2×2 dump laid out by hand as X11/XWDFile.h says: 25 header fields + a window name, two
// colour-map entries, then rows of 4-byte LSB-first pixels padded to 12 bytes a row.
std::vector<std::uint8_t> HandMadeDump() {
  const std::string name = "w";
  const std::uint32_t header_size = 25 * 4 + static_cast<std::uint32_t>(name.size()) + 1;
  // header_size, version 7, ZPixmap, depth 24, width, height, x offset, byte order LSB first,
  // bitmap unit, bit order, bitmap pad, bits per pixel, bytes per line (2 × 4 + 4 padding),
  // TrueColor, red, green and blue masks, bits per rgb, colour-map entries, colours, window
  // width, height, x, y, border width.
  const std::array<std::uint32_t, 25> fields = {
      header_size, 7,        2,        24,       2, 2,   0, 0, 32, 0, 32, 32, 12,
      4,           0xFF0000, 0x00FF00, 0x0000FF, 8, 256, 2, 2, 2,  0, 0,  0};
  std::vector<std::uint8_t> bytes;
  for (const std::uint32_t f : fields) PutBigEndian(&bytes, f);
  bytes.insert(bytes.end(), name.begin(), name.end());
  bytes.push_back(0);
  bytes.insert(bytes.end(), 2 * 12, 0xAA);  // colour map, unused for TrueColor
  // Pixels as 0x00RRGGBB, stored least significant byte first.
  const std::array<std::array<std::uint32_t, 2>, 2> rows = {
      {{0x00102030, 0x00FF0000}, {0x0000FF00, 0x000000FF}}};
  for (const auto& row : rows) {
    for (const std::uint32_t px : row) {
      for (int shift = 0; shift < 32; shift += 8)
        bytes.push_back(static_cast<std::uint8_t>(px >> shift));
    }
    bytes.insert(bytes.end(), 4, 0);  // row padding
  }
  return bytes;
}

void Write(const std::filesystem::path& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()),
             static_cast<std::streamsize>(bytes.size()));
}

TEST(XwdImage, ReadsEveryPixelOfAHandMadeDumpAsBgr) {
  const TempDir dir("xwd");
  Write(dir / "a.xwd", HandMadeDump());
  const XwdImage image = ReadXwd(dir / "a.xwd");
  ASSERT_EQ(image.width, 2);
  ASSERT_EQ(image.height, 2);
  const std::vector<std::uint8_t> expected = {0x30, 0x20, 0x10, 0, 0, 0xFF, 0, 0xFF, 0, 0xFF, 0, 0};
  EXPECT_EQ(image.bgr, expected);
  EXPECT_EQ(DistinctColours(image), 4);
}

TEST(XwdImage, RefusesATruncatedDump) {
  const TempDir dir("xwd");
  const std::vector<std::uint8_t> whole = HandMadeDump();
  const std::vector<std::uint8_t> truncated(whole.begin(), whole.end() - 5);
  Write(dir / "short.xwd", truncated);
  EXPECT_THROW(ReadXwd(dir / "short.xwd"), std::runtime_error);
}

}  // namespace
}  // namespace hsc::test
