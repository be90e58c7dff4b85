#include "camera/triangulation.h"

#include "util/check.h"
#include "util/error.h"

#include <Eigen/QR>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace eogs::camera {
namespace {

// Stacked residuals [2N] and Jacobian [2N, 3] at x.
void Linearise(const std::vector<TiePointObservation>& observations,
               const Eigen::Vector3d& x,
               Eigen::VectorXd* residuals,
               Eigen::MatrixXd* jacobian) {
  for (std::size_t i = 0; i < observations.size(); ++i) {
    Eigen::Matrix<double, 2, 3> j;
    const Eigen::Vector2d projected = observations[i].rpc->ProjectWithJacobian(x, &j);
    residuals->segment<2>(2 * static_cast<Eigen::Index>(i)) = projected - observations[i].col_row;
    jacobian->middleRows<2>(2 * static_cast<Eigen::Index>(i)) = j;
  }
}

}  // namespace

void TriangulationOptions::Check() const {
  if (!std::isfinite(start_height_m)) {
    std::ostringstream message;
    message << "camera: 'triangulation.start_height_m' must be finite, got " << start_height_m;
    throw ConfigError(message.str());
  }
  if (max_iterations < 1) {
    throw ConfigError("camera: 'triangulation.max_iterations' must be >= 1, got " +
                      std::to_string(max_iterations));
  }
  if (!(step_tolerance_px > 0.0)) {
    std::ostringstream message;
    message << "camera: 'triangulation.step_tolerance_px' must be > 0, got " << step_tolerance_px;
    throw ConfigError(message.str());
  }
}

TriangulatedPoint TriangulateRpc(const std::vector<TiePointObservation>& observations,
                                 const TriangulationOptions& options) {
  options.Check();
  EOGS_CHECK_GE(observations.size(), 2u) << "a tie point needs two observations";
  for (const TiePointObservation& observation : observations) {
    EOGS_CHECK(observation.rpc != nullptr) << "observation without a camera";
  }
  TriangulatedPoint point;
  Eigen::Vector3d x;
  try {
    x << observations[0].rpc->Localize(observations[0].col_row, options.start_height_m),
        options.start_height_m;
  } catch (const NumericError&) {
    return point;  // the first pixel is outside its RPC's domain: not converged
  }

  const Eigen::Index m = 2 * static_cast<Eigen::Index>(observations.size());
  Eigen::VectorXd residuals(m);
  Eigen::MatrixXd jacobian(m, 3);
  for (int iteration = 1; iteration <= options.max_iterations; ++iteration) {
    Linearise(observations, x, &residuals, &jacobian);
    if (!residuals.allFinite() || !jacobian.allFinite()) return point;
    // Columns differ by ~1e5 (px/deg vs px/m): scale them to unit norm before the QR.
    const Eigen::Vector3d column_norm = jacobian.colwise().norm().transpose();
    if (!(column_norm.minCoeff() > 0.0)) return point;
    const Eigen::MatrixXd scaled = jacobian * column_norm.cwiseInverse().asDiagonal();
    const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(scaled);
    if (qr.rank() < 3) return point;  // parallel rays
    const Eigen::Vector3d step = column_norm.cwiseInverse().cwiseProduct(qr.solve(-residuals));
    x += step;
    point.iterations = iteration;
    if ((jacobian * step).lpNorm<Eigen::Infinity>() < options.step_tolerance_px) {
      point.converged = true;
      break;
    }
  }
  if (!point.converged) return point;

  point.lon_lat_h = x;
  point.residuals_px.resize(observations.size());
  double sum_sq = 0.0;
  point.max_px = 0.0;
  for (std::size_t i = 0; i < observations.size(); ++i) {
    point.residuals_px[i] = observations[i].rpc->Project(x) - observations[i].col_row;
    const double norm = point.residuals_px[i].norm();
    sum_sq += norm * norm;
    point.max_px = std::max(point.max_px, norm);
  }
  point.rms_px = std::sqrt(sum_sq / static_cast<double>(observations.size()));
  return point;
}

}  // namespace eogs::camera
