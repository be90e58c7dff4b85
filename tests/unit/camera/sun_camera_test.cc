#include "camera/sun_camera.h"

#include "jax_views.h"
#include "test_support.h"

#include "camera/affine_fit.h"
#include "util/error.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

namespace eogs::camera {
namespace {

using testing::HasSubstr;

TEST(SunCamera, DirectionFromAzimuthClockwiseFromNorth) {
  EXPECT_LT((SunDirection(0.0, 90.0) - Eigen::Vector3d(0, 0, 1)).norm(), 1e-15);
  const double c = std::cos(30.0 * M_PI / 180.0), s = std::sin(30.0 * M_PI / 180.0);
  EXPECT_LT((SunDirection(90.0, 30.0) - Eigen::Vector3d(c, 0, s)).norm(), 1e-15);    // east
  EXPECT_LT((SunDirection(180.0, 30.0) - Eigen::Vector3d(0, -c, s)).norm(), 1e-15);  // south
  EXPECT_LT((SunDirection(0.0, 30.0) - Eigen::Vector3d(0, c, s)).norm(), 1e-15);     // north
  EXPECT_NEAR(SunDirection(150.3, 50.8).norm(), 1.0, 1e-15);
}

TEST(SunCamera, OutOfRangeAnglesAreInputErrors) {
  for (const double elevation : {0.0, -5.0, 90.5, std::nan("")}) {
    try {
      SunDirection(150.0, elevation);
      FAIL() << elevation;
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr("sun_elevation_deg="));
    }
  }
  EXPECT_THROW(SunDirection(INFINITY, 40.0), InputError);
}

AffineCamera ObliqueView() {
  AffineCamera view;
  view.A << 2.1, 0.3, 0.4, -0.2, -2.4, 0.6, 0.0, 0.0, 250.0;
  view.b << 0.01, -0.02, 0.0;
  view.width = 700;
  view.height = 800;
  return view;
}

TEST(SunCamera, SunRaysCollapseToOnePixelAndAltitudeIsKept) {
  const AffineCamera view = ObliqueView();
  const SunCamera sun = MakeSunCamera(view, 150.3, 50.8);
  // d climbs exactly one metre; q = A·d = (q_u, q_v, 1).
  EXPECT_NEAR((view.A * sun.direction_world)(2), 1.0, 1e-14);
  EXPECT_NEAR(sun.direction_world.normalized().dot(SunDirection(150.3, 50.8)), 1.0, 1e-14);
  const Eigen::Vector3d q = view.A * sun.direction_world;
  Eigen::Matrix3d expected_shear;
  expected_shear << 1, 0, -q(0), 0, 1, -q(1), 0, 0, 1;
  EXPECT_EQ(sun.camera_to_sun, expected_shear);
  EXPECT_TRUE(sun.camera.A.isApprox(expected_shear * view.A));
  EXPECT_EQ(sun.camera.b, view.b);
  // Two points on one sun ray: same (u', v'), altitudes differ by the climb.
  const Eigen::Vector3d x(0.1, -0.2, 0.01);
  const Eigen::Vector3d along_ray = x + 7.0 * sun.direction_world;
  const Eigen::Vector3d p0 = sun.camera.Project(x), p1 = sun.camera.Project(along_ray);
  EXPECT_LT((p1.head<2>() - p0.head<2>()).norm(), 1e-14);
  EXPECT_NEAR(p1(2) - p0(2), 7.0, 1e-12);
  EXPECT_NEAR(p0(2), view.Project(x)(2), 1e-12);
}

TEST(SunCamera, EnlargedCameraHalvesImageCoordinatesAndDoublesTheRaster) {
  const SunCamera sun = MakeSunCamera(ObliqueView(), 120.0, 60.0);
  const AffineCamera enlarged = EnlargedSunCamera(sun);
  EXPECT_EQ(enlarged.width, 1400);
  EXPECT_EQ(enlarged.height, 1600);
  const Eigen::Vector3d x(0.3, 0.2, -0.05);
  const Eigen::Vector3d a = sun.camera.Project(x), e = enlarged.Project(x);
  EXPECT_NEAR(e(0), 0.5 * a(0), 1e-15);
  EXPECT_NEAR(e(1), 0.5 * a(1), 1e-15);
  EXPECT_NEAR(e(2), a(2), 1e-15);
  EXPECT_THROW(EnlargedSunCamera(sun, 0.5), ConfigError);
}

TEST(SunCamera, NadirCameraMapsNorthingEastingAndHeight) {
  SceneFrame frame;
  frame.scale_m = 225.0;
  const AffineCamera nadir = NadirCamera(frame, 512, 600);
  Eigen::Matrix3d expected;
  expected << 0, 1, 0, 1, 0, 0, 0, 0, 225.0;
  EXPECT_EQ(nadir.A, expected);
  EXPECT_EQ(nadir.b, Eigen::Vector3d::Zero());
  EXPECT_EQ(nadir.width, 512);
  EXPECT_EQ(nadir.height, 600);
  EXPECT_EQ(nadir.Project({0.25, -0.5, 0.1}), Eigen::Vector3d(-0.5, 0.25, 22.5));
  EXPECT_THROW(NadirCamera(frame, 0, 10), ConfigError);
}

// METHOD §1.3's built-in check: every camera shares the elevation map, so the sun direction of
// any view j climbs one metre in every view i.
TEST(SunCamera, Jax068SunDirectionsClimbOneMetreInEveryView) {
  EOGS_REQUIRE_JAX068();
  const std::vector<RpcView> views = test::JaxRpcViews();
  const SceneFrame frame = BuildSceneFrame(views, test::kJaxMinHeightM, test::kJaxMaxHeightM);
  AffineFitOptions coarse;  // the altitude row does not depend on the grid density
  coarse.num_cols = coarse.num_rows = coarse.num_heights = 5;
  coarse.check_grid = false;
  std::vector<AffineCamera> cameras;
  std::vector<Eigen::Vector3d> sun_directions;
  for (std::size_t i = 0; i < views.size(); ++i) {
    cameras.push_back(
        FitAffineCamera(views[i].rpc, views[i].width, views[i].height, frame, coarse).camera);
    const test::JaxView& view = test::JaxViews()[i];
    sun_directions.push_back(
        MakeSunCamera(cameras.back(), view.sun_azimuth_deg, view.sun_elevation_deg)
            .direction_world);
  }
  double worst = 0.0;
  for (const AffineCamera& camera : cameras) {
    for (const Eigen::Vector3d& d : sun_directions) {
      worst = std::max(worst, std::abs((camera.A * d)(2) - 1.0));
    }
  }
  std::cout << "[ camera ] max |(A_i d_j)_3 - 1| over " << cameras.size() << "^2 pairs: " << worst
            << "\n";
  EXPECT_LT(worst, 1e-4);
}

}  // namespace
}  // namespace eogs::camera
