#include "camera/sun_camera.h"

#include "util/error.h"

#include <cmath>
#include <numbers>
#include <sstream>

namespace eogs::camera {

Eigen::Vector3d SunDirection(double sun_azimuth_deg, double sun_elevation_deg) {
  if (!std::isfinite(sun_azimuth_deg)) {
    std::ostringstream message;
    message << "camera: sun azimuth must be a finite angle in degrees (sun_azimuth_deg="
            << sun_azimuth_deg << ")";
    throw InputError(message.str());
  }
  if (!(sun_elevation_deg > 0.0 && sun_elevation_deg <= 90.0)) {
    std::ostringstream message;
    message << "camera: sun elevation must be in (0, 90] degrees (sun_elevation_deg="
            << sun_elevation_deg << ")";
    throw InputError(message.str());
  }
  constexpr double kRadPerDeg = std::numbers::pi / 180.0;
  const double az = sun_azimuth_deg * kRadPerDeg;
  const double el = sun_elevation_deg * kRadPerDeg;
  return {std::sin(az) * std::cos(el), std::cos(az) * std::cos(el), std::sin(el)};
}

SunCamera MakeSunCamera(const AffineCamera& view,
                        double sun_azimuth_deg,
                        double sun_elevation_deg) {
  const Eigen::Vector3d d = SunDirection(sun_azimuth_deg, sun_elevation_deg);
  const double climb = (view.A * d)(2);
  if (!(std::abs(climb) > 0.0) || !std::isfinite(climb)) {
    throw NumericError(
        "camera: the view's altitude row is orthogonal to the sun direction; expected "
        "(A·d)_3 != 0 (A_3 should be (0, 0, s))");
  }
  SunCamera sun;
  sun.direction_world = d / climb;
  const Eigen::Vector3d q = view.A * sun.direction_world;  // (q_u, q_v, 1)
  sun.camera_to_sun << 1.0, 0.0, -q(0), 0.0, 1.0, -q(1), 0.0, 0.0, 1.0;
  sun.camera.A = sun.camera_to_sun * view.A;
  // The reference's -A_sun·c + A·c + b with its stored scene centre c = 0 is b.
  sun.camera.b = view.b;
  sun.camera.width = view.width;
  sun.camera.height = view.height;
  return sun;
}

AffineCamera EnlargedSunCamera(const SunCamera& sun, double factor) {
  if (!(factor >= 1.0) || !std::isfinite(factor)) {
    std::ostringstream message;
    message << "camera: the sun camera enlargement must be a finite factor >= 1 (factor=" << factor
            << ")";
    throw ConfigError(message.str());
  }
  const Eigen::Vector3d shrink(1.0 / factor, 1.0 / factor, 1.0);
  AffineCamera enlarged;
  enlarged.A = shrink.asDiagonal() * sun.camera.A;
  enlarged.b = shrink.asDiagonal() * sun.camera.b;
  enlarged.width = static_cast<int>(std::lround(factor * sun.camera.width));
  enlarged.height = static_cast<int>(std::lround(factor * sun.camera.height));
  return enlarged;
}

AffineCamera NadirCamera(const SceneFrame& frame, int width, int height) {
  if (width <= 0 || height <= 0) {
    std::ostringstream message;
    message << "camera: the nadir camera needs a positive raster size (width=" << width
            << ", height=" << height << ")";
    throw ConfigError(message.str());
  }
  AffineCamera nadir;
  nadir.A << 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, frame.scale_m;
  nadir.b.setZero();
  nadir.width = width;
  nadir.height = height;
  return nadir;
}

}  // namespace eogs::camera
