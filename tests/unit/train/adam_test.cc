#include "train/adam.h"

#include <gtest/gtest.h>

#include <cmath>

namespace eogs::train {
namespace {

TEST(AdamState, TwoStepsMatchHandComputation) {
  AdamHyper hyper;
  hyper.lr = 0.01;
  hyper.eps = 1e-8;
  AdamState<double> adam(2);
  std::vector<double> p = {1.0, -2.0};
  adam.Step(hyper, {0.5, -1.0}, &p);
  // Step 1: m = 0.1 g, v = 0.001 g², m̂ = g, v̂ = g² → p −= lr·g/(|g| + eps) = lr·sign(g).
  EXPECT_NEAR(p[0], 1.0 - 0.01 * 0.5 / (0.5 + 1e-8), 1e-15);
  EXPECT_NEAR(p[1], -2.0 + 0.01 * 1.0 / (1.0 + 1e-8), 1e-15);
  adam.Step(hyper, {0.25, 0.0}, &p);
  // Step 2 for entry 0: m = 0.9·0.05 + 0.1·0.25 = 0.07, v = 0.999·2.5e-4 + 0.001·0.0625.
  const double m = 0.07, v = 0.999 * 0.00025 + 0.001 * 0.0625;
  const double bc1 = 1 - 0.81, bc2 = 1 - 0.999 * 0.999;
  const double expected =
      (1.0 - 0.01 * 0.5 / (0.5 + 1e-8)) - (0.01 / bc1) * m / (std::sqrt(v) / std::sqrt(bc2) + 1e-8);
  EXPECT_NEAR(p[0], expected, 1e-14);
  EXPECT_EQ(adam.step(), 2);
}

TEST(AdamState, CompactKeepsStateAlignedWithRows) {
  AdamHyper hyper;
  AdamState<float> adam(6);  // 3 rows of 2
  std::vector<float> p(6, 0.0f);
  adam.Step(hyper, {1, 2, 3, 4, 5, 6}, &p);
  const std::vector<float> m_before = adam.first_moment();
  const std::vector<std::uint8_t> keep = {1, 0, 1};
  adam.Compact(keep, 2);
  CompactRows(keep, 2, &p);
  ASSERT_EQ(adam.size(), 4u);
  EXPECT_EQ(adam.first_moment()[0], m_before[0]);
  EXPECT_EQ(adam.first_moment()[1], m_before[1]);
  EXPECT_EQ(adam.first_moment()[2], m_before[4]);
  EXPECT_EQ(adam.first_moment()[3], m_before[5]);
  EXPECT_EQ(p.size(), 4u);
}

}  // namespace
}  // namespace eogs::train
