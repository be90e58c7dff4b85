#include "train/densification.h"

#include "util/check.h"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>

namespace eogs::train {
namespace {

constexpr double kSplitScaleDivisor = 1.6;  // 3DGS: scale / (0.8·N) with N = 2 children

}  // namespace

splat::ScreenGradientStats ZeroScreenGradientStats(std::size_t num_gaussians) {
  splat::ScreenGradientStats stats;
  stats.norm_sum.assign(num_gaussians, 0.0);
  stats.count.assign(num_gaussians, 0);
  return stats;
}

void CompactScreenGradientStats(const std::vector<std::uint8_t>& keep,
                                splat::ScreenGradientStats* stats) {
  EOGS_CHECK_EQ(keep.size(), stats->norm_sum.size());
  std::size_t out = 0;
  for (std::size_t r = 0; r < keep.size(); ++r) {
    if (!keep[r]) continue;
    stats->norm_sum[out] = stats->norm_sum[r];
    stats->count[out] = stats->count[r];
    ++out;
  }
  stats->norm_sum.resize(out);
  stats->count.resize(out);
}

DensifyCounts Densify(const DensifyParams& params,
                      splat::ScreenGradientStats* stats,
                      TrainState* state) {
  splat::GaussianModel& m = state->model;
  const std::size_t n = m.size();
  EOGS_CHECK(stats->norm_sum.size() == n && stats->count.size() == n);
  std::vector<std::size_t> clones, splits;
  for (std::size_t i = 0; i < n; ++i) {
    if (stats->count[i] == 0) continue;
    const double mean_grad = stats->norm_sum[i] / stats->count[i];
    if (!(mean_grad >= params.grad_threshold)) continue;
    const float largest =
        std::max({m.log_scales[3 * i], m.log_scales[3 * i + 1], m.log_scales[3 * i + 2]});
    (std::exp(static_cast<double>(largest)) <= params.max_clone_scale ? clones : splits)
        .push_back(i);
  }
  DensifyCounts counts{clones.size(), splits.size()};
  if (!clones.empty() || !splits.empty()) {
    // New rows: the clones, then two children per split parent, copied from their source.
    std::vector<std::size_t> sources = clones;
    for (std::size_t parent : splits) sources.insert(sources.end(), 2, parent);
    for (int g = 0; g < kNumGroups; ++g) {
      const auto group = static_cast<GaussianGroup>(g);
      std::vector<float>& p = GroupParams(m, group);
      const std::size_t stride = p.size() / n;
      p.reserve(p.size() + sources.size() * stride);
      for (std::size_t src : sources)
        for (std::size_t k = 0; k < stride; ++k) p.push_back(p[src * stride + k]);
      AdamState<float>& adam = state->gaussian_adam[g];
      std::vector<float> first = adam.first_moment(), second = adam.second_moment();
      first.resize(p.size(), 0.0f);
      second.resize(p.size(), 0.0f);
      adam.Restore(std::move(first), std::move(second), adam.step());
    }
    const float log_divisor = static_cast<float>(std::log(kSplitScaleDivisor));
    for (std::size_t k = 0; k < 2 * splits.size(); ++k) {
      const std::size_t child = n + clones.size() + k, parent = splits[k / 2];
      const Eigen::Matrix3d rotation =
          splat::RotationFromQuat(Eigen::Vector4d(m.quats[4 * parent],
                                                  m.quats[4 * parent + 1],
                                                  m.quats[4 * parent + 2],
                                                  m.quats[4 * parent + 3]));
      Eigen::Vector3d z;
      for (int a = 0; a < 3; ++a)
        z[a] = state->rng.Normal() * std::exp(m.log_scales[3 * parent + a]);
      const Eigen::Vector3d offset = rotation * z;
      for (int a = 0; a < 3; ++a) {
        m.means[3 * child + a] += static_cast<float>(offset[a]);
        m.log_scales[3 * child + a] -= log_divisor;
      }
    }
    std::vector<std::uint8_t> keep(m.size(), 1);
    for (std::size_t parent : splits) keep[parent] = 0;
    for (int g = 0; g < kNumGroups; ++g) {
      std::vector<float>& p = GroupParams(m, static_cast<GaussianGroup>(g));
      const int stride = static_cast<int>(p.size() / keep.size());
      CompactRows(keep, stride, &p);
      state->gaussian_adam[g].Compact(keep, stride);
    }
  }
  *stats = ZeroScreenGradientStats(m.size());
  return counts;
}

}  // namespace eogs::train
