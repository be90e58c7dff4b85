#include "train/initialization.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace eogs::train {
namespace {

TEST(MeanSquaredKnnDistance, MatchesBruteForce) {
  Rng rng(5);
  std::vector<float> pts;
  for (int i = 0; i < 3 * 500; ++i) pts.push_back(static_cast<float>(rng.Uniform(-1, 1)));
  // A far outlier and a tight pair stress the ring search.
  pts.insert(pts.end(), {5.0f, 5.0f, 5.0f, 0.1f, 0.1f, 0.1f, 0.1f, 0.1f, 0.1001f});
  const std::vector<double> fast = MeanSquaredKnnDistance(pts, 3);
  const std::size_t n = pts.size() / 3;
  for (std::size_t i = 0; i < n; ++i) {
    std::vector<double> d2;
    for (std::size_t j = 0; j < n; ++j) {
      if (j == i) continue;
      double s = 0;
      for (int a = 0; a < 3; ++a) {
        const double e = double(pts[3 * j + a]) - pts[3 * i + a];
        s += e * e;
      }
      d2.push_back(s);
    }
    std::partial_sort(d2.begin(), d2.begin() + 3, d2.end());
    EXPECT_NEAR(fast[i], (d2[0] + d2[1] + d2[2]) / 3, 1e-12) << i;
  }
}

TEST(InitializeGaussians, CountBoxAndParameters) {
  InitializationOptions o;
  Rng rng(1337);
  const Eigen::Vector3d lo(-0.5, -0.5, -0.1), hi(0.5, 0.5, 0.2);
  const double s = 20;
  const InitializationResult r = InitializeGaussians(lo, hi, s, o, &rng);
  EXPECT_EQ(r.num_drawn, static_cast<std::int64_t>(std::floor(0.13 * 8 * s * s * s)));
  // Kept share ≈ volume of the 1.1× box over the 8 of [−1, 1]³.
  const double expected = r.num_drawn * (1.1 * 1.1 * 1.1 * 1 * 1 * 0.3) / 8.0;
  EXPECT_NEAR(static_cast<double>(r.model.size()), expected, 5 * std::sqrt(expected));
  for (std::size_t i = 0; i < r.model.size(); ++i) {
    for (int a = 0; a < 3; ++a) {
      EXPECT_GT(r.model.means[3 * i + a], 1.1 * lo[a]);
      EXPECT_LT(r.model.means[3 * i + a], 1.1 * hi[a]);
    }
    EXPECT_EQ(r.model.log_scales[3 * i], r.model.log_scales[3 * i + 2]);  // isotropic
  }
  // Spacing ≈ (1/ρ)^(1/3) metres = 1.97 m, i.e. about 0.1 world units at s = 20.
  const double sigma_m = std::exp(r.model.log_scales[0]) * s;
  EXPECT_GT(sigma_m, 0.3);
  EXPECT_LT(sigma_m, 4.0);
  // Same seed, same model.
  Rng again(1337);
  EXPECT_EQ(InitializeGaussians(lo, hi, s, o, &again).model.means, r.model.means);
}

}  // namespace
}  // namespace eogs::train
