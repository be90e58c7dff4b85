// The sun ("light") camera of METHOD §1.5 and the nadir virtual camera of §1.6, both affine
// cameras in the scene frame (camera/scene_frame.h).
#pragma once

#include "camera/affine_camera.h"
#include "camera/scene_frame.h"

#include <Eigen/Core>

namespace eogs::camera {

// Unit vector toward the sun in local (east, north, up) = UTM axes:
// d = (sin az · cos el, cos az · cos el, sin el), azimuth clockwise from north, degrees.
// Throws InputError unless elevation is in (0, 90] and azimuth is finite (any finite azimuth is
// accepted; it is periodic).
Eigen::Vector3d SunDirection(double sun_azimuth_deg, double sun_elevation_deg);

struct SunCamera {
  // d rescaled so that (A·d)_3 = 1: world displacement along the sun ray per metre of climb.
  Eigen::Vector3d direction_world = Eigen::Vector3d::UnitZ();
  // M_sun = [[1, 0, -q_u], [0, 1, -q_v], [0, 0, 1]] with q = A·d ("camera_to_sun").
  Eigen::Matrix3d camera_to_sun = Eigen::Matrix3d::Identity();
  // A_sun = M_sun·A, b_sun = b, raster of the view: maps every point of a sun ray to one (u, v);
  // the third output is still the altitude in metres.
  AffineCamera camera;
};

// Sun camera of the view `view` for the given sun angles (degrees). Throws InputError for bad
// angles (see SunDirection) and NumericError when the camera's altitude row does not see the
// sun's climb ((A·d)_3 = 0).
SunCamera MakeSunCamera(const AffineCamera& view, double sun_azimuth_deg, double sun_elevation_deg);

// The render-time sun camera enlarged by `factor` (METHOD §1.5, f = 2): its u, v outputs are
// multiplied by 1/f (A' = diag(1/f, 1/f, 1)·A_sun, b' = diag(1/f, 1/f, 1)·b_sun) and its raster is
// round(f·W) x round(f·H): same ground sampling, f times the footprint. Throws ConfigError unless
// factor >= 1.
AffineCamera EnlargedSunCamera(const SunCamera& sun, double factor = 2.0);

// The nadir virtual camera used for the DSM (METHOD §1.6): A = [[0, 1, 0], [1, 0, 0], [0, 0, s]],
// b = 0, so u = y_world (northing), v = x_world (easting), a = s·z = h in metres. It images the
// world square [-1, 1]² (2s x 2s metres) onto a raster of width x height pixels. Throws
// ConfigError unless both sizes are positive.
AffineCamera NadirCamera(const SceneFrame& frame, int width, int height);

}  // namespace eogs::camera
