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

}  // namespace eogs::camera
