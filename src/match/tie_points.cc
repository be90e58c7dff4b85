#include "match/tie_points.h"

#include "util/check.h"
#include "util/error.h"
#include "util/parallel.h"

#include <algorithm>
#include <atomic>
#include <mutex>
#include <numeric>
#include <set>

namespace eogs::match {

void TiePointOptions::Check() const {
  features.Check();
  matching.Check();
  epipolar.Check();
  if (partners_per_view < 0) {
    throw ConfigError("match: 'match.partners_per_view' must be >= 0, got " +
                      std::to_string(partners_per_view));
  }
}

std::vector<std::pair<int, int>> SelectPairs(const std::vector<const camera::RpcModel*>& rpcs,
                                             int partners_per_view) {
  const int num_views = static_cast<int>(rpcs.size());
  std::set<std::pair<int, int>> pairs;
  if (partners_per_view == 0 || partners_per_view >= num_views - 1) {
    for (int a = 0; a < num_views; ++a) {
      for (int b = a + 1; b < num_views; ++b) pairs.insert({a, b});
    }
    return {pairs.begin(), pairs.end()};
  }
  // Image motion per metre of height at each view's RPC centre, (col, row) pixels per metre.
  std::vector<Eigen::Vector2d> parallax(rpcs.size());
  for (int v = 0; v < num_views; ++v) {
    const camera::RpcCoefficients& rpc = rpcs[v]->coefficients();
    parallax[v] =
        rpcs[v]->ProjectJacobian(Eigen::Vector3d(rpc.long_off, rpc.lat_off, rpc.height_off)).col(2);
  }
  const auto distance = [&parallax](int a, int b) { return (parallax[a] - parallax[b]).norm(); };
  for (int a = 0; a < num_views; ++a) {
    std::vector<int> others;
    for (int b = 0; b < num_views; ++b) {
      if (b != a) others.push_back(b);
    }
    std::stable_sort(others.begin(), others.end(), [&](int x, int y) {
      return distance(a, x) < distance(a, y);
    });
    for (int k = 0; k < partners_per_view; ++k) {
      pairs.insert({std::min(a, others[k]), std::max(a, others[k])});
    }
  }
  // Connect the components (Kruskal over the remaining pairs, shortest first).
  std::vector<int> component(rpcs.size());
  std::iota(component.begin(), component.end(), 0);
  const auto root = [&component](int v) {
    while (component[v] != v) v = component[v] = component[component[v]];
    return v;
  };
  for (const auto& [a, b] : pairs) component[root(a)] = root(b);
  std::vector<std::pair<int, int>> candidates;
  for (int a = 0; a < num_views; ++a) {
    for (int b = a + 1; b < num_views; ++b) candidates.push_back({a, b});
  }
  std::stable_sort(candidates.begin(), candidates.end(), [&](const auto& x, const auto& y) {
    return distance(x.first, x.second) < distance(y.first, y.second);
  });
  for (const auto& [a, b] : candidates) {
    if (root(a) == root(b)) continue;
    component[root(a)] = root(b);
    pairs.insert({a, b});
  }
  return {pairs.begin(), pairs.end()};
}

TiePoints MatchTiePoints(const std::vector<TiePointView>& views,
                         const TiePointOptions& options,
                         const util::ProgressFn& progress) {
  options.Check();
  EOGS_CHECK_GE(views.size(), 2u) << "tie points need two views";
  const int num_views = static_cast<int>(views.size());
  TiePoints tie_points;
  tie_points.features.resize(views.size());
  // Detection is ~25 % of the work, matching the rest (measured on JAX_068).
  const util::ProgressFn detect_progress = util::SubProgress(progress, 0.0, 0.25);
  const util::ProgressFn match_progress = util::SubProgress(progress, 0.25, 1.0);
  std::atomic<int> done{0};
  std::atomic<bool> cancelled{false};
  std::mutex progress_mutex;  // the callback is not required to be thread-safe
  const auto report_progress =
      [&](const util::ProgressFn& sub, double fraction, const char* message) {
        std::lock_guard lock(progress_mutex);
        if (!sub(fraction, message)) cancelled = true;
      };
  util::ParallelFor(views.size(), 1, [&](std::size_t begin, std::size_t end) {
    for (std::size_t v = begin; v < end && !cancelled; ++v) {
      tie_points.features[v] = DetectFeatures(*views[v].image, options.features);
      report_progress(
          detect_progress, static_cast<double>(++done) / num_views, "detecting features");
    }
  });
  if (cancelled) throw Error("match: cancelled");

  std::vector<const camera::RpcModel*> rpcs;
  for (const TiePointView& view : views) rpcs.push_back(view.rpc);
  for (const auto& [a, b] : SelectPairs(rpcs, options.partners_per_view)) {
    tie_points.pairs.push_back({a, b});
  }
  std::vector<std::vector<FeatureMatch>> verified(tie_points.pairs.size());
  done = 0;
  util::ParallelFor(tie_points.pairs.size(), 1, [&](std::size_t begin, std::size_t end) {
    for (std::size_t p = begin; p < end && !cancelled; ++p) {
      PairReport& pair = tie_points.pairs[p];
      const ViewFeatures& features_a = tie_points.features[pair.view_a];
      const ViewFeatures& features_b = tie_points.features[pair.view_b];
      const std::vector<FeatureMatch> matches =
          MatchFeatures(features_a, features_b, options.matching);
      EpipolarFilterReport report;
      verified[p] = FilterMatchesWithRpc(*views[pair.view_a].rpc,
                                         *views[pair.view_b].rpc,
                                         features_a,
                                         features_b,
                                         matches,
                                         options.epipolar,
                                         &report);
      pair.num_descriptor_matches = static_cast<int>(matches.size());
      pair.num_verified = static_cast<int>(verified[p].size());
      pair.median_residual_px = report.median_residual_px;
      report_progress(match_progress,
                      static_cast<double>(++done) / static_cast<double>(tie_points.pairs.size()),
                      "matching view pairs");
    }
  });
  if (cancelled) throw Error("match: cancelled");

  std::vector<int> num_features;
  for (const ViewFeatures& features : tie_points.features) num_features.push_back(features.size());
  for (std::size_t p = 0; p < tie_points.pairs.size(); ++p) {
    if (verified[p].empty()) continue;
    tie_points.verified.push_back(
        {tie_points.pairs[p].view_a, tie_points.pairs[p].view_b, std::move(verified[p])});
  }
  tie_points.tracks = BuildTracks(num_features, tie_points.verified);
  return tie_points;
}

}  // namespace eogs::match
