#include "dsm/nadir_points.h"

#include "camera/pixel_convention.h"
#include "util/error.h"

#include <Eigen/LU>

#include <cmath>
#include <string>

namespace eogs::dsm {

std::vector<Eigen::Vector3d> NadirAltitudeToPoints(const util::ImageF& altitude_m,
                                                   const camera::AffineCamera& camera,
                                                   const UtmFrame& frame) {
  if (altitude_m.channels() != 1 || altitude_m.width() != camera.width ||
      altitude_m.height() != camera.height) {
    throw InputError("dsm: altitude map is " + std::to_string(altitude_m.channels()) + "x" +
                     std::to_string(altitude_m.height()) + "x" +
                     std::to_string(altitude_m.width()) + "; expected 1 band of the camera's " +
                     std::to_string(camera.height) + "x" + std::to_string(camera.width) +
                     " raster (altitude_m)");
  }
  Eigen::Matrix3d a_inverse;
  bool invertible = false;
  camera.A.computeInverseWithCheck(a_inverse, invertible);
  if (!invertible) {
    throw NumericError("dsm: the camera's affine matrix is singular; cannot unproject (A)");
  }
  std::vector<Eigen::Vector3d> points;
  points.reserve(altitude_m.plane_size());
  for (int row = 0; row < camera.height; ++row) {
    const double v = camera::NormalizedPixelCenter(row, camera.height);
    for (int col = 0; col < camera.width; ++col) {
      const double a = altitude_m.at(0, row, col);
      if (!std::isfinite(a)) continue;
      const Eigen::Vector3d uva(camera::NormalizedPixelCenter(col, camera.width), v, a);
      const Eigen::Vector3d x_world = a_inverse * (uva - camera.b);
      points.push_back(x_world * frame.scale_m + frame.center_utm);
    }
  }
  return points;
}

}  // namespace eogs::dsm
