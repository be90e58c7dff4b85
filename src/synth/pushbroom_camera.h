// The physical sensor model of the synthetic scene: a WorldView-3-like pushbroom camera.
//
// Frames: ECEF (WGS 84, metres); ENU = the local east-north-up Cartesian frame tangent to the
// WGS 84 ellipsoid at the scene centre (an exact rotation + translation of ECEF).
//
// Model (stated simplifications): the satellite moves on a straight line at constant velocity
// (no orbit curvature, no Earth rotation, no light-time, aberration or refraction) with a fixed
// attitude during the scan. The linear detector array is perpendicular to the ground track and
// sees through a pinhole: at time t the sensor images the plane through S(t) = S0 + v t spanned
// by the boresight z and the detector axis x. Row r is exposed at t = (r - row_center) *
// line_period; column c looks along z + (c - col_center) / focal_px * x. Pixel coordinates
// follow camera/pixel_convention.h (integers = pixel centres).
#pragma once

#include <Eigen/Core>

namespace eogs::synth {

// WGS 84 geodetic (lon_deg, lat_deg, h_m) -> ECEF metres (closed form).
Eigen::Vector3d EcefFromGeodetic(const Eigen::Vector3d& lon_lat_h);

// The ENU frame at a geodetic origin.
class LocalTangentFrame {
 public:
  explicit LocalTangentFrame(const Eigen::Vector3d& origin_lon_lat_h);
  Eigen::Vector3d EnuFromEcef(const Eigen::Vector3d& ecef) const {
    return enu_from_ecef_ * (ecef - origin_ecef_);
  }
  Eigen::Vector3d EnuFromGeodetic(const Eigen::Vector3d& lon_lat_h) const {
    return EnuFromEcef(EcefFromGeodetic(lon_lat_h));
  }

 private:
  Eigen::Matrix3d enu_from_ecef_;
  Eigen::Vector3d origin_ecef_;
};

// Parameters of one view's acquisition geometry (inputs of MakePushbroomCamera).
struct ViewGeometry {
  double off_nadir_deg = 20;         // angle at the satellite between nadir and the scene centre
  double satellite_azimuth_deg = 0;  // azimuth from the scene centre to the satellite (cw from N)
  double altitude_m = 617e3;         // above a 6371 km sphere (used only to place the satellite)
  double orbit_heading_deg = 192;    // direction of motion (cw from N); WV-3 descends southwards
  double speed_m_s = 7560;
  double gsd_m = 0.5;  // sample spacing perpendicular to the line of sight
};

struct PushbroomCamera {
  Eigen::Vector3d satellite_enu_m = Eigen::Vector3d::Zero();  // S0, position at t = 0
  Eigen::Vector3d velocity_enu_m_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d x_axis = Eigen::Vector3d::UnitX();   // detector axis (columns increase)
  Eigen::Vector3d y_axis = Eigen::Vector3d::UnitY();   // along track, normal of the scan plane
  Eigen::Vector3d z_axis = -Eigen::Vector3d::UnitZ();  // boresight
  double focal_px = 1;
  double line_period_s = 1;
  double col_center = 0, row_center = 0;
  int width = 0, height = 0;
  double incidence_deg = 0;  // angle between local vertical and the line of sight
  double satellite_elevation_deg = 90;

  // ENU point -> (col, row), closed form: t = y.(X - S0) / y.v.
  Eigen::Vector2d Project(const Eigen::Vector3d& point_enu) const;
  // The line of sight of pixel (col, row): origin (satellite at that row's time) and unit
  // direction, ENU.
  void Ray(double col, double row, Eigen::Vector3d* origin_enu, Eigen::Vector3d* direction) const;
};

// Places the satellite for `geometry` above the ENU origin (boresight through the origin) with
// col_center = row_center = 0 and no image size; FrameCamera then sets the image window.
PushbroomCamera MakePushbroomCamera(const ViewGeometry& geometry);

// Sets col_center/row_center/width/height so that the image covers every ENU point of
// `points` with `margin_px` pixels to spare.
void FrameCamera(const Eigen::Matrix3Xd& points_enu, double margin_px, PushbroomCamera* camera);

}  // namespace eogs::synth
