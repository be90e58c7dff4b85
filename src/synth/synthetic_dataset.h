// `eogs synth`: a synthetic WorldView-3-like data set with exact truth. One scene
// (synth/scene.h) is seen on `num_views` dates by a pushbroom camera (synth/pushbroom_camera.h)
// at 617 km with varied off-nadir angles and azimuths, rendered by ray casting
// (synth/render.h); each view gets an RPC fitted to its physical model (synth/rpc_fit.h).
// Pointing error, when injected, lives in the IMAGE: the rendered image is shifted against the
// physical model and the RPC, so a ground point the RPC projects to (col, row) appears at
// (col + pointing_col_px, row + pointing_row_px), like a vendor RPC that is off by a constant.
//
// Files written by WriteSyntheticDataset (DFC2019-like layout, `<v>` = 001, 002, ...):
//   images/SYN_<v>_PAN.ntf   11-bit PAN in UInt16, NITF with the RPC00B TRE (GDAL "RPC" domain),
//                            IDATIM = acquisition time, USE00A TRE with the sun angles
//   images/SYN_<v>_PAN.IMD   DigitalGlobe-style sidecar (meanSunAz/El, meanSatAz/El, times)
//   images/SYN_<v>_PAN.tif   (geotiff) the same pixels as GeoTIFF with RPC tags (+ .IMD beside)
//   images/SYN_<v>_RGB.ntf   (rgb) 3-band 11-bit RGB at the same GSD, same RPC
//   rpc_raw/SYN_<v>_PAN.json research-layout JSON (img, size, sun, date, footprint, rpc)
//   truth/SYN_DSM.tif        Float32 DSM, UTM, north-up, pixel-is-area, NaN nodata, origin on a
//                            multiple of the cell; SYN_DSM.txt as JAX_068_DSM.txt
//   truth/SYN_CLS.tif        ASPRS-like classes (2 ground, 5 high vegetation, 6 building),
//                            Float32 on the DSM grid
//   truth/SYN_tree_mask.png  0 = tree (excluded), 1 = kept, on the DSM grid (as JAX_068's)
//   truth/SYN_truth.json     generator parameters, seed, per-view geometry, sun, sensor, pointing
//                            errors, RPC fit residuals, marker position
//   train.txt, test.txt      JSON names of the split (no final newline, as DFC2019)
#pragma once

#include "camera/rpc_model.h"
#include "synth/pushbroom_camera.h"
#include "synth/render.h"
#include "synth/rpc_fit.h"
#include "synth/scene.h"
#include "util/image.h"
#include "util/progress.h"

#include <cstdint>
#include <string>
#include <vector>

namespace eogs::synth {

struct SynthOptions {
  SceneOptions scene;             // scene.seed is replaced by `seed`
  int num_views = 12;             // dates, [1, 99]
  double gsd_m = 0.5;             // sample spacing perpendicular to the line of sight, (0, 5] m
  double pointing_error_px = 0;   // per-view offsets drawn uniformly in [-p, p] per axis, [0, 50];
                                  // the first training view gets none (the reference view)
  double min_off_nadir_deg = 5;   // [0, 45]
  double max_off_nadir_deg = 35;  // [min_off_nadir_deg, 45]
  bool rgb = false;               // also write 3-band RGB images
  bool geotiff = false;           // also write GeoTIFFs with RPC tags
  int supersampling = 2;          // rays per pixel per axis, [1, 8]
  double truth_gsd_m = 0.5;       // truth DSM cell, (0, 10] m
  double image_margin_m = 8;      // ground margin the images cover around the square, [0, 100]
  std::uint64_t seed = 1;

  // Throws ConfigError naming the field (and checks `scene`).
  void Check() const;
};

struct SyntheticView {
  std::string name;   // "SYN_001_PAN"
  bool test = false;  // in test.txt
  ViewGeometry geometry;
  PushbroomCamera camera;
  Illumination sun;
  SensorResponse sensor;
  double pointing_col_px = 0, pointing_row_px = 0;  // image = RPC + this
  std::string acquisition_time;                     // ISO 8601 UTC, "2014-10-05T16:01:38Z"
  camera::RpcCoefficients rpc;                      // fitted to the physical model (no error)
  RpcFitReport rpc_fit;
  GeodeticBox rpc_box;
  RenderedView image;
  double render_seconds = 0;
};

struct SyntheticDataset {
  SynthOptions options;
  Scene scene;
  std::vector<SyntheticView> views;
  // Scene centre (UTM, ground height) and its geodetic position (ENU origin of the cameras).
  double center_easting_m = 0, center_northing_m = 0, center_height_m = 0;
  double center_lon_deg = 0, center_lat_deg = 0;
  CellFromEnu cell_from_enu;
  double generate_seconds = 0;
};

// Generates everything in memory (deterministic for options, including the thread count).
// Progress covers the scene and the views; returning false cancels (throws Error).
SyntheticDataset GenerateSyntheticDataset(const SynthOptions& options,
                                          const util::ProgressFn& progress);

// Writes the files listed above under `dir` (created if missing); each file is written under a
// temporary name and renamed. Throws IoError when a file cannot be written.
void WriteSyntheticDataset(const SyntheticDataset& dataset, const std::string& dir);

}  // namespace eogs::synth
