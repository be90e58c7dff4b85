#include "synth/pushbroom_camera.h"

#include <Eigen/Geometry>

#include <cmath>

namespace eogs::synth {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
constexpr double kWgs84A = 6378137.0;
constexpr double kWgs84F = 1.0 / 298.257223563;
constexpr double kSphereRadiusM = 6371e3;

}  // namespace

Eigen::Vector3d EcefFromGeodetic(const Eigen::Vector3d& lon_lat_h) {
  const double lon = lon_lat_h.x() * kDegToRad, lat = lon_lat_h.y() * kDegToRad;
  const double e2 = kWgs84F * (2 - kWgs84F);
  const double s = std::sin(lat), c = std::cos(lat);
  const double n = kWgs84A / std::sqrt(1 - e2 * s * s);
  return {(n + lon_lat_h.z()) * c * std::cos(lon),
          (n + lon_lat_h.z()) * c * std::sin(lon),
          (n * (1 - e2) + lon_lat_h.z()) * s};
}

LocalTangentFrame::LocalTangentFrame(const Eigen::Vector3d& origin_lon_lat_h)
    : origin_ecef_(EcefFromGeodetic(origin_lon_lat_h)) {
  const double lon = origin_lon_lat_h.x() * kDegToRad, lat = origin_lon_lat_h.y() * kDegToRad;
  const double sl = std::sin(lon), cl = std::cos(lon), sp = std::sin(lat), cp = std::cos(lat);
  enu_from_ecef_ << -sl, cl, 0,  //
      -sp * cl, -sp * sl, cp,    //
      cp * cl, cp * sl, sp;
}

Eigen::Vector2d PushbroomCamera::Project(const Eigen::Vector3d& point_enu) const {
  const double t = y_axis.dot(point_enu - satellite_enu_m) / y_axis.dot(velocity_enu_m_s);
  const Eigen::Vector3d d = point_enu - (satellite_enu_m + t * velocity_enu_m_s);
  return {col_center + focal_px * x_axis.dot(d) / z_axis.dot(d), row_center + t / line_period_s};
}

void PushbroomCamera::Ray(double col,
                          double row,
                          Eigen::Vector3d* origin_enu,
                          Eigen::Vector3d* direction) const {
  const double t = (row - row_center) * line_period_s;
  *origin_enu = satellite_enu_m + t * velocity_enu_m_s;
  *direction = (z_axis + (col - col_center) / focal_px * x_axis).normalized();
}

PushbroomCamera MakePushbroomCamera(const ViewGeometry& g) {
  PushbroomCamera cam;
  // Triangle Earth centre O, scene G, satellite S on a sphere: angle at S = off-nadir, angle at
  // G = 180 deg - incidence, sin(incidence) = (R + H) / R * sin(off-nadir).
  const double off = g.off_nadir_deg * kDegToRad;
  const double r = kSphereRadiusM, rs = kSphereRadiusM + g.altitude_m;
  const double incidence = std::asin(rs / r * std::sin(off));
  const double central = incidence - off;
  const double range = off > 1e-9 ? r * std::sin(central) / std::sin(off) : g.altitude_m;
  const double az = g.satellite_azimuth_deg * kDegToRad;
  const Eigen::Vector3d to_sat(
      std::sin(incidence) * std::sin(az), std::sin(incidence) * std::cos(az), std::cos(incidence));
  cam.satellite_enu_m = range * to_sat;
  cam.incidence_deg = incidence / kDegToRad;
  cam.satellite_elevation_deg = 90.0 - cam.incidence_deg;
  // Velocity: the heading direction, made perpendicular to the satellite's radial direction.
  const Eigen::Vector3d radial = (cam.satellite_enu_m + Eigen::Vector3d(0, 0, r)).normalized();
  const double hd = g.orbit_heading_deg * kDegToRad;
  Eigen::Vector3d heading(std::sin(hd), std::cos(hd), 0.0);
  heading = (heading - heading.dot(radial) * radial).normalized();
  cam.velocity_enu_m_s = g.speed_m_s * heading;
  // Attitude: boresight through the ENU origin; y along the velocity (orthogonalised); x = y x z.
  cam.z_axis = (-cam.satellite_enu_m).normalized();
  const Eigen::Vector3d v_perp =
      cam.velocity_enu_m_s - cam.velocity_enu_m_s.dot(cam.z_axis) * cam.z_axis;
  cam.y_axis = v_perp.normalized();
  cam.x_axis = cam.y_axis.cross(cam.z_axis);
  cam.focal_px = range / g.gsd_m;
  cam.line_period_s = g.gsd_m / v_perp.norm();
  return cam;
}

void FrameCamera(const Eigen::Matrix3Xd& points_enu, double margin_px, PushbroomCamera* camera) {
  camera->col_center = camera->row_center = 0;
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e300), hi = -lo;
  for (Eigen::Index i = 0; i < points_enu.cols(); ++i) {
    const Eigen::Vector2d p = camera->Project(points_enu.col(i));
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  // Whole-pixel window: pixel 0 centred margin_px before the lowest projected coordinate.
  camera->col_center = std::ceil(margin_px - lo.x());
  camera->row_center = std::ceil(margin_px - lo.y());
  camera->width = static_cast<int>(std::ceil(hi.x() + camera->col_center + margin_px)) + 1;
  camera->height = static_cast<int>(std::ceil(hi.y() + camera->row_center + margin_px)) + 1;
}

}  // namespace eogs::synth
