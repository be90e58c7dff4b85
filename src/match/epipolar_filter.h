// Geometric check of descriptor matches through the two views' RPC cameras: each match is
// triangulated by least squares (camera/triangulation.h) and kept when its reprojection residual
// is consistent with the pair's other matches.
//
// Raw vendor RPCs carry a pointing error of up to tens of pixels (JAX_068 view 016: 36.5 px),
// which shows up as the SAME residual vector for every correct match of the pair. The check
// therefore compares each match's residual with the pair's median residual instead of with zero:
// a correct match lies within `max_residual_px` of the median, a wrong one (off the epipolar
// curve) does not. No height range is needed: triangulation starts from the RPC's HEIGHT_OFF.
#pragma once

#include "camera/rpc_model.h"
#include "match/pair_matcher.h"

#include <Eigen/Core>

#include <vector>

namespace eogs::match {

struct EpipolarFilterOptions {
  double max_residual_px = 1.5;  // |residual - median residual| limit, both views stacked; > 0
  int min_matches = 12;          // fewer surviving matches: the pair is dropped; >= 1

  // Throws ConfigError naming the field.
  void Check() const;
};

struct EpipolarFilterReport {
  int num_candidates = 0;  // matches given
  int num_kept = 0;
  // Median residual (projected - observed, RPC pixels) of view a then view b: the pair's
  // relative pointing error seen through two-view triangulation.
  Eigen::Vector4d median_residual_px = Eigen::Vector4d::Zero();
  double inlier_rms_px = 0;  // RMS of |residual - median| over kept matches
};

// Returns the matches that pass (in their input order); empty when fewer than min_matches pass.
std::vector<FeatureMatch> FilterMatchesWithRpc(const camera::RpcModel& rpc_a,
                                               const camera::RpcModel& rpc_b,
                                               const ViewFeatures& features_a,
                                               const ViewFeatures& features_b,
                                               const std::vector<FeatureMatch>& matches,
                                               const EpipolarFilterOptions& options = {},
                                               EpipolarFilterReport* report = nullptr);

}  // namespace eogs::match
