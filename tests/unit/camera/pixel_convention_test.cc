#include "camera/pixel_convention.h"

#include <gtest/gtest.h>

namespace eogs::camera {
namespace {

TEST(PixelConvention, CentresOfAFourPixelAxisByHand) {
  // W = 4: pixel edges at -1, -0.5, 0, 0.5, 1; centres in between.
  const double expected[4] = {-0.75, -0.25, 0.25, 0.75};
  for (int i = 0; i < 4; ++i) {
    EXPECT_DOUBLE_EQ(NormalizedPixelCenter(i, 4), expected[i]) << i;
    EXPECT_DOUBLE_EQ(NormalizedFromPixel(i, 4), expected[i]) << i;
    EXPECT_DOUBLE_EQ(PixelFromNormalized(expected[i], 4), i) << i;
  }
}

TEST(PixelConvention, ImageEdgesAreAtPlusMinusOne) {
  EXPECT_DOUBLE_EQ(NormalizedFromPixel(-0.5, 746), -1.0);
  EXPECT_DOUBLE_EQ(NormalizedFromPixel(745.5, 746), 1.0);
  EXPECT_DOUBLE_EQ(PixelFromNormalized(-1.0, 815), -0.5);
  EXPECT_DOUBLE_EQ(PixelFromNormalized(1.0, 815), 814.5);
  EXPECT_DOUBLE_EQ(PixelsPerNormalizedUnit(746), 373.0);
}

TEST(PixelConvention, RoundTripOnFractionalPixels) {
  for (const double pixel : {-3.25, 0.0, 0.1, 12.75, 999.0}) {
    EXPECT_NEAR(PixelFromNormalized(NormalizedFromPixel(pixel, 1000), 1000), pixel, 1e-12);
  }
}

TEST(PixelConvention, GdalPixelIsRpcPlusHalf) {
  EXPECT_DOUBLE_EQ(GdalFromRpcPixel(0.0), 0.5);   // centre of the first pixel in GDAL's space
  EXPECT_DOUBLE_EQ(RpcFromGdalPixel(0.0), -0.5);  // GDAL's image corner in RPC space
  EXPECT_DOUBLE_EQ(RpcFromGdalPixel(GdalFromRpcPixel(17.3)), 17.3);
}

}  // namespace
}  // namespace eogs::camera
