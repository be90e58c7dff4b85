// The scene manifest written by `eogs prepare` and read by every later stage: the views, their
// RPC and affine cameras, the scene frame (METHOD §1.2), the height range and how it was found.
// JSON, schema `schemas/scene.schema.json`. Coordinates: world = normalised UTM (x = (E − E0,
// N − N0, h)/s); heights are metres above the WGS 84 ellipsoid.
#pragma once

#include "camera/affine_camera.h"
#include "camera/rpc_model.h"

#include <Eigen/Core>

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace eogs::io {

inline constexpr const char* kSceneManifestSchemaVersion = "1.0";

struct SunAngles {
  double azimuth_deg = 0;    // clockwise from north, [0, 360)
  double elevation_deg = 0;  // above the horizon, (0, 90]
  std::string source;        // "nitf_use00a", "imd_sidecar", "xml_sidecar", "json", "user"
};

struct FitResidual {
  double rms_px = 0;
  double max_px = 0;
};

// Image-space translation that corrects a view's pointing (issue 6, coarse correction):
// the affine offset is shifted so that the camera projects `col_px`, `row_px` further.
struct PointingCorrection {
  double col_px = 0;
  double row_px = 0;
  double residual_px = 0;  // RMS of the tie-point residuals after the correction
  int num_tie_points = 0;
};

struct ManifestView {
  std::string name;        // e.g. "JAX_068_001_RGB"
  std::string image_path;  // absolute path of the raster
  int width = 0;           // raster size in pixels
  int height = 0;
  int bands = 0;
  int bit_depth = 8;            // 8, 11 or 16
  std::string rpc_source;       // "nitf_rpc00b_tre", "geotiff_rpc_tags", "rpb_sidecar", ...
  std::string rpc_path;         // file the RPC came from
  camera::RpcCoefficients rpc;  // as read (before any pointing correction)
  SunAngles sun;
  std::string acquisition_time;     // ISO 8601 when known, else ""
  std::string split;                // "train", "test" or "unused"
  camera::AffineCamera camera;      // fitted affine camera, pointing correction included
  FitResidual fit_residual;         // affine vs RPC over the fit grid, pixels
  camera::AffineCamera sun_camera;  // METHOD §1.5: A_sun = M_sun·A, b_sun = b (not enlarged)
  Eigen::Vector3d sun_direction_world = Eigen::Vector3d::Zero();  // d with (A·d)_3 = 1
  std::optional<PointingCorrection> pointing_correction;
};

struct SceneFrameRecord {
  int utm_zone = 0;
  bool north = true;
  int epsg = 0;                                          // 326xx / 327xx
  Eigen::Vector3d center_utm = Eigen::Vector3d::Zero();  // (E0, N0, 0), metres
  double scale_m = 1;                                    // s
  Eigen::Vector3d min_world = Eigen::Vector3d::Zero();   // box of the views, world units
  Eigen::Vector3d max_world = Eigen::Vector3d::Zero();
};

struct HeightRange {
  double min_m = 0;
  double max_m = 0;
  std::string method;  // "tie_points", "user", "truth_benchmark"
  int num_points = 0;  // tie points used when method == "tie_points"
  double low_percentile = 0;
  double high_percentile = 0;
  double margin_m = 0;      // below the low percentile
  double top_margin_m = 0;  // above the high percentile
};

struct SceneManifest {
  std::string schema_version = kSceneManifestSchemaVersion;
  std::string eogs_version;
  SceneFrameRecord frame;
  HeightRange height_range;
  std::array<int, 3> affine_fit_grid{31, 37, 29};  // columns × rows × heights
  std::vector<ManifestView> views;
  camera::AffineCamera nadir;  // METHOD §1.6
};

// Writes atomically (temporary file in the same folder, then rename). Throws IoError.
void WriteSceneManifest(const SceneManifest& manifest, const std::string& path);

// Throws InputError naming the file and the field on a missing or malformed key.
SceneManifest ReadSceneManifest(const std::string& path);

}  // namespace eogs::io
