// Rendering one synthetic view by ray casting the scene's height field (synth/scene.h) through
// the pushbroom camera (synth/pushbroom_camera.h): per pixel, supersampled rays from the
// satellite, first intersection with the bilinear height field, Lambertian shading under the
// sun with cast shadows (a second ray towards the sun) and a sky term, then the sensor:
// DN = gain * radiance + offset + noise, rounded and clipped to 11 bits (0..2047) in UInt16.
#pragma once

#include "synth/pushbroom_camera.h"
#include "synth/scene.h"
#include "util/image.h"
#include "util/progress.h"

#include <Eigen/Core>

#include <cstdint>

namespace eogs::synth {

// Affine map from ENU (metres, camera frame of the scene) to the height field's continuous
// cell coordinates (col, row, height_m): cell = cell_from_enu * enu + offset. The scene is
// 256 m wide and UTM is conformal, so the first-order map (built from the exact geodetic chain,
// see synth_scene.cc) is within millimetres of the exact one over the scene.
struct CellFromEnu {
  Eigen::Matrix3d linear = Eigen::Matrix3d::Identity();
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
};

struct Illumination {
  double sun_azimuth_deg = 150;   // clockwise from north
  double sun_elevation_deg = 50;  // above the horizon, > 0
  double sun_irradiance = 1.0;    // direct term (relative)
  double sky_irradiance = 0.22;   // diffuse term on a horizontal surface (relative)
};

struct SensorResponse {
  double gain_dn = 1600;       // DN per unit radiance
  double offset_dn = 40;       // dark level, DN
  double read_noise_dn = 2.0;  // standard deviation, DN
  double shot_noise = 0.4;     // variance per DN of signal (DN), i.e. DN / electron
  int max_dn = 2047;           // 11 bits
};

struct RenderOptions {
  int supersampling = 2;       // rays per pixel per axis (pixel integration), >= 1
  double pointing_col_px = 0;  // the image is shifted by this against the camera model:
  double pointing_row_px = 0;  // a point the model projects to (c, r) appears at (c + dc, r + dr)
  bool rgb = false;            // also render 3 bands (R, G, B)
  std::uint64_t noise_seed = 1;
};

struct RenderedView {
  util::Image<std::uint16_t> pan;  // [1, H, W]
  util::Image<std::uint16_t> rgb;  // [3, H, W] when options.rgb, else empty
  double shadow_fraction = 0;      // share of primary hits in cast shadow
};

// The albedo of one acquisition date: the scene's albedo with parked cars (stalls occupied at
// random) and a vegetation tone change; deterministic for date_seed.
util::ImageF DateAlbedo(const Scene& scene, std::uint64_t date_seed);

// Renders one view of `scene` (with the date's albedo [3, rows, cols]) through `camera`.
// The progress callback gets the fraction of rows done; returning false cancels (throws Error).
RenderedView RenderView(const Scene& scene,
                        const util::ImageF& albedo,
                        const PushbroomCamera& camera,
                        const CellFromEnu& cell_from_enu,
                        const Illumination& illumination,
                        const SensorResponse& sensor,
                        const RenderOptions& options,
                        const util::ProgressFn& progress);

}  // namespace eogs::synth
