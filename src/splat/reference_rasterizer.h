// Brute-force reference of the rasterizer (rasterizer.h states the rules): no tiles, no
// binning; every pixel visits every Gaussian in order of decreasing altitude, in double
// precision. The test oracle for RasterizeForward (and, through finite differences, for
// RasterizeBackward). Cost O(pixels × N): for small scenes only.
#pragma once

#include "camera/affine_camera.h"
#include "splat/gaussian_model.h"
#include "util/image.h"

#include <vector>

namespace eogs::splat {

struct ReferenceOutput {
  util::Image<double> features;    // [d, H, W]
  util::Image<double> altitude_m;  // [1, H, W]
  util::Image<double> opacity;     // [1, H, W]
};

// `background` [d] are the feature values of transparent pixels, `background_altitude_m` their
// altitude. Throws InternalError on inconsistent shapes.
ReferenceOutput ReferenceRasterize(const GaussianModel& model,
                                   const camera::AffineCamera& camera,
                                   const std::vector<double>& background,
                                   double background_altitude_m);

}  // namespace eogs::splat
