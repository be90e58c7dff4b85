#include "box_scene.h"

#include "camera/pixel_convention.h"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace eogs::test {

double BoxScene::HeightAt(double x, double y) const {
  double h = ground_m;
  for (const Box& b : boxes) {
    if (x >= b.x0 && x <= b.x1 && y >= b.y0 && y <= b.y1) h = std::max(h, b.top_m);
  }
  return h;
}

double BoxScene::DistanceToEdges(double x, double y) const {
  double d = std::numeric_limits<double>::infinity();
  for (const Box& b : boxes) {
    const double dx = std::max({b.x0 - x, 0.0, x - b.x1});
    const double dy = std::max({b.y0 - y, 0.0, y - b.y1});
    const bool inside = dx == 0 && dy == 0;
    const double to_edge =
        inside ? std::min({x - b.x0, b.x1 - x, y - b.y0, b.y1 - y}) : std::hypot(dx, dy);
    d = std::min(d, to_edge);
  }
  return d;
}

BoxScene DefaultBoxScene() {
  BoxScene scene;
  scene.boxes = {{-22.0, -6.0, -14.0, 6.0, 25.0}, {4.0, 24.0, -22.0, -6.0, 18.0}};
  return scene;
}

camera::AffineCamera ObliqueCamera(const BoxScene& scene,
                                   double zenith_deg,
                                   double azimuth_deg,
                                   double half_extent_m,
                                   int pixels) {
  const double t = std::tan(zenith_deg * std::numbers::pi / 180.0);
  const double az = azimuth_deg * std::numbers::pi / 180.0;
  const double s = scene.scale_m;
  // Metric: u = (X − h t cos az)/half, v = −(Y − h t sin az)/half, a = h; world x = X/s.
  camera::AffineCamera cam;
  cam.A << s / half_extent_m, 0, -s * t * std::cos(az) / half_extent_m,  //
      0, -s / half_extent_m, s * t * std::sin(az) / half_extent_m,       //
      0, 0, s;
  cam.b.setZero();
  cam.width = pixels;
  cam.height = pixels;
  return cam;
}

fusion::AltitudeView RenderAltitude(const BoxScene& scene, const camera::AffineCamera& camera) {
  fusion::AltitudeView view;
  view.camera = camera;
  view.altitude_m = util::ImageF(1, camera.height, camera.width);
  const Eigen::Matrix3d a_inv = camera.A.inverse();
  const Eigen::Vector3d dir = scene.scale_m * a_inv.col(2);  // metric per metre of altitude
  for (int r = 0; r < camera.height; ++r) {
    for (int c = 0; c < camera.width; ++c) {
      const Eigen::Vector3d uv0(camera::NormalizedPixelCenter(c, camera.width),
                                camera::NormalizedPixelCenter(r, camera.height),
                                0.0);
      const Eigen::Vector3d p0 = scene.scale_m * (a_inv * (uv0 - camera.b));  // ray at a = 0
      double best = scene.ground_m;
      for (const Box& b : scene.boxes) {
        // Altitudes where the ray is inside the footprint: intersection of two slabs.
        double lo = -1e9, hi = 1e9;
        const double bounds[2][2] = {{b.x0, b.x1}, {b.y0, b.y1}};
        for (int axis = 0; axis < 2; ++axis) {
          if (std::abs(dir[axis]) < 1e-12) {
            if (p0[axis] < bounds[axis][0] || p0[axis] > bounds[axis][1]) lo = 1e9;
            continue;
          }
          double h0 = (bounds[axis][0] - p0[axis]) / dir[axis];
          double h1 = (bounds[axis][1] - p0[axis]) / dir[axis];
          if (h0 > h1) std::swap(h0, h1);
          lo = std::max(lo, h0);
          hi = std::min(hi, h1);
        }
        const double hit = std::min(hi, b.top_m);
        if (hit >= std::max(lo, scene.ground_m)) best = std::max(best, hit);
      }
      view.altitude_m.at(0, r, c) = static_cast<float>(best);
    }
  }
  return view;
}

}  // namespace eogs::test
