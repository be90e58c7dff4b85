#include "train/densification.h"

#include "splat/gaussian_model.h"

#include <gtest/gtest.h>

#include <cmath>

namespace eogs::train {
namespace {

// Three Gaussians: 0 small with a large gradient (cloned), 1 large with a large gradient
// (split), 2 with a gradient below the threshold (kept as is).
TrainState ThreeGaussians() {
  TrainState s;
  splat::GaussianModel& m = s.model;
  m.Resize(3, 3);
  const float log_small = std::log(0.001f), log_large = std::log(0.05f);
  for (int i = 0; i < 3; ++i) {
    for (int a = 0; a < 3; ++a) {
      m.means[3 * i + a] = 0.1f * i + 0.01f * a;
      m.log_scales[3 * i + a] = i == 1 ? log_large : log_small;
      m.features[3 * i + a] = 0.5f + i;
    }
    m.quats[4 * i] = 1;
    m.quats[4 * i + 1] = m.quats[4 * i + 2] = m.quats[4 * i + 3] = 0;
    m.opacity_logits[i] = static_cast<float>(i);
  }
  for (int g = 0; g < kNumGroups; ++g) {
    auto& p = GroupParams(m, static_cast<GaussianGroup>(g));
    s.gaussian_adam[g] = AdamState<float>(p.size());
    std::vector<float> ones(p.size(), 1.0f);
    s.gaussian_adam[g].Restore(ones, ones, 7);
  }
  return s;
}

TEST(Densification, ClonesSmallSplitsLargeAndKeepsTheRest) {
  TrainState s = ThreeGaussians();
  splat::ScreenGradientStats stats = ZeroScreenGradientStats(3);
  // Mean gradients 3e-6 (two visits), 4e-6, 1e-6: the first two reach 2e-6.
  stats.norm_sum = {6e-6, 4e-6, 1e-6};
  stats.count = {2, 1, 1};
  const DensifyCounts c = Densify({2e-6, 0.01}, &stats, &s);
  EXPECT_EQ(c.cloned, 1u);
  EXPECT_EQ(c.split, 1u);
  // 3 + 1 clone + 2 children − 1 split parent.
  const splat::GaussianModel& m = s.model;
  ASSERT_EQ(m.size(), 5u);
  m.CheckShapes();
  // Order: 0, 2 (kept), clone of 0, the two children of 1.
  EXPECT_FLOAT_EQ(m.opacity_logits[0], 0.0f);
  EXPECT_FLOAT_EQ(m.opacity_logits[1], 2.0f);
  EXPECT_FLOAT_EQ(m.opacity_logits[2], 0.0f);
  for (int a = 0; a < 3; ++a) EXPECT_FLOAT_EQ(m.means[6 + a], m.means[a]);  // exact clone
  for (int child = 3; child < 5; ++child) {
    EXPECT_FLOAT_EQ(m.opacity_logits[child], 1.0f);
    EXPECT_FLOAT_EQ(m.features[3 * child], 1.5f);
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(m.log_scales[3 * child + a], std::log(0.05 / 1.6), 1e-6);
      // Sampled from N(μ, σ = 0.05): within 6σ, and not at the parent's mean.
      EXPECT_LT(std::abs(m.means[3 * child + a] - (0.1f + 0.01f * a)), 0.3f);
    }
  }
  EXPECT_NE(m.means[9], m.means[12]);
  // Moments: the kept and cloned-from rows keep theirs, the new rows start at zero.
  const auto& first = s.gaussian_adam[kOpacity].first_moment();
  ASSERT_EQ(first.size(), 5u);
  EXPECT_FLOAT_EQ(first[0], 1.0f);
  EXPECT_FLOAT_EQ(first[1], 1.0f);
  for (int r = 2; r < 5; ++r) EXPECT_FLOAT_EQ(first[r], 0.0f);
  EXPECT_EQ(s.gaussian_adam[kMeans].second_moment().size(), 15u);
  // The statistics start again for the new model.
  ASSERT_EQ(stats.count.size(), 5u);
  for (int r = 0; r < 5; ++r) EXPECT_EQ(stats.count[r], 0);
}

TEST(Densification, NothingBelowTheThresholdOrWithoutVisits) {
  TrainState s = ThreeGaussians();
  splat::ScreenGradientStats stats = ZeroScreenGradientStats(3);
  stats.norm_sum = {1e-6, 5.0, 0.0};
  stats.count = {1, 0, 0};  // a sum without a visit cannot happen; it must not count
  const DensifyCounts c = Densify({2e-6, 0.01}, &stats, &s);
  EXPECT_EQ(c.cloned + c.split, 0u);
  EXPECT_EQ(s.model.size(), 3u);
}

TEST(Densification, CompactionFollowsPruning) {
  splat::ScreenGradientStats stats = ZeroScreenGradientStats(3);
  stats.norm_sum = {1, 2, 3};
  stats.count = {4, 5, 6};
  CompactScreenGradientStats({1, 0, 1}, &stats);
  EXPECT_EQ(stats.norm_sum, (std::vector<double>{1, 3}));
  EXPECT_EQ(stats.count, (std::vector<std::int32_t>{4, 6}));
}

}  // namespace
}  // namespace eogs::train
