// Coarse pointing correction (issue 6, item 0): one image-space translation per view, estimated
// from the multi-view tie points, so that view v's corrected camera projects a ground point X to
//   (col, row)_corrected = RPC_v(X) + shift_v.
// Robust least squares over all views: Gauss-Newton on the shifts of all views jointly, each
// iteration (1) triangulating every track through the corrected cameras, then (2) solving the
// linearised problem in the shifts with the track points eliminated (Schur complement, 2V x 2V).
// Observations further than the inlier limit from their corrected projection are rejected as
// outliers; the limit starts open and closes as the residuals shrink.
//
// Gauge: a common 3D translation ΔX of the scene moves every view by J_v·ΔX (J_v the RPC Jacobian
// at the scene centre) and leaves all residuals unchanged. It is fixed by the minimum-norm
// choice: after each update the shifts are replaced by shift_v + J_v·ΔX with ΔX minimising
// Σ_v |shift_v + J_v·ΔX|², i.e. the corrections contain no common scene translation (on average
// they leave the scene where the RPCs put it; for near-nadir views this is "mean shift = 0").
#pragma once

#include "camera/rpc_model.h"
#include "match/tie_points.h"

#include <Eigen/Core>

#include <vector>

namespace eogs::match {

struct TrackTriangulationOptions {
  double inlier_px = 1.5;  // an observation further than this from its projection is an outlier
  int min_views = 2;       // tracks with fewer inlier observations are not used; >= 2

  // Throws ConfigError naming the field.
  void Check() const;
};

struct TriangulatedTracks {
  // Per track of TiePoints::tracks; NaN position for a track that failed or has < min_views
  // inlier observations.
  std::vector<Eigen::Vector3d> lon_lat_h;  // [num_tracks] (deg, deg, m ellipsoidal)
  std::vector<double> rms_px;              // [num_tracks] over inlier observations
  std::vector<std::vector<bool>> inlier;   // [num_tracks][track size]
  int num_valid = 0;                       // tracks with a position

  bool valid(std::size_t track) const { return lon_lat_h[track].allFinite(); }
};

// Triangulates every track through the RPCs shifted by `shifts_px` (one (col, row) per view; empty
// = no shift). Observations whose residual exceeds `inlier_px` are dropped and the point
// re-triangulated (once). A point whose height lies outside the height domain of an RPC that
// observes it (|h - HEIGHT_OFF| > HEIGHT_SCALE) is rejected: a wrong match slid along the
// epipolar curve keeps a small residual but triangulates to a wrong height, and vendor RPCs
// (JAX_068: -21 ± 501 m) as well as `eogs synth`'s (fitted over the scene heights ± 5 m) are only
// valid inside that domain. On the synthetic 128 m scene (seed 3, exact RPCs) this removed the
// tie points at -85 m that put the estimated range at -93.5 .. 14.2 m (truth -26.2 .. 14.8 m).
TriangulatedTracks TriangulateTracks(const std::vector<const camera::RpcModel*>& rpcs,
                                     const TiePoints& tie_points,
                                     const std::vector<Eigen::Vector2d>& shifts_px,
                                     const TrackTriangulationOptions& options = {});

struct PointingCorrectionOptions {
  TrackTriangulationOptions triangulation;
  int max_iterations = 20;     // Gauss-Newton iterations; >= 1
  double tolerance_px = 1e-3;  // stop once no shift moves more than this; > 0
  int min_observations = 10;   // a view with fewer inlier tie points keeps shift 0 and is
                               // reported as not estimated; >= 1

  // Throws ConfigError naming the field.
  void Check() const;
};

struct ViewPointingCorrection {
  Eigen::Vector2d shift_px = Eigen::Vector2d::Zero();  // (col, row) added to RPC projections
  double residual_rms_px = 0;  // RMS of the view's inlier residuals after the correction
  int num_tie_points = 0;      // inlier observations of the view
  bool estimated = false;      // false: too few tie points, shift left at 0
};

struct PointingCorrectionReport {
  std::vector<ViewPointingCorrection> views;  // [num_views]
  int iterations = 0;
  bool converged = false;
  double rms_before_px = 0;  // RMS residual over all inlier observations, no correction
  double rms_after_px = 0;
  TriangulatedTracks tracks;  // the final triangulation, through the corrected cameras
};

// `rpcs[v]` is view v's camera, in the order of tie_points.features. Throws ConfigError for bad
// options.
PointingCorrectionReport EstimatePointingCorrection(
    const std::vector<const camera::RpcModel*>& rpcs,
    const TiePoints& tie_points,
    const PointingCorrectionOptions& options = {});

}  // namespace eogs::match
