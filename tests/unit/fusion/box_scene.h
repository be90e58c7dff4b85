// Synthetic scene for the fusion tests: flat ground with axis-aligned boxes, seen through oblique
// affine cameras (parallel projections), with altitude maps ray-cast exactly.
#pragma once

#include "camera/affine_camera.h"
#include "fusion/range_image.h"

#include <Eigen/Core>

#include <vector>

namespace eogs::test {

struct Box {
  double x0, x1, y0, y1;  // footprint, metric frame (metres)
  double top_m;           // height
};

struct BoxScene {
  double scale_m = 100.0;  // s: world = metric / s
  double ground_m = 10.0;
  std::vector<Box> boxes;

  double HeightAt(double x, double y) const;
  // Distance (metres, horizontal) from (x, y) to the nearest box edge.
  double DistanceToEdges(double x, double y) const;
};

// Default scene: ground at 10 m, two boxes of 25 m and 18 m, inside [-40, 40]² m.
BoxScene DefaultBoxScene();

// Oblique parallel camera looking down from zenith angle zenith_deg at azimuth azimuth_deg
// (direction towards the satellite, from east counter-clockwise), imaging [-half, half]² m of the
// metric plane h = 0 with `pixels` pixels per side; columns ≈ east, rows ≈ south.
camera::AffineCamera ObliqueCamera(
    const BoxScene& scene, double zenith_deg, double azimuth_deg, double half_extent_m, int pixels);

// Highest intersection of each pixel's viewing ray with the scene: the altitude map.
fusion::AltitudeView RenderAltitude(const BoxScene& scene, const camera::AffineCamera& camera);

}  // namespace eogs::test
