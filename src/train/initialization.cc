#include "train/initialization.h"

#include "util/check.h"
#include "util/error.h"
#include "util/parallel.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <unordered_map>

namespace eogs::train {

std::vector<double> MeanSquaredKnnDistance(const std::vector<float>& points, int k) {
  const std::size_t n = points.size() / 3;
  EOGS_CHECK(k >= 1 && n > static_cast<std::size_t>(k)) << "n=" << n << " k=" << k;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::max());
  Eigen::Vector3d hi = -lo;
  for (std::size_t i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], double(points[3 * i + a]));
      hi[a] = std::max(hi[a], double(points[3 * i + a]));
    }
  // Cells holding about 2 points on average.
  const Eigen::Vector3d extent = (hi - lo).cwiseMax(1e-9);
  const double cell = std::cbrt(extent.prod() * 2.0 / static_cast<double>(n));
  Eigen::Vector3i dims;
  for (int a = 0; a < 3; ++a)
    dims[a] = std::clamp(static_cast<int>(std::ceil(extent[a] / cell)), 1, 1 << 20);
  const auto cell_of = [&](std::size_t i) {
    Eigen::Vector3i c;
    for (int a = 0; a < 3; ++a)
      c[a] = std::clamp(static_cast<int>((points[3 * i + a] - lo[a]) / cell), 0, dims[a] - 1);
    return c;
  };
  const auto key = [&](const Eigen::Vector3i& c) {
    return (static_cast<std::int64_t>(c[2]) * dims[1] + c[1]) * dims[0] + c[0];
  };
  // Counting sort of the points by cell (a sparse map of cell -> [begin, end)).
  std::vector<std::int64_t> keys(n);
  for (std::size_t i = 0; i < n; ++i) keys[i] = key(cell_of(i));
  std::vector<std::uint32_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<std::uint32_t>(i);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return keys[a] != keys[b] ? keys[a] < keys[b] : a < b;
  });
  std::unordered_map<std::int64_t, std::pair<std::uint32_t, std::uint32_t>> ranges;
  for (std::size_t s = 0; s < n;) {
    std::size_t e = s;
    while (e < n && keys[order[e]] == keys[order[s]]) ++e;
    ranges[keys[order[s]]] = {static_cast<std::uint32_t>(s), static_cast<std::uint32_t>(e)};
    s = e;
  }
  std::vector<double> result(n);
  util::ParallelFor(n, 4096, [&](std::size_t begin, std::size_t end) {
    std::vector<double> best;
    for (std::size_t i = begin; i < end; ++i) {
      const Eigen::Vector3i c = cell_of(i);
      const double px = points[3 * i], py = points[3 * i + 1], pz = points[3 * i + 2];
      best.assign(k, std::numeric_limits<double>::infinity());  // sorted ascending
      for (int ring = 0;; ++ring) {
        // Points in cells at Chebyshev ring `ring` are at least (ring − 1)·cell away.
        const double ring_min = (ring - 1) * cell;
        if (ring > 0 && ring_min * ring_min > best[k - 1]) break;
        bool any_cell = false;
        for (int dz = -ring; dz <= ring; ++dz)
          for (int dy = -ring; dy <= ring; ++dy)
            for (int dx = -ring; dx <= ring; ++dx) {
              if (std::max({std::abs(dx), std::abs(dy), std::abs(dz)}) != ring) continue;
              const Eigen::Vector3i q = c + Eigen::Vector3i(dx, dy, dz);
              if ((q.array() < 0).any() || (q.array() >= dims.array()).any()) continue;
              any_cell = true;
              const auto it = ranges.find(key(q));
              if (it == ranges.end()) continue;
              for (std::uint32_t s = it->second.first; s < it->second.second; ++s) {
                const std::uint32_t j = order[s];
                if (j == i) continue;
                const double ex = points[3 * j] - px, ey = points[3 * j + 1] - py,
                             ez = points[3 * j + 2] - pz;
                const double d2 = ex * ex + ey * ey + ez * ez;
                if (d2 >= best[k - 1]) continue;
                int pos = k - 1;
                while (pos > 0 && best[pos - 1] > d2) {
                  best[pos] = best[pos - 1];
                  --pos;
                }
                best[pos] = d2;
              }
            }
        if (!any_cell) break;  // the ring left the grid on every side
      }
      double sum = 0;
      for (double d2 : best) sum += d2;
      result[i] = sum / k;
    }
  });
  return result;
}

InitializationResult InitializeGaussians(const Eigen::Vector3d& min_world,
                                         const Eigen::Vector3d& max_world,
                                         double scale_m,
                                         const InitializationOptions& options,
                                         Rng* rng) {
  InitializationResult result;
  const double count = std::floor(options.density_per_m3 * 8.0 * scale_m * scale_m * scale_m);
  result.num_drawn = static_cast<std::int64_t>(count);
  const Eigen::Vector3d lo = options.box_margin * min_world;
  const Eigen::Vector3d hi = options.box_margin * max_world;
  std::vector<float> kept;
  for (std::int64_t i = 0; i < result.num_drawn; ++i) {
    const double x = rng->Uniform(-1, 1), y = rng->Uniform(-1, 1), z = rng->Uniform(-1, 1);
    if (x > lo[0] && x < hi[0] && y > lo[1] && y < hi[1] && z > lo[2] && z < hi[2]) {
      kept.push_back(static_cast<float>(x));
      kept.push_back(static_cast<float>(y));
      kept.push_back(static_cast<float>(z));
    }
  }
  const std::size_t n = kept.size() / 3;
  if (n <= static_cast<std::size_t>(options.knn))
    throw InputError("train: only " + std::to_string(n) +
                     " initial Gaussians fall inside the scene box; raise "
                     "'train.target_density_per_m3' (scale_m=" +
                     std::to_string(scale_m) + ")");
  splat::GaussianModel& model = result.model;
  model.Resize(n, options.feature_dim);
  model.means = kept;
  const std::vector<double> d2 = MeanSquaredKnnDistance(kept, options.knn);
  const float logit = static_cast<float>(splat::Logit(options.opacity));
  const float feature = static_cast<float>(splat::ColourToFeature(options.colour));
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const float log_scale = static_cast<float>(0.5 * std::log(std::max(d2[i], 1e-7)));
    for (int a = 0; a < 3; ++a) model.log_scales[3 * i + a] = log_scale;
    model.quats[4 * i] = 1;
    model.quats[4 * i + 1] = model.quats[4 * i + 2] = model.quats[4 * i + 3] = 0;
    model.opacity_logits[i] = logit;
    for (int c = 0; c < options.feature_dim; ++c)
      model.features[i * options.feature_dim + c] = feature;
    mean += Eigen::Vector3d(kept[3 * i], kept[3 * i + 1], kept[3 * i + 2]);
  }
  mean /= static_cast<double>(n);
  double max_dist = 0;
  for (std::size_t i = 0; i < n; ++i)
    max_dist = std::max(
        max_dist, (Eigen::Vector3d(kept[3 * i], kept[3 * i + 1], kept[3 * i + 2]) - mean).norm());
  result.spatial_lr_scale = 2 * max_dist;
  return result;
}

}  // namespace eogs::train
