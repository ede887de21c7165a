#include "hsc/ui/image.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace hsc::ui {
namespace {

TEST(Image, HoldsThreeBytesAPixelInRowOrder) {
  Image image(4, 3, Bgr{1, 2, 3});
  EXPECT_EQ(image.width(), 4);
  EXPECT_EQ(image.height(), 3);
  EXPECT_EQ(image.stride_bytes(), 12u);
  image.data()[(2 * 4 + 1) * 3 + 2] = 200;  // red byte of (x=1, y=2)
  EXPECT_EQ(image.At(1, 2), (Bgr{1, 2, 200}));
  EXPECT_EQ(image.At(0, 0), (Bgr{1, 2, 3}));
}

TEST(Image, FillSetsEveryPixel) {
  Image image(5, 2);
  image.Fill(Bgr{9, 8, 7});
  for (int y = 0; y < 2; ++y) {
    for (int x = 0; x < 5; ++x) EXPECT_EQ(image.At(x, y), (Bgr{9, 8, 7}));
  }
}

TEST(Image, RejectsSizesOutsideTheRangeNamingThem) {
  try {
    Image image(0, 10);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("0x10"), std::string::npos) << e.what();
  }
  EXPECT_THROW(Image(10, 20000), std::invalid_argument);
}

TEST(ImageDeathTest, AtOutsideTheImageAborts) {
  const Image image(3, 3);
  EXPECT_DEATH((void)image.At(3, 0), "outside a 3x3 image");
}

}  // namespace
}  // namespace hsc::ui
