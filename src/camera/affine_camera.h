// Affine camera of METHOD §1.3: world point x (normalised UTM scene frame, camera/scene_frame.h)
// -> view coordinates (u, v, a) = A·x + b, with u, v in [-1, 1] the normalised column and row
// (pixel-centre convention in camera/pixel_convention.h) and a the ellipsoidal height in metres.
// Column-vector convention (not the transposed 4x4 of the reference code).
#pragma once

#include <Eigen/Core>

namespace eogs::camera {

struct AffineCamera {
  Eigen::Matrix3d A = Eigen::Matrix3d::Identity();  // rows: u, v, a (altitude, metres)
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  int width = 0;  // raster the camera images, pixels
  int height = 0;

  // (u, v, a) of a world point.
  Eigen::Vector3d Project(const Eigen::Vector3d& x_world) const { return A * x_world + b; }
};

// The camera of the window [x0, x0 + width) × [y0, y0 + height) of `camera`'s raster: pixel (j, k)
// of the result images what pixel (x0 + j, y0 + k) of `camera` images, at the same pixel size.
// From u_window = ((u + 1)·W − 2·x0)/width − 1 (pixel-centre convention, pixel_convention.h).
inline AffineCamera CropRaster(const AffineCamera& camera, int x0, int y0, int width, int height) {
  AffineCamera crop = camera;
  const double su = static_cast<double>(camera.width) / width;
  const double sv = static_cast<double>(camera.height) / height;
  crop.A.row(0) *= su;
  crop.A.row(1) *= sv;
  crop.b[0] = camera.b[0] * su + (camera.width - 2.0 * x0) / width - 1.0;
  crop.b[1] = camera.b[1] * sv + (camera.height - 2.0 * y0) / height - 1.0;
  crop.width = width;
  crop.height = height;
  return crop;
}

}  // namespace eogs::camera
