#include "fusion/range_image.h"

#include "camera/pixel_convention.h"
#include "util/error.h"
#include "util/parallel.h"

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace eogs::fusion {

Eigen::Vector3d UnprojectPixel(const camera::AffineCamera& camera, int col, int row, double a_m) {
  const Eigen::Vector3d uva(camera::NormalizedPixelCenter(col, camera.width),
                            camera::NormalizedPixelCenter(row, camera.height),
                            a_m);
  return camera.A.inverse() * (uva - camera.b);
}

RangeImage BuildRangeImage(const AltitudeView& view) {
  const util::ImageF& alt = view.altitude_m;
  const camera::AffineCamera& cam = view.camera;
  if (alt.channels() != 1 || alt.width() != cam.width || alt.height() != cam.height ||
      alt.empty()) {
    std::ostringstream msg;
    msg << "fusion: altitude map does not match its camera; expected [1, " << cam.height << ", "
        << cam.width << "] (altitude_m=[" << alt.channels() << ", " << alt.height() << ", "
        << alt.width() << "])";
    throw InputError(msg.str());
  }
  if (!(std::abs(cam.A.determinant()) > 0)) {
    throw InputError("fusion: singular affine camera; expected an invertible A (det(A)=0)");
  }
  const int w = alt.width(), h = alt.height();
  const Eigen::Matrix3d a_inv = cam.A.inverse();
  RangeImage out;
  out.view_dir_world = (a_inv * Eigen::Vector3d::UnitZ()).normalized();
  // For the standard image orientation (columns ≈ east, rows ≈ south) ∂col × ∂row of flat ground
  // points down, which the reference's weight n̂·(−d̂) assumes; a mirrored camera (columns ≈ west)
  // would give weight 0 everywhere, so its normals are flipped to keep that orientation.
  const double flat_normal_z = (a_inv.col(0).cross(a_inv.col(1))).z();
  const double orientation = flat_normal_z > 0 ? -1.0 : 1.0;

  // World points, zero outside the image (the reference's zero padding).
  std::vector<Eigen::Vector3d> points(static_cast<std::size_t>(w) * h);
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      const Eigen::Vector3d uva(camera::NormalizedPixelCenter(c, w),
                                camera::NormalizedPixelCenter(r, h),
                                alt.at(0, r, c));
      points[static_cast<std::size_t>(r) * w + c] = a_inv * (uva - cam.b);
    }
  }
  auto point = [&](int c, int r) -> Eigen::Vector3d {
    if (c < 0 || r < 0 || c >= w || r >= h) return Eigen::Vector3d::Zero();
    return points[static_cast<std::size_t>(r) * w + c];
  };
  // Edge-aware derivative along one axis: x_m2, x_m1, x_0, x_p1, x_p2 are the samples at offsets
  // -2..2.
  auto derivative = [](const Eigen::Vector3d& xm2,
                       const Eigen::Vector3d& xm1,
                       const Eigen::Vector3d& x0,
                       const Eigen::Vector3d& xp1,
                       const Eigen::Vector3d& xp2) -> Eigen::Vector3d {
    const double err_back = (xm2 + 2.0 * (xm1 - xm2) - x0).norm();
    const double err_fwd = (xp2 + 2.0 * (xp1 - xp2) - x0).norm();
    return err_back <= err_fwd ? Eigen::Vector3d((x0 - xm2) / 2.0)
                               : Eigen::Vector3d((xp2 - x0) / 2.0);
  };
  const float nan = std::numeric_limits<float>::quiet_NaN();
  out.normal_world = util::ImageF(3, h, w, nan);
  out.weight = util::ImageF(1, h, w, 0.0f);
  util::ParallelFor(static_cast<std::size_t>(h), 8, [&](std::size_t begin, std::size_t end) {
    for (int r = static_cast<int>(begin); r < static_cast<int>(end); ++r) {
      for (int c = 0; c < w; ++c) {
        const Eigen::Vector3d d_col = derivative(
            point(c - 2, r), point(c - 1, r), point(c, r), point(c + 1, r), point(c + 2, r));
        const Eigen::Vector3d d_row = derivative(
            point(c, r - 2), point(c, r - 1), point(c, r), point(c, r + 1), point(c, r + 2));
        const Eigen::Vector3d n = d_col.cross(d_row);
        const double len = n.norm();
        if (!(len > 0) || !std::isfinite(len)) continue;
        const Eigen::Vector3d n_hat = orientation * n / len;
        for (int k = 0; k < 3; ++k) out.normal_world.at(k, r, c) = static_cast<float>(n_hat[k]);
        out.weight.at(0, r, c) =
            static_cast<float>(std::clamp(n_hat.dot(-out.view_dir_world), 0.0, 1.0));
      }
    }
  });
  return out;
}

}  // namespace eogs::fusion
