#include "splat/reference_rasterizer.h"

#include "camera/pixel_convention.h"
#include "splat/rasterizer.h"
#include "util/check.h"
#include "util/parallel.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

namespace eogs::splat {
namespace {

struct RefGaussian {
  Eigen::Vector2d mean_px;
  Eigen::Matrix2d conic;
  double opacity = 0.0, altitude_m = 0.0;
  std::vector<double> colour;
  bool valid = false;
};

}  // namespace

ReferenceOutput ReferenceRasterize(const GaussianModel& model,
                                   const camera::AffineCamera& camera,
                                   const std::vector<double>& background,
                                   double background_altitude_m) {
  model.CheckShapes();
  const int d = model.feature_dim, w = camera.width, h = camera.height;
  EOGS_CHECK_EQ(static_cast<int>(background.size()), d);
  const std::size_t n = model.size();
  Eigen::Matrix<double, 2, 3> jacobian;
  jacobian.row(0) = camera.A.row(0) * camera::PixelsPerNormalizedUnit(w);
  jacobian.row(1) = camera.A.row(1) * camera::PixelsPerNormalizedUnit(h);
  std::vector<RefGaussian> gaussians(n);
  for (std::size_t g = 0; g < n; ++g) {
    RefGaussian& r = gaussians[g];
    const Eigen::Vector3d mean(model.means[3 * g], model.means[3 * g + 1], model.means[3 * g + 2]);
    const Eigen::Vector3d uva = camera.A * mean + camera.b;
    const Eigen::Vector3d log_scale(
        model.log_scales[3 * g], model.log_scales[3 * g + 1], model.log_scales[3 * g + 2]);
    const Eigen::Vector4d quat(
        model.quats[4 * g], model.quats[4 * g + 1], model.quats[4 * g + 2], model.quats[4 * g + 3]);
    Eigen::Matrix2d cov2 =
        jacobian * CovarianceFromScaleQuat(log_scale, quat) * jacobian.transpose();
    cov2 += kDilationPx2 * Eigen::Matrix2d::Identity();
    if (!uva.allFinite() || !(cov2.determinant() > 0.0)) continue;
    r.conic = cov2.inverse();
    r.mean_px = Eigen::Vector2d(camera::PixelFromNormalized(uva[0], w),
                                camera::PixelFromNormalized(uva[1], h));
    r.opacity = Sigmoid(model.opacity_logits[g]);
    r.altitude_m = uva[2];
    for (int c = 0; c < d; ++c) r.colour.push_back(FeatureToColour(model.features[g * d + c]));
    r.valid = true;
  }
  std::vector<std::size_t> order;
  for (std::size_t g = 0; g < n; ++g) {
    if (gaussians[g].valid) order.push_back(g);
  }
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return gaussians[a].altitude_m > gaussians[b].altitude_m;
  });

  ReferenceOutput out{
      util::Image<double>(d, h, w), util::Image<double>(1, h, w), util::Image<double>(1, h, w)};
  util::ParallelFor(h, 1, [&](std::size_t y_begin, std::size_t y_end) {
    std::vector<double> acc(d + 1);
    for (int y = static_cast<int>(y_begin); y < static_cast<int>(y_end); ++y) {
      for (int x = 0; x < w; ++x) {
        double t = 1.0;
        std::fill(acc.begin(), acc.end(), 0.0);
        for (std::size_t g : order) {
          const RefGaussian& r = gaussians[g];
          const Eigen::Vector2d delta = Eigen::Vector2d(x, y) - r.mean_px;
          const double q = delta.dot(r.conic * delta);
          if (q > kMaxMahalanobisSq) continue;
          const double alpha = std::min(kMaxAlpha, r.opacity * std::exp(-0.5 * q));
          if (alpha < kMinAlpha) continue;
          const double next_t = t * (1.0 - alpha);
          if (next_t < kMinTransmittance) break;
          for (int c = 0; c < d; ++c) acc[c] += r.colour[c] * alpha * t;
          acc[d] += r.altitude_m * alpha * t;
          t = next_t;
        }
        for (int c = 0; c < d; ++c) out.features.at(c, y, x) = acc[c] + t * background[c];
        out.altitude_m.at(0, y, x) = acc[d] + t * background_altitude_m;
        out.opacity.at(0, y, x) = 1.0 - t;
      }
    }
  });
  return out;
}

}  // namespace eogs::splat
