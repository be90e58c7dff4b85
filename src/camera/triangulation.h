// Least-squares triangulation of one tie point seen in two or more views through their RPC
// cameras (camera/rpc_model.h): Gauss-Newton on (lon_deg, lat_deg, h_m) minimising the sum of
// squared reprojection errors in RPC pixels, with the RPCs' analytic Jacobians.
#pragma once

#include "camera/rpc_model.h"

#include <Eigen/Core>

#include <limits>
#include <vector>

namespace eogs::camera {

// One image observation of the tie point.
struct TiePointObservation {
  const RpcModel* rpc = nullptr;  // the view's camera; not owned, must outlive the call
  Eigen::Vector2d col_row = Eigen::Vector2d::Zero();  // RPC pixel coordinates (centre convention)
};

struct TriangulationOptions {
  // The start is the first observation localised at this height (metres, ellipsoidal); any value
  // within a few hundred metres of the truth converges.
  double start_height_m = 0.0;
  int max_iterations = 20;  // Gauss-Newton iterations; >= 1
  // Converged once the update moves every projection by less than this (pixels); > 0.
  double step_tolerance_px = 1e-8;

  // Throws ConfigError naming the field.
  void Check() const;
};

struct TriangulatedPoint {
  Eigen::Vector3d lon_lat_h =
      Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());  // deg, deg, m
  std::vector<Eigen::Vector2d> residuals_px;  // [num_observations] projected - observed (col, row)
  double rms_px = std::numeric_limits<double>::quiet_NaN();  // RMS of the residual norms
  double max_px = std::numeric_limits<double>::quiet_NaN();  // largest residual norm
  int iterations = 0;
  // False when the start could not be localised, the rays are (near) parallel (rank-deficient
  // Jacobian) or the iteration did not settle within max_iterations; the point is then unusable.
  bool converged = false;
};

// Triangulates one tie point. Throws ConfigError for bad options and InternalError for fewer
// than two observations or a null camera (caller bugs). A geometric failure is reported through
// TriangulatedPoint::converged, not thrown, so that a batch of tie points can skip bad ones.
TriangulatedPoint TriangulateRpc(const std::vector<TiePointObservation>& observations,
                                 const TriangulationOptions& options = {});

}  // namespace eogs::camera
