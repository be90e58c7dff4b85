#include "camera/affine_camera.h"

#include "camera/pixel_convention.h"

#include <gtest/gtest.h>

namespace eogs::camera {
namespace {

TEST(CropRaster, APointLandsOnTheSamePixelMinusTheWindowOrigin) {
  AffineCamera cam;
  cam.width = 823;
  cam.height = 829;
  cam.A << 0.9, 0.2, 0.004, -0.1, 1.1, -0.003, 0.0, 0.0, 226.5;
  cam.b << 0.02, -0.01, 0.0;
  const AffineCamera crop = CropRaster(cam, 101, 57, 400, 333);
  EXPECT_EQ(crop.width, 400);
  EXPECT_EQ(crop.height, 333);
  for (const Eigen::Vector3d& x : {Eigen::Vector3d(0.1, -0.2, 0.05),
                                   Eigen::Vector3d(-0.4, 0.3, -0.1),
                                   Eigen::Vector3d(0.0, 0.0, 0.0)}) {
    const Eigen::Vector3d full = cam.Project(x), part = crop.Project(x);
    EXPECT_NEAR(PixelFromNormalized(part[0], crop.width),
                PixelFromNormalized(full[0], cam.width) - 101,
                1e-9);
    EXPECT_NEAR(PixelFromNormalized(part[1], crop.height),
                PixelFromNormalized(full[1], cam.height) - 57,
                1e-9);
    EXPECT_DOUBLE_EQ(part[2], full[2]);  // altitude untouched
  }
  // The whole raster as its window is the camera itself.
  const AffineCamera same = CropRaster(cam, 0, 0, cam.width, cam.height);
  EXPECT_TRUE(same.A.isApprox(cam.A));
  EXPECT_TRUE(same.b.isApprox(cam.b, 1e-15) || (same.b - cam.b).norm() < 1e-15);
}

}  // namespace
}  // namespace eogs::camera
