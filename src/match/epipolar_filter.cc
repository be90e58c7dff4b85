#include "match/epipolar_filter.h"

#include "camera/triangulation.h"
#include "util/error.h"

#include <algorithm>
#include <cmath>

namespace eogs::match {
namespace {

double Median(std::vector<double> values) {
  const std::size_t middle = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + middle, values.end());
  return values[middle];
}

}  // namespace

void EpipolarFilterOptions::Check() const {
  if (!(max_residual_px > 0)) {
    throw ConfigError("match: 'match.max_residual_px' must be > 0, got " +
                      std::to_string(max_residual_px));
  }
  if (min_matches < 1) {
    throw ConfigError("match: 'match.min_matches' must be >= 1, got " +
                      std::to_string(min_matches));
  }
}

std::vector<FeatureMatch> FilterMatchesWithRpc(const camera::RpcModel& rpc_a,
                                               const camera::RpcModel& rpc_b,
                                               const ViewFeatures& features_a,
                                               const ViewFeatures& features_b,
                                               const std::vector<FeatureMatch>& matches,
                                               const EpipolarFilterOptions& options,
                                               EpipolarFilterReport* report) {
  options.Check();
  EpipolarFilterReport local_report;
  local_report.num_candidates = static_cast<int>(matches.size());
  camera::TriangulationOptions triangulation;
  triangulation.start_height_m = rpc_a.coefficients().height_off;
  std::vector<Eigen::Vector4d> residuals(matches.size());
  std::vector<bool> converged(matches.size(), false);
  for (std::size_t m = 0; m < matches.size(); ++m) {
    const camera::TriangulatedPoint point =
        camera::TriangulateRpc({{&rpc_a, features_a.keypoints_px[matches[m].index_a]},
                                {&rpc_b, features_b.keypoints_px[matches[m].index_b]}},
                               triangulation);
    if (!point.converged) continue;
    converged[m] = true;
    residuals[m] << point.residuals_px[0], point.residuals_px[1];
  }
  std::vector<FeatureMatch> kept;
  std::vector<double> components[4];
  for (std::size_t m = 0; m < matches.size(); ++m) {
    if (!converged[m]) continue;
    for (int k = 0; k < 4; ++k) components[k].push_back(residuals[m][k]);
  }
  if (components[0].empty()) {
    if (report != nullptr) *report = local_report;
    return kept;
  }
  for (int k = 0; k < 4; ++k) local_report.median_residual_px[k] = Median(components[k]);
  double sum_squares = 0;
  for (std::size_t m = 0; m < matches.size(); ++m) {
    if (!converged[m]) continue;
    const double deviation = (residuals[m] - local_report.median_residual_px).norm();
    if (deviation > options.max_residual_px) continue;
    kept.push_back(matches[m]);
    sum_squares += deviation * deviation;
  }
  if (static_cast<int>(kept.size()) < options.min_matches) kept.clear();
  local_report.num_kept = static_cast<int>(kept.size());
  local_report.inlier_rms_px = kept.empty() ? 0.0 : std::sqrt(sum_squares / kept.size());
  if (report != nullptr) *report = local_report;
  return kept;
}

}  // namespace eogs::match
