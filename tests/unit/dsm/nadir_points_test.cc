// Unprojection of a nadir altitude map (METHOD §7.1 step 2) with the one pixel convention, and
// the round trip flat altitude map -> constant DSM over the nadir footprint.
#include "dsm/nadir_points.h"

#include "camera/pixel_convention.h"
#include "camera/scene_frame.h"
#include "camera/sun_camera.h"
#include "dsm/flatten.h"
#include "util/error.h"

#include <gtest/gtest.h>

#include <cmath>

namespace eogs::dsm {
namespace {

camera::SceneFrame Frame() {
  camera::SceneFrame f;
  f.center_utm = Eigen::Vector3d(435100.0, 3354200.0, 0.0);
  f.scale_m = 64.0;
  return f;
}

UtmFrame Utm(const camera::SceneFrame& f) { return UtmFrame{f.scale_m, f.center_utm}; }

TEST(NadirAltitudeToPoints, PixelCentresMapToNorthingByColumnAndEastingByRow) {
  const camera::SceneFrame f = Frame();
  const camera::AffineCamera nadir = camera::NadirCamera(f, 8, 4);  // 16 m columns, 32 m rows
  util::ImageF alt(1, 4, 8);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 8; ++c) alt.at(0, r, c) = 10.0f + r + 0.5f * c;
  const auto points = NadirAltitudeToPoints(alt, nadir, Utm(f));
  ASSERT_EQ(points.size(), 32u);
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d& p = points[r * 8 + c];
      // u = y_world at the column centre (2c + 1)/W − 1; v = x_world at the row centre.
      EXPECT_NEAR(p.x(), f.center_utm.x() + f.scale_m * ((2.0 * r + 1) / 4 - 1), 1e-9);
      EXPECT_NEAR(p.y(), f.center_utm.y() + f.scale_m * ((2.0 * c + 1) / 8 - 1), 1e-9);
      EXPECT_NEAR(p.z(), 10.0 + r + 0.5 * c, 1e-6);
    }
  }
  // First column's centre is half a pixel (8 m) inside the footprint's south edge.
  EXPECT_NEAR(points[0].y(), f.center_utm.y() - 64.0 + 8.0, 1e-9);
}

TEST(NadirAltitudeToPoints, RoundTripThroughTheCamera) {
  const camera::SceneFrame f = Frame();
  camera::AffineCamera cam = camera::NadirCamera(f, 5, 7);
  cam.A(0, 2) = 0.01;  // any invertible affine camera works
  cam.b = Eigen::Vector3d(0.02, -0.03, 1.5);
  util::ImageF alt(1, 7, 5, 3.25f);
  alt.at(0, 2, 3) = NAN;  // no point
  const auto points = NadirAltitudeToPoints(alt, cam, Utm(f));
  ASSERT_EQ(points.size(), 34u);
  const Eigen::Vector3d uva = cam.Project(f.WorldFromUtm(points[0]));
  EXPECT_NEAR(uva[0], camera::NormalizedPixelCenter(0, 5), 1e-12);
  EXPECT_NEAR(uva[1], camera::NormalizedPixelCenter(0, 7), 1e-12);
  EXPECT_NEAR(uva[2], 3.25, 1e-6);
}

TEST(NadirAltitudeToPoints, RejectsAWrongSizedMap) {
  const camera::SceneFrame f = Frame();
  EXPECT_THROW(NadirAltitudeToPoints(util::ImageF(1, 4, 4), camera::NadirCamera(f, 8, 4), Utm(f)),
               InputError);
}

TEST(NadirDsm, FlatAltitudeMapGivesAConstantDsmOverTheFootprint) {
  const camera::SceneFrame f = Frame();  // footprint [435036, 435164] × [3354136, 3354264]
  const camera::AffineCamera nadir = camera::NadirCamera(f, 128, 128);  // 1 m pixels
  const util::ImageF alt(1, 128, 128, 12.5f);
  const auto points = NadirAltitudeToPoints(alt, nadir, Utm(f));
  const DsmGrid g = GridForPoints(points, 0.5);
  // Point centres span [E0 − 63.5, E0 + 63.5]: x_min = 435036.5, y_max = 3354263.5.
  EXPECT_DOUBLE_EQ(g.x_min_m, 435036.5);
  EXPECT_DOUBLE_EQ(g.y_max_m, 3354263.5);
  EXPECT_EQ(g.width, 1 + 254);
  EXPECT_EQ(g.height, 1 + 254);
  const FlattenResult r = FlattenPoints(points, g);
  EXPECT_EQ(r.num_valid_cells, static_cast<long>(g.width) * g.height);  // 1 m points, 1.5 m blocks
  for (float v : r.height_m.data()) ASSERT_FLOAT_EQ(v, 12.5f);
}

}  // namespace
}  // namespace eogs::dsm
