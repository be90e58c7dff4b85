// Sparse tie points between all view pairs of a scene: features per view (features.h), ratio +
// mutual descriptor matching per pair (pair_matcher.h), the RPC epipolar-consistency check
// (epipolar_filter.h), then multi-view tracks (tracks.h). Tie points feed the height-range
// estimate (height_range.h) and the coarse pointing correction (pointing_correction.h).
#pragma once

#include "camera/rpc_model.h"
#include "match/epipolar_filter.h"
#include "match/features.h"
#include "match/pair_matcher.h"
#include "match/tracks.h"
#include "util/image.h"
#include "util/progress.h"

#include <Eigen/Core>

#include <utility>
#include <vector>

namespace eogs::match {

struct TiePointOptions {
  FeatureOptions features;
  PairMatchOptions matching;
  EpipolarFilterOptions epipolar;
  // Pairs matched: each view with its `partners_per_view` most similar views (by the image
  // motion per metre of height, d(col, row)/dh of the RPC at its centre: similar viewing
  // directions match best), plus the shortest links that make the view graph connected.
  // 0 = every pair. 171 pairs for 19 views cost ~3x the 6-partner selection for ~1.5x the
  // verified matches (JAX_068).
  int partners_per_view = 6;

  // Throws ConfigError naming the field.
  void Check() const;
};

struct PairReport {
  int view_a = 0;
  int view_b = 0;
  int num_descriptor_matches = 0;  // after the ratio test and the mutual check
  int num_verified = 0;            // after the epipolar check (0: pair dropped)
  Eigen::Vector4d median_residual_px = Eigen::Vector4d::Zero();  // see EpipolarFilterReport
};

struct TiePoints {
  std::vector<ViewFeatures> features;  // [num_views]
  std::vector<PairReport> pairs;       // every selected pair (a < b), in order
  std::vector<PairMatches> verified;   // pairs with verified matches
  std::vector<Track> tracks;

  // (col, row) of one track observation, RPC pixels.
  const Eigen::Vector2d& Position(const TrackObservation& observation) const {
    return features[observation.view].keypoints_px[observation.feature];
  }
};

// One image and its RPC per view; the RPC must be defined for that raster (same pixel grid).
struct TiePointView {
  const util::ImageF* image = nullptr;    // not owned
  const camera::RpcModel* rpc = nullptr;  // not owned
};

// The pairs (a < b) MatchTiePoints matches, in increasing order; see partners_per_view.
std::vector<std::pair<int, int>> SelectPairs(const std::vector<const camera::RpcModel*>& rpcs,
                                             int partners_per_view);

// Matches the selected pairs of `views` (at least two). Throws ConfigError for bad options, and
// Error
// ("match: cancelled") when `progress` returns false.
TiePoints MatchTiePoints(const std::vector<TiePointView>& views,
                         const TiePointOptions& options = {},
                         const util::ProgressFn& progress = util::NoProgress());

}  // namespace eogs::match
