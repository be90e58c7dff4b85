// Descriptor matching between two views: nearest neighbours with Lowe's ratio test and a mutual
// (cross) check. Geometry is not looked at here (see epipolar_filter.h).
#pragma once

#include "match/features.h"

#include <vector>

namespace eogs::match {

struct PairMatchOptions {
  double ratio =
      0.8;  // Lowe's ratio: best / second-best distance must be below it; (0, 1], 1 = no test
  bool mutual = true;  // keep a match only when it is also the best match in the other direction
  // Approximate (FLANN kd-tree, SIFT only) instead of exact nearest neighbours: exact L2 search
  // over 4000 x 4000 SIFT descriptors costs ~0.3 s a pair on 2 cores, FLANN ~0.05 s.
  bool approximate = true;

  // Throws ConfigError naming the field.
  void Check() const;
};

struct FeatureMatch {
  int index_a = 0;  // into the first view's ViewFeatures
  int index_b = 0;  // into the second view's ViewFeatures
  float distance = 0;
};

// Matches `a` to `b`; both must have the same feature type (InternalError otherwise).
std::vector<FeatureMatch> MatchFeatures(const ViewFeatures& a,
                                        const ViewFeatures& b,
                                        const PairMatchOptions& options = {});

}  // namespace eogs::match
