#include "splat/gaussian_model.h"

#include <gtest/gtest.h>

#include <random>

namespace eogs::splat {
namespace {

TEST(Activations, ColourRoundTripAndInitialValues) {
  // METHOD §2.2: initial colour 1.1 <=> f_dc ≈ 2.127; opacity 0.01 <=> logit ≈ −4.595.
  EXPECT_NEAR(ColourToFeature(1.1), 2.1269, 1e-4);
  EXPECT_NEAR(FeatureToColour(ColourToFeature(1.1)), 1.1, 1e-12);
  EXPECT_NEAR(Logit(0.01), -4.59512, 1e-5);
  EXPECT_NEAR(Sigmoid(Logit(0.3)), 0.3, 1e-12);
}

TEST(Covariance, IsRotatedScaleSquared) {
  const Eigen::Vector3d log_scale(std::log(2.0), std::log(0.5), std::log(1.0));
  // 90° about z: x -> y. Unnormalised quaternion (normalisation is part of the activation).
  const Eigen::Vector4d quat = 3.0 * Eigen::Vector4d(std::sqrt(0.5), 0, 0, std::sqrt(0.5));
  const Eigen::Matrix3d cov = CovarianceFromScaleQuat(log_scale, quat);
  Eigen::Matrix3d expected = Eigen::Vector3d(0.25, 4.0, 1.0).asDiagonal();
  EXPECT_LT((cov - expected).cwiseAbs().maxCoeff(), 1e-12) << cov;
}

TEST(Covariance, BackwardMatchesFiniteDifferences) {
  std::mt19937 rng(7);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::Vector3d log_scale;
    Eigen::Vector4d quat;
    Eigen::Matrix3d weights;
    for (int k = 0; k < 3; ++k) log_scale[k] = 0.3 * normal(rng);
    for (int k = 0; k < 4; ++k) quat[k] = normal(rng);
    for (int k = 0; k < 9; ++k) weights(k) = normal(rng);
    auto loss = [&](const Eigen::Vector3d& s, const Eigen::Vector4d& q) {
      return (weights.array() * CovarianceFromScaleQuat(s, q).array()).sum();
    };
    Eigen::Vector3d dL_ds;
    Eigen::Vector4d dL_dq;
    CovarianceFromScaleQuatBackward(log_scale, quat, weights, &dL_ds, &dL_dq);
    const double h = 1e-6;
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d p = log_scale, m = log_scale;
      p[k] += h;
      m[k] -= h;
      EXPECT_NEAR(
          dL_ds[k], (loss(p, quat) - loss(m, quat)) / (2 * h), 1e-6 * (1 + std::abs(dL_ds[k])));
    }
    for (int k = 0; k < 4; ++k) {
      Eigen::Vector4d p = quat, m = quat;
      p[k] += h;
      m[k] -= h;
      EXPECT_NEAR(dL_dq[k],
                  (loss(log_scale, p) - loss(log_scale, m)) / (2 * h),
                  1e-6 * (1 + std::abs(dL_dq[k])));
    }
  }
}

}  // namespace
}  // namespace eogs::splat
