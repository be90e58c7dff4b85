#include "camera/scene_frame.h"

#include "jax_views.h"
#include "synthetic_rpc.h"
#include "test_support.h"

#include "camera/local_frame.h"
#include "util/error.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <iostream>

namespace eogs::camera {
namespace {

using testing::HasSubstr;

TEST(SceneFrame, WorldAndUtmAreInverse) {
  SceneFrame frame;
  frame.center_utm = {435000.0, 3358000.0, 0.0};
  frame.scale_m = 250.0;
  const Eigen::Vector3d utm(435100.0, 3357900.0, 12.5);
  const Eigen::Vector3d x = frame.WorldFromUtm(utm);
  EXPECT_TRUE(x.isApprox(Eigen::Vector3d(0.4, -0.4, 0.05)));
  EXPECT_LT((frame.UtmFromWorld(x) - utm).norm(), 1e-9);
}

TEST(SceneFrame, SyntheticViewFollowsMethodDefinition) {
  const RpcModel model(test::SyntheticRpc());
  const SceneFrame frame = BuildSceneFrame({RpcView{model, 1000, 1000}}, -20.0, 40.0);
  EXPECT_EQ(frame.zone, (UtmZone{17, true}));
  EXPECT_EQ(frame.center_utm(2), 0.0);
  // Independent recomputation: ground corners -> centre; box corners -> scale and bounds.
  const UtmProjection projection(frame.zone);
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  double max_distance = 0.0;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
  std::vector<Eigen::Vector3d> box;
  for (const double col : {0.0, 999.0}) {
    for (const double row : {0.0, 999.0}) {
      sum += projection.UtmFromLonLat(model.Localize({col, row}, 0.0));
      for (const double h : {-20.0, 40.0}) {
        const Eigen::Vector2d en = projection.UtmFromLonLat(model.Localize({col, row}, h));
        box.emplace_back(en(0), en(1), h);
      }
    }
  }
  const Eigen::Vector3d center(sum(0) / 4, sum(1) / 4, 0.0);
  for (const auto& v : box) max_distance = std::max(max_distance, (v - center).norm());
  for (const auto& v : box) {
    lo = lo.cwiseMin((v - center) / max_distance);
    hi = hi.cwiseMax((v - center) / max_distance);
  }
  EXPECT_LT((frame.center_utm - center).norm(), 1e-6);
  EXPECT_NEAR(frame.scale_m, max_distance, 1e-6);
  EXPECT_LT((frame.min_world - lo).norm(), 1e-9);
  EXPECT_LT((frame.max_world - hi).norm(), 1e-9);
  EXPECT_NEAR(frame.min_world(2), -20.0 / frame.scale_m, 1e-12);
  EXPECT_NEAR(frame.max_world(2), 40.0 / frame.scale_m, 1e-12);
  EXPECT_EQ(frame.min_height_m, -20.0);
  EXPECT_EQ(frame.max_height_m, 40.0);
}

TEST(SceneFrame, BadHeightRangeAndNoViewsAreRejected) {
  const RpcModel model(test::SyntheticRpc());
  try {
    BuildSceneFrame({RpcView{model, 1000, 1000}}, 30.0, -10.0);
    FAIL() << "no throw";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("min_height_m=30"));
  }
  EXPECT_THROW(BuildSceneFrame({}, -10.0, 30.0), InputError);
  try {
    BuildSceneFrame({RpcView{model, 0, 1000}}, -10.0, 30.0);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("width=0"));
  }
}

TEST(SceneFrame, Jax068AllViews) {
  EOGS_REQUIRE_JAX068();
  const SceneFrame frame =
      BuildSceneFrame(test::JaxRpcViews(), test::kJaxMinHeightM, test::kJaxMaxHeightM);
  std::cout << "[ camera ] JAX_068 scene frame: zone " << frame.zone.Name() << ", centre "
            << frame.center_utm.transpose() << " m, scale " << frame.scale_m << " m, world box ["
            << frame.min_world.transpose() << "] .. [" << frame.max_world.transpose() << "]\n";
  EXPECT_EQ(frame.zone.Epsg(), 32617);
  EXPECT_EQ(frame.center_utm(2), 0.0);
  // The images are crops around the LiDAR tile: its centre (lower-left corner 436079 E,
  // 3357496 N and 256 m side, truth/JAX_068_DSM.txt) is near the frame centre.
  const Eigen::Vector2d lidar_center(436078.996 + 128.0, 3357495.999 + 128.0);
  std::cout << "[ camera ] frame centre - LiDAR tile centre = "
            << (frame.center_utm.head<2>() - lidar_center).transpose() << " m\n";
  EXPECT_LT((frame.center_utm.head<2>() - lidar_center).norm(), 5.0);
  EXPECT_GT(frame.scale_m, 150.0);
  EXPECT_LT(frame.scale_m, 600.0);
  // By construction the scene is in the unit ball and one box vertex is on it.
  EXPECT_LE(frame.min_world.minCoeff(), 0.0);
  EXPECT_GE(frame.min_world.minCoeff(), -1.0);
  EXPECT_LE(frame.max_world.maxCoeff(), 1.0);
  EXPECT_NEAR(frame.min_world(2), test::kJaxMinHeightM / frame.scale_m, 1e-12);
  EXPECT_NEAR(frame.max_world(2), test::kJaxMaxHeightM / frame.scale_m, 1e-12);
}

}  // namespace
}  // namespace eogs::camera
