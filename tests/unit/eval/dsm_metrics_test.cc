// eval/dsm_metrics: each statistic on arrays with known answers (numpy conventions).
#include "eval/dsm_metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace eogs::eval {
namespace {

TEST(ErrorStatistics, KnownValues) {
  // e = {-2, -1, 0, 1, 2, 6}: median 0.5; |e - 0.5| = {2.5, 1.5, .5, .5, 1.5, 5.5} -> median 1.5.
  const std::vector<double> e = {-2, -1, 0, 1, 2, 6, std::numeric_limits<double>::quiet_NaN()};
  const ErrorStatistics s = ComputeErrorStatistics(e);
  EXPECT_EQ(s.count, 6);
  EXPECT_DOUBLE_EQ(s.mae_m, 12.0 / 6);
  EXPECT_DOUBLE_EQ(s.mean_m, 1.0);
  EXPECT_DOUBLE_EQ(s.rmse_m, std::sqrt(46.0 / 6));
  EXPECT_DOUBLE_EQ(s.median_m, 0.5);
  EXPECT_DOUBLE_EQ(s.nmad_m, 1.4826 * 1.5);
  // |e| sorted {0, 1, 1, 2, 2, 6}: position 0.95 * 5 = 4.75 -> 2 + 0.75 * (6 - 2) = 5.
  EXPECT_DOUBLE_EQ(s.p95_abs_m, 5.0);
  EXPECT_DOUBLE_EQ(s.max_abs_m, 6.0);
}

TEST(ErrorStatistics, NmadOfGaussianIsItsSigma) {
  std::mt19937 rng(42);
  std::normal_distribution<double> normal(0.0, 2.0);
  std::vector<double> e(100000);
  for (double& v : e) v = normal(rng);
  const ErrorStatistics s = ComputeErrorStatistics(e);
  EXPECT_NEAR(s.nmad_m, 2.0, 0.02);
  EXPECT_NEAR(s.rmse_m, 2.0, 0.02);
}

TEST(ErrorStatistics, EmptyGivesNaNAndZeroCount) {
  const ErrorStatistics s = ComputeErrorStatistics({std::numeric_limits<double>::infinity()});
  EXPECT_EQ(s.count, 0);
  EXPECT_TRUE(std::isnan(s.mae_m));
}

TEST(Quantile, InterpolatesLikeNumpy) {
  std::vector<double> v = {10, 0, 30, 20};
  EXPECT_DOUBLE_EQ(Quantile(v, 0.5), 15.0);
  EXPECT_DOUBLE_EQ(Quantile(v, 1.0), 30.0);
  EXPECT_DOUBLE_EQ(Quantile(v, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(Quantile(v, 1.0 / 3.0), 10.0);
}

}  // namespace
}  // namespace eogs::eval
