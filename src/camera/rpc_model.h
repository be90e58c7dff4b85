// RPC camera (Rational Polynomial Coefficients, RPC00B term order): maps geodetic
// (lon_deg, lat_deg, h_m above the WGS 84 ellipsoid) to image (col, row) in RPC pixel
// coordinates, where integer values are pixel CENTRES (col 0 = centre of the first column).
// GDAL's pixel/line space puts integers on pixel corners: gdal = rpc + 0.5. Both conventions and
// the normalised coordinates used by the affine cameras are defined in camera/pixel_convention.h.
// Rows are lines (LINE_*), columns are samples (SAMP_*). Polynomials are evaluated in double in
// the RPC00B term order 1, L, P, H, LP, LH, PH, L², P², H², PLH, L³, LP², LH², L²P, P³, PH², L²H,
// P²H, H³ with L, P, H the normalised longitude, latitude and height.
#pragma once

#include <Eigen/Core>

#include <array>
#include <limits>
#include <string>

namespace eogs::camera {

// The RPC00B coefficients, named as in GDAL's RPC metadata domain / the NITF TRE.
struct RpcCoefficients {
  double line_off = 0, samp_off = 0, lat_off = 0, long_off = 0, height_off = 0;
  double line_scale = 1, samp_scale = 1, lat_scale = 1, long_scale = 1, height_scale = 1;
  std::array<double, 20> line_num{}, line_den{}, samp_num{}, samp_den{};
  // Optional validity box (degrees), as in GDAL's MIN_LONG etc.; NaN when unknown.
  double min_long = std::numeric_limits<double>::quiet_NaN();
  double min_lat = std::numeric_limits<double>::quiet_NaN();
  double max_long = std::numeric_limits<double>::quiet_NaN();
  double max_lat = std::numeric_limits<double>::quiet_NaN();
};

// Checks that every coefficient is finite and every scale non-zero; returns "" when valid, else
// the first offending field and value in GDAL's upper-case name, e.g. "LINE_SCALE=0 (expected a
// non-zero scale)". The caller adds the file name. Coefficient k (0-based) of a 20-term list is
// named with the RPC00B TRE's 1-based suffix, e.g. "LINE_NUM_COEFF_4=nan (expected a finite
// number)"; an all-zero denominator is rejected as "SAMP_DEN_COEFF=0 (expected a non-zero
// denominator polynomial)". The optional MIN_/MAX_ validity box may be NaN.
std::string ValidateRpc(const RpcCoefficients& rpc);

class RpcModel {
 public:
  // Throws InputError with ValidateRpc's text when the coefficients are invalid.
  explicit RpcModel(const RpcCoefficients& coefficients);

  const RpcCoefficients& coefficients() const { return rpc_; }

  // (lon_deg, lat_deg, h_m) -> (col, row), RPC pixel coordinates.
  Eigen::Vector2d Project(const Eigen::Vector3d& lon_lat_h) const;

  // d(col, row) / d(lon_deg, lat_deg, h_m), analytic.
  Eigen::Matrix<double, 2, 3> ProjectJacobian(const Eigen::Vector3d& lon_lat_h) const;

  // Project and its Jacobian in one evaluation (cheaper than the two calls).
  Eigen::Vector2d ProjectWithJacobian(const Eigen::Vector3d& lon_lat_h,
                                      Eigen::Matrix<double, 2, 3>* jacobian) const;

  // (col, row, h_m) -> (lon_deg, lat_deg) by Newton iteration on Project; throws NumericError if
  // it does not converge to 1e-6 px.
  Eigen::Vector2d Localize(const Eigen::Vector2d& col_row, double h_m) const;

  // Same, starting the iteration at `lon_lat_start_deg` (e.g. a neighbouring sample's solution)
  // instead of the RPC's (LONG_OFF, LAT_OFF).
  Eigen::Vector2d Localize(const Eigen::Vector2d& col_row,
                           double h_m,
                           const Eigen::Vector2d& lon_lat_start_deg) const;

  // Localisation stops once the reprojection error is below this (pixels).
  static constexpr double kLocalizeTolerancePx = 1e-6;
  static constexpr int kLocalizeMaxIterations = 50;

 private:
  RpcCoefficients rpc_;
};

}  // namespace eogs::camera
