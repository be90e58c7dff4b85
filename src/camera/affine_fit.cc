#include "camera/affine_fit.h"

#include "camera/local_frame.h"
#include "camera/pixel_convention.h"
#include "util/error.h"
#include "util/parallel.h"

#include <Eigen/QR>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

namespace eogs::camera {
namespace {

void CheckAtLeastTwo(const char* field, int value) {
  if (value < 2) {
    std::ostringstream message;
    message << "camera: 'affine_fit." << field << "' must be >= 2, got " << value;
    throw ConfigError(message.str());
  }
}

double Linspace(double first, double last, int count, double index) {
  return first + (last - first) * index / (count - 1);
}

// Samples of one grid: pixel (col, row), height and world coordinates.
struct GridSamples {
  Eigen::Matrix2Xd col_row;  // [2, N] RPC pixel coordinates
  Eigen::VectorXd h_m;       // [N]
  Eigen::Matrix3Xd x_world;  // [3, N]
};

// Localises a grid of num_cols x num_rows x num_heights samples. Grid index i maps to column
// Linspace(0, W-1, fit_cols, i + offset), so offset 0.5 with one sample fewer per axis gives the
// staggered check grid.
GridSamples LocaliseGrid(const RpcModel& rpc,
                         int width,
                         int height,
                         const SceneFrame& frame,
                         const UtmProjection& projection,
                         const AffineFitOptions& options,
                         double offset) {
  const int nc = options.num_cols - (offset > 0 ? 1 : 0);
  const int nr = options.num_rows - (offset > 0 ? 1 : 0);
  const int nh = options.num_heights - (offset > 0 ? 1 : 0);
  const std::size_t num_pillars = static_cast<std::size_t>(nc) * nr;
  const Eigen::Index n = static_cast<Eigen::Index>(num_pillars) * nh;
  GridSamples samples;
  samples.col_row.resize(2, n);
  samples.h_m.resize(n);
  Eigen::Matrix2Xd lon_lat(2, n);
  const Eigen::Vector2d start = rpc.Localize(Eigen::Vector2d(0.5 * (width - 1), 0.5 * (height - 1)),
                                             0.5 * (frame.min_height_m + frame.max_height_m));
  // One "pillar" = all heights of one (col, row); each height starts from the previous solution.
  util::ParallelFor(num_pillars, 64, [&](std::size_t begin, std::size_t end) {
    for (std::size_t pillar = begin; pillar < end; ++pillar) {
      const int ic = static_cast<int>(pillar % nc);
      const int ir = static_cast<int>(pillar / nc);
      const Eigen::Vector2d col_row(Linspace(0.0, width - 1.0, options.num_cols, ic + offset),
                                    Linspace(0.0, height - 1.0, options.num_rows, ir + offset));
      Eigen::Vector2d guess = start;
      for (int ih = 0; ih < nh; ++ih) {
        const double h_m =
            Linspace(frame.min_height_m, frame.max_height_m, options.num_heights, ih + offset);
        const Eigen::Index k = static_cast<Eigen::Index>(pillar) * nh + ih;
        guess = rpc.Localize(col_row, h_m, guess);
        lon_lat.col(k) = guess;
        samples.col_row.col(k) = col_row;
        samples.h_m(k) = h_m;
      }
    }
  });
  projection.UtmFromLonLatInPlace(&lon_lat);
  samples.x_world.resize(3, n);
  for (Eigen::Index k = 0; k < n; ++k) {
    samples.x_world.col(k) = frame.WorldFromUtm({lon_lat(0, k), lon_lat(1, k), samples.h_m(k)});
  }
  return samples;
}

// Targets (u, v, a) of the samples: normalised pixel centres and height in metres.
Eigen::Matrix3Xd Targets(const GridSamples& samples, int width, int height) {
  Eigen::Matrix3Xd targets(3, samples.col_row.cols());
  for (Eigen::Index k = 0; k < targets.cols(); ++k) {
    targets(0, k) = NormalizedFromPixel(samples.col_row(0, k), width);
    targets(1, k) = NormalizedFromPixel(samples.col_row(1, k), height);
    targets(2, k) = samples.h_m(k);
  }
  return targets;
}

// RMS and max of the image-plane error in pixels.
std::pair<double, double> PixelResiduals(const AffineCamera& camera,
                                         const GridSamples& samples,
                                         const Eigen::Matrix3Xd& targets) {
  double sum_sq = 0.0, max_px = 0.0;
  const Eigen::Vector2d px_per_unit(PixelsPerNormalizedUnit(camera.width),
                                    PixelsPerNormalizedUnit(camera.height));
  for (Eigen::Index k = 0; k < targets.cols(); ++k) {
    const Eigen::Vector3d predicted = camera.Project(samples.x_world.col(k));
    const double error_px =
        (predicted.head<2>() - targets.col(k).head<2>()).cwiseProduct(px_per_unit).norm();
    sum_sq += error_px * error_px;
    max_px = std::max(max_px, error_px);
  }
  return {std::sqrt(sum_sq / static_cast<double>(targets.cols())), max_px};
}

}  // namespace

void AffineFitOptions::Check() const {
  CheckAtLeastTwo("num_cols", num_cols);
  CheckAtLeastTwo("num_rows", num_rows);
  CheckAtLeastTwo("num_heights", num_heights);
}

AffineFit FitAffineCamera(const RpcModel& rpc,
                          int width,
                          int height,
                          const SceneFrame& frame,
                          const AffineFitOptions& options) {
  options.Check();
  if (width <= 0 || height <= 0) {
    std::ostringstream message;
    message << "camera: affine fit needs a positive raster size (width=" << width
            << ", height=" << height << ")";
    throw ConfigError(message.str());
  }
  const UtmProjection projection(frame.zone);
  const GridSamples samples = LocaliseGrid(rpc, width, height, frame, projection, options, 0.0);
  const Eigen::Matrix3Xd targets = Targets(samples, width, height);

  // Ordinary least squares with intercept: centre inputs and targets, scale input columns to unit
  // spread (the height axis spans ~0.1 of the others), then Householder QR.
  const Eigen::Vector3d x_mean = samples.x_world.rowwise().mean();
  const Eigen::Vector3d y_mean = targets.rowwise().mean();
  const Eigen::MatrixXd x_centred = (samples.x_world.colwise() - x_mean).transpose();  // [N, 3]
  const Eigen::MatrixXd y_centred = (targets.colwise() - y_mean).transpose();          // [N, 3]
  // RMS distance from the mean per axis.
  const Eigen::Vector3d x_spread =
      (x_centred.colwise().squaredNorm().transpose() / static_cast<double>(x_centred.rows()))
          .cwiseSqrt();
  if (!(x_spread.minCoeff() > 0.0)) {
    throw NumericError("camera: affine fit is singular; the sample grid spans no volume");
  }
  const Eigen::MatrixXd design = x_centred * x_spread.cwiseInverse().asDiagonal();
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(design);
  const Eigen::Matrix3d coefficients = qr.solve(y_centred);  // [3 inputs, 3 outputs]

  AffineFit fit;
  fit.camera.width = width;
  fit.camera.height = height;
  fit.camera.A = coefficients.transpose() * x_spread.cwiseInverse().asDiagonal();
  fit.camera.b = y_mean - fit.camera.A * x_mean;
  if (!fit.camera.A.allFinite() || !fit.camera.b.allFinite()) {
    throw NumericError("camera: affine fit produced non-finite coefficients");
  }

  AffineFitReport& report = fit.report;
  report.num_samples = static_cast<int>(targets.cols());
  std::tie(report.rms_px, report.max_px) = PixelResiduals(fit.camera, samples, targets);
  for (Eigen::Index k = 0; k < targets.cols(); ++k) {
    report.max_altitude_error_m =
        std::max(report.max_altitude_error_m,
                 std::abs(fit.camera.Project(samples.x_world.col(k))(2) - targets(2, k)));
  }
  if (options.check_grid) {
    const GridSamples check = LocaliseGrid(rpc, width, height, frame, projection, options, 0.5);
    const Eigen::Matrix3Xd check_targets = Targets(check, width, height);
    report.num_check_samples = static_cast<int>(check_targets.cols());
    std::tie(report.check_rms_px, report.check_max_px) =
        PixelResiduals(fit.camera, check, check_targets);
  }
  return fit;
}

}  // namespace eogs::camera
