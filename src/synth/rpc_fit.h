// Terrain-independent RPC fit: RPC00B coefficients (camera/rpc_model.h, denominators' constant
// term 1) fitted by linear least squares to a physical projection sampled on a 3D grid of
// geodetic points over the footprint and height range (Tao & Hu 2001, "A comprehensive study of
// the rational function model for photogrammetric processing", the terrain-independent case).
// Offsets, scales and coefficients are rounded to what the NITF RPC00B TRE can hold (integer
// line/sample/height offsets and scales, 4 decimals for degrees, 7 significant digits for the
// coefficients), so the RPC written to a file is exactly the one whose residual is reported.
#pragma once

#include "camera/rpc_model.h"

#include <Eigen/Core>

#include <functional>

namespace eogs::synth {

// Geodetic box of the fit: degrees and ellipsoidal metres.
struct GeodeticBox {
  double min_lon_deg = 0, max_lon_deg = 0, min_lat_deg = 0, max_lat_deg = 0;
  double min_height_m = 0, max_height_m = 0;
};

struct RpcFitOptions {
  int grid_horizontal = 21;      // fit grid points per horizontal axis, >= 5
  int grid_vertical = 11;        // fit grid points in height, >= 4
  double regularization = 1e-9;  // Tikhonov weight on the coefficients (normalised units), >= 0
};

struct RpcFitReport {
  double fit_rms_px = 0, fit_max_px = 0;      // on the fit grid
  double check_rms_px = 0, check_max_px = 0;  // on an independent, staggered grid, evaluated with
                                              // camera::RpcModel::Project
  int fit_points = 0, check_points = 0;
};

using GeodeticProjection = std::function<Eigen::Vector2d(const Eigen::Vector3d& lon_lat_h)>;

// Fits an RPC to `project` ((lon_deg, lat_deg, h_m) -> (col, row), pixel centres at integers)
// for an image of width x height pixels over `box`. Throws NumericError when the least-squares
// system is singular (e.g. a degenerate box).
camera::RpcCoefficients FitRpc(const GeodeticProjection& project,
                               const GeodeticBox& box,
                               int width,
                               int height,
                               const RpcFitOptions& options,
                               RpcFitReport* report);

// The 20 RPC00B terms of normalised (L = lon, P = lat, H = height), in RPC00B order:
// 1 L P H LP LH PH L^2 P^2 H^2 PLH L^3 LP^2 LH^2 L^2P P^3 PH^2 L^2H P^2H H^3.
Eigen::Matrix<double, 20, 1> RpcTerms(double l, double p, double h);

}  // namespace eogs::synth
