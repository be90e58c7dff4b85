// Multi-view tracks from pairwise matches: union-find over (view, feature) nodes. A track that
// would hold two different features of one view is inconsistent and dropped.
#pragma once

#include "match/pair_matcher.h"

#include <vector>

namespace eogs::match {

struct PairMatches {
  int view_a = 0;
  int view_b = 0;
  std::vector<FeatureMatch> matches;  // indices into the views' features
};

struct TrackObservation {
  int view = 0;
  int feature = 0;  // index into that view's features
};

using Track = std::vector<TrackObservation>;  // [num_views_seen], sorted by view, >= 2 entries

// `num_features[v]` is the feature count of view v. Tracks come out in a deterministic order
// (by their smallest (view, feature) node).
std::vector<Track> BuildTracks(const std::vector<int>& num_features,
                               const std::vector<PairMatches>& pairs);

}  // namespace eogs::match
