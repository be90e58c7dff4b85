// `eogs prepare`: builds the scene manifest (io/scene_manifest.h) from the input views: reads
// every view (io/image_info.h), checks that their footprints overlap, estimates the height range
// from tie points (match/) unless given, builds the scene frame (METHOD §1.2), fits the affine
// cameras (§1.3) with their residuals, applies the coarse pointing correction (issue 6, item 0),
// builds the sun (§1.5) and nadir (§1.6) cameras, and assigns the train/test split.
#pragma once

#include "camera/affine_fit.h"
#include "io/scene_manifest.h"
#include "match/height_range.h"
#include "match/pointing_correction.h"
#include "match/tie_points.h"
#include "util/progress.h"

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace eogs::pipeline {

enum class PointingCorrectionMode {
  kAuto,  // on for raw RPCs, off for bundle-adjusted ones (research JSON with `keypoints`)
  kOn,
  kOff,
};

struct PrepareOptions {
  // User height range (ellipsoidal metres, min < max); unset = estimated from tie points.
  std::optional<std::pair<double, double>> height_range_m;
  // Folder with train.txt / test.txt (JSON names, one a line, ".json" optional). "" = look
  // beside the views' JSONs, then in their parent folder; no lists = every view is "train".
  std::string split_dir;
  // Folder of research-layout JSONs named <image stem>.json whose `rpc` replaces the rasters'.
  std::string rpc_json_dir;
  PointingCorrectionMode pointing_correction = PointingCorrectionMode::kAuto;
  match::TiePointOptions tie_points;
  match::PointingCorrectionOptions pointing;
  match::HeightRangeOptions height_range;
  camera::AffineFitOptions affine_fit;
  std::string eogs_version;  // written into the manifest

  // Throws ConfigError naming the field.
  void Check() const;
};

// What PrepareScene measured besides the manifest, for the command's report.
struct PrepareReport {
  int num_tie_point_tracks = 0;
  int num_verified_matches = 0;
  int num_pairs = 0;
  bool pointing_correction_applied = false;
  std::string pointing_correction_reason;  // why on or off
  double pointing_rms_before_px = 0;
  double pointing_rms_after_px = 0;
};

// `inputs`: rasters (GeoTIFF/NITF with RPC, or with an RPC sidecar / JSON) or research-layout
// JSONs. Throws InputError naming the file and field for unreadable inputs, a missing RPC or sun
// angles, or views whose footprints do not overlap; ConfigError for bad options; NumericError
// when a fit fails.
io::SceneManifest PrepareScene(const std::vector<std::string>& inputs,
                               const PrepareOptions& options,
                               const util::ProgressFn& progress = util::NoProgress(),
                               PrepareReport* report = nullptr);

}  // namespace eogs::pipeline
