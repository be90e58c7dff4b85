// Least-squares affine approximation of an RPC camera over the scene volume (METHOD §1.3):
// (u, v, a) = A·x + b with x in the scene frame (camera/scene_frame.h), u, v normalised per
// camera/pixel_convention.h over the RPC's raster size, and a = h in metres.
#pragma once

#include "camera/affine_camera.h"
#include "camera/rpc_model.h"
#include "camera/scene_frame.h"

namespace eogs::camera {

struct AffineFitOptions {
  int num_cols = 31;     // grid columns over [0, W-1], endpoints included; >= 2
  int num_rows = 37;     // grid rows over [0, H-1], endpoints included; >= 2
  int num_heights = 29;  // grid heights over [min_height_m, max_height_m]; >= 2
  // Also measure the residual on the staggered grid of cell centres of the fit grid
  // ((num_cols-1) x (num_rows-1) x (num_heights-1) samples, none of them used by the fit).
  bool check_grid = true;

  // Throws ConfigError naming the field.
  void Check() const;
};

// Residuals of the fitted camera against the RPC, in PIXELS of the RPC raster: for each sample the
// image-plane error sqrt(dcol² + drow²) between the RPC pixel and the affine prediction.
struct AffineFitReport {
  int num_samples = 0;  // fit grid samples
  double rms_px = 0.0;  // over the fit grid
  double max_px = 0.0;
  int num_check_samples = 0;  // 0 when options.check_grid is false
  double check_rms_px = 0.0;  // over the check grid
  double check_max_px = 0.0;
  double max_altitude_error_m = 0.0;  // |a - h| over the fit grid (round-off: a = h = s·x_z)
};

struct AffineFit {
  AffineCamera camera;
  AffineFitReport report;
};

// Fits the affine camera of one view of `width` x `height` pixels (the raster the RPC is defined
// for) by unweighted least squares over the options' column x row x height grid, heights spanning
// [frame.min_height_m, frame.max_height_m]. The solve is centred and column-scaled QR in double.
// Throws ConfigError (bad options or size), NumericError (localisation failure, singular fit).
AffineFit FitAffineCamera(const RpcModel& rpc,
                          int width,
                          int height,
                          const SceneFrame& frame,
                          const AffineFitOptions& options = {});

}  // namespace eogs::camera
