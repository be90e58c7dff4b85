// From a rendered altitude map of an affine camera back to 3D points in UTM (METHOD §7.1 step 2):
// pixel (col, row) with altitude a -> view coordinates (u, v, a), u, v the normalised pixel
// centres of camera/pixel_convention.h ((2i + 1)/W − 1; deliberately not the reference's
// linspace(−1, 1, W)) -> world x = A⁻¹((u, v, a) − b) in double -> UTM = x·s + c.
#pragma once

#include "camera/affine_camera.h"
#include "util/image.h"

#include <Eigen/Core>

#include <vector>

namespace eogs::dsm {

// The scene frame's de-normalisation (METHOD §1.2): UTM = x·scale_m + center_utm.
struct UtmFrame {
  double scale_m = 1;                                    // s
  Eigen::Vector3d center_utm = Eigen::Vector3d::Zero();  // c = (E0, N0, 0), metres
};

// One point per pixel of `altitude_m` ([1, H, W], metres, H × W = the camera's raster) rendered
// through `camera` (the nadir camera for the DSM; any affine camera works, giving the reference's
// per-view points), in row-major order (row·W + col) as (easting_m, northing_m, height_m).
// Non-finite altitudes give no point.
// Throws InputError when the map's size differs from the camera's raster, NumericError when A is
// singular.
std::vector<Eigen::Vector3d> NadirAltitudeToPoints(const util::ImageF& altitude_m,
                                                   const camera::AffineCamera& camera,
                                                   const UtmFrame& frame);

}  // namespace eogs::dsm
