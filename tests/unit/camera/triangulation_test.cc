#include "camera/triangulation.h"

#include "jax_views.h"
#include "synthetic_rpc.h"
#include "test_support.h"

#include "util/error.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

namespace eogs::camera {
namespace {

using testing::HasSubstr;

// Distance in metres between two (lon, lat, h) points close to each other (local tangent plane).
double DistanceM(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  constexpr double kMetresPerDegree = 111320.0;
  const double east = (a(0) - b(0)) * kMetresPerDegree * std::cos(a(1) * M_PI / 180.0);
  const double north = (a(1) - b(1)) * kMetresPerDegree;
  return std::sqrt(east * east + north * north + (a(2) - b(2)) * (a(2) - b(2)));
}

// Observations of `point` in `models`, each perturbed by `noise_px` in a fixed pattern.
std::vector<TiePointObservation> Observe(const std::vector<RpcModel>& models,
                                         const Eigen::Vector3d& point,
                                         double noise_px) {
  const Eigen::Vector2d pattern[] = {{1, 0}, {-0.6, 0.8}, {0, -1}, {0.8, 0.6}};
  std::vector<TiePointObservation> observations;
  for (std::size_t i = 0; i < models.size(); ++i) {
    observations.push_back({&models[i], models[i].Project(point) + noise_px * pattern[i % 4]});
  }
  return observations;
}

TEST(Triangulation, SyntheticStereoPairIsExactWithoutNoise) {
  const std::vector<RpcModel> models = {RpcModel(test::SyntheticRpc(0.1, -0.05)),
                                        RpcModel(test::SyntheticRpc(-0.12, 0.04))};
  const Eigen::Vector3d truth(-81.6612, 30.3487, 23.4);
  const TriangulatedPoint point = TriangulateRpc(Observe(models, truth, 0.0));
  ASSERT_TRUE(point.converged);
  EXPECT_LT(DistanceM(point.lon_lat_h, truth), 1e-6);
  ASSERT_EQ(point.residuals_px.size(), 2u);
  EXPECT_LT(point.max_px, 1e-6);
  EXPECT_GE(point.iterations, 1);
}

TEST(Triangulation, IdenticalCamerasAreReportedAsNotConverged) {
  const std::vector<RpcModel> models = {RpcModel(test::SyntheticRpc()),
                                        RpcModel(test::SyntheticRpc())};
  const TriangulatedPoint point =
      TriangulateRpc(Observe(models, Eigen::Vector3d(-81.66, 30.35, 5.0), 0.0));
  EXPECT_FALSE(point.converged);
  EXPECT_TRUE(std::isnan(point.lon_lat_h(2)));
}

TEST(Triangulation, OptionsAndCallerErrors) {
  TriangulationOptions options;
  options.max_iterations = 0;
  try {
    options.Check();
    FAIL() << "no throw";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("'triangulation.max_iterations'"));
  }
  const std::vector<RpcModel> models = {RpcModel(test::SyntheticRpc())};
  EXPECT_THROW(TriangulateRpc(Observe(models, Eigen::Vector3d(-81.66, 30.35, 0.0), 0.0)),
               InternalError);
}

TEST(Triangulation, Jax068ThreeViewsWithTenthPixelNoise) {
  EOGS_REQUIRE_JAX068();
  const auto& views = test::JaxViews();
  // Views 001, 002, 003 of the tile.
  const std::vector<RpcModel> models = {
      RpcModel(views[0].rpc), RpcModel(views[1].rpc), RpcModel(views[2].rpc)};
  const double truth_h = 12.3;
  const Eigen::Vector2d lon_lat =
      models[0].Localize({0.4 * views[0].width, 0.6 * views[0].height}, truth_h);
  const Eigen::Vector3d truth(lon_lat(0), lon_lat(1), truth_h);
  for (std::size_t i = 0; i < models.size(); ++i) {
    const Eigen::Vector2d col_row = models[i].Project(truth);
    ASSERT_TRUE(col_row(0) >= 0 && col_row(0) < views[i].width && col_row(1) >= 0 &&
                col_row(1) < views[i].height)
        << views[i].name << " does not see the point";
  }
  const TriangulatedPoint point = TriangulateRpc(Observe(models, truth, 0.1));
  ASSERT_TRUE(point.converged);
  const double error_m = DistanceM(point.lon_lat_h, truth);
  std::cout << "[ camera ] triangulation with 0.1 px noise in 3 views: error " << error_m
            << " m (dh " << point.lon_lat_h(2) - truth_h << " m), residuals rms " << point.rms_px
            << " px, max " << point.max_px << " px, " << point.iterations << " iterations\n";
  EXPECT_LT(error_m, 0.5);
  ASSERT_EQ(point.residuals_px.size(), 3u);
  EXPECT_GT(point.max_px, 0.0);  // noisy observations cannot be met exactly
  // The truth has residual RMS 0.1 px (the injected noise); the least-squares optimum is lower.
  EXPECT_LE(point.rms_px, 0.1 + 1e-9);
  EXPECT_LT(point.max_px, 0.2);
}

}  // namespace
}  // namespace eogs::camera
