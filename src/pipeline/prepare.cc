#include "pipeline/prepare.h"

#include "camera/local_frame.h"
#include "camera/pixel_convention.h"
#include "camera/rpc_model.h"
#include "camera/scene_frame.h"
#include "camera/sun_camera.h"
#include "io/image_info.h"
#include "io/rpc_io.h"
#include "util/error.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace eogs::pipeline {
namespace {

namespace fs = std::filesystem;

std::string Stem(const std::string& path) { return fs::path(path).stem().string(); }

// A research JSON that carries `keypoints` was written by the bundle adjustment (METHOD §1.1).
bool IsBundleAdjustedJson(const std::string& path) {
  std::ifstream file(path);
  const nlohmann::json json = nlohmann::json::parse(file, nullptr, /*allow_exceptions=*/false);
  return json.is_object() && json.contains("keypoints");
}

// Axis-aligned lon/lat box of a footprint.
struct LonLatBox {
  double min_lon = 0, max_lon = 0, min_lat = 0, max_lat = 0;
  bool Overlaps(const LonLatBox& other) const {
    return min_lon < other.max_lon && other.min_lon < max_lon && min_lat < other.max_lat &&
           other.min_lat < max_lat;
  }
};

LonLatBox BoxOf(const io::Footprint& footprint) {
  LonLatBox box{1e9, -1e9, 1e9, -1e9};
  for (const Eigen::Vector2d& corner : footprint.lon_lat_deg) {
    box.min_lon = std::min(box.min_lon, corner.x());
    box.max_lon = std::max(box.max_lon, corner.x());
    box.min_lat = std::min(box.min_lat, corner.y());
    box.max_lat = std::max(box.max_lat, corner.y());
  }
  return box;
}

// Every view must overlap the view that overlaps the most others; throws InputError naming the
// views that do not.
void RequireOverlap(const std::vector<io::ImageInfo>& infos) {
  std::vector<LonLatBox> boxes;
  for (const io::ImageInfo& info : infos) {
    if (info.footprint.lon_lat_deg.size() != 4) {
      throw InputError(
          "prepare: cannot localise the image corners through the RPC; expected a "
          "usable RPC (footprint) [" +
          info.path + "]");
    }
    boxes.push_back(BoxOf(info.footprint));
  }
  std::size_t reference = 0;
  int best = -1;
  for (std::size_t a = 0; a < boxes.size(); ++a) {
    int count = 0;
    for (std::size_t b = 0; b < boxes.size(); ++b) count += (a != b && boxes[a].Overlaps(boxes[b]));
    if (count > best) {
      best = count;
      reference = a;
    }
  }
  std::vector<std::string> outside;
  for (std::size_t v = 0; v < boxes.size(); ++v) {
    if (v != reference && !boxes[v].Overlaps(boxes[reference])) outside.push_back(infos[v].path);
  }
  if (outside.empty()) return;
  std::ostringstream message;
  message << "prepare: views do not overlap; expected every footprint to overlap the others' "
             "(footprint of '"
          << infos[reference].path << "') [";
  for (std::size_t i = 0; i < outside.size(); ++i) message << (i ? ", " : "") << outside[i];
  message << "]";
  throw InputError(message.str());
}

// Reads a split list: one name a line, ".json" stripped, blanks ignored.
std::set<std::string> ReadSplitList(const fs::path& path) {
  std::set<std::string> names;
  std::ifstream file(path);
  std::string line;
  while (std::getline(file, line)) {
    line.erase(std::remove_if(line.begin(), line.end(), [](char c) { return std::isspace(c); }),
               line.end());
    if (line.empty()) continue;
    if (line.size() > 5 && line.substr(line.size() - 5) == ".json") line.resize(line.size() - 5);
    names.insert(line);
  }
  return names;
}

// The folder holding train.txt or test.txt: the option, else beside a view's JSON or one level up.
std::string FindSplitDir(const PrepareOptions& options, const std::vector<io::ImageInfo>& infos) {
  if (!options.split_dir.empty()) {
    if (!fs::exists(fs::path(options.split_dir) / "train.txt") &&
        !fs::exists(fs::path(options.split_dir) / "test.txt")) {
      throw InputError("prepare: no train.txt or test.txt in the split folder (--split-dir=" +
                       options.split_dir + ")");
    }
    return options.split_dir;
  }
  std::vector<fs::path> candidates;
  if (!options.rpc_json_dir.empty()) candidates.push_back(options.rpc_json_dir);
  for (const io::ImageInfo& info : infos) {
    if (info.metadata_json.empty()) continue;
    const fs::path folder = fs::absolute(info.metadata_json).parent_path();
    candidates.push_back(folder);
    candidates.push_back(folder.parent_path());
  }
  for (const fs::path& folder : candidates) {
    if (fs::exists(folder / "train.txt") || fs::exists(folder / "test.txt")) return folder.string();
  }
  return "";
}

}  // namespace

void PrepareOptions::Check() const {
  if (height_range_m &&
      !(std::isfinite(height_range_m->first) && std::isfinite(height_range_m->second) &&
        height_range_m->first < height_range_m->second)) {
    std::ostringstream message;
    message << "prepare: the height range must be finite with MIN < MAX (--height-range="
            << height_range_m->first << " " << height_range_m->second << ")";
    throw ConfigError(message.str());
  }
  tie_points.Check();
  pointing.Check();
  height_range.Check();
  affine_fit.Check();
}

io::SceneManifest PrepareScene(const std::vector<std::string>& inputs,
                               const PrepareOptions& options,
                               const util::ProgressFn& progress,
                               PrepareReport* report) {
  options.Check();
  if (inputs.empty()) throw ConfigError("prepare: no input views; give one or more IMAGES");
  PrepareReport local_report;
  const auto step = [&progress](double fraction, const std::string& message) {
    if (!progress(fraction, message)) throw Error("prepare: cancelled");
  };

  // 1. Read and validate every view.
  std::vector<io::ImageInfo> infos;
  std::set<std::string> names;
  for (const std::string& input : inputs) {
    io::ImageInfoOptions info_options;
    if (!options.rpc_json_dir.empty()) {
      info_options.rpc_file = (fs::path(options.rpc_json_dir) / (Stem(input) + ".json")).string();
      if (!fs::exists(info_options.rpc_file)) {
        throw InputError("prepare: no RPC JSON for the view in --rpc-json-dir; expected '" +
                         info_options.rpc_file + "' [" + input + "]");
      }
    }
    io::ImageInfo info = io::ReadImageInfo(input, info_options);
    if (!info.sun) {
      throw InputError(
          "prepare: no sun angles; expected USE00A, an .IMD/.XML sidecar or the "
          "research JSON (sun_elevation=missing) [" +
          info.path + "]");
    }
    if (!names.insert(Stem(info.path)).second) {
      throw InputError("prepare: the same view is given twice (name=" + Stem(info.path) + ") [" +
                       info.path + "]");
    }
    infos.push_back(std::move(info));
    step(0.05 * infos.size() / inputs.size(), "reading views");
  }
  RequireOverlap(infos);
  std::vector<camera::RpcModel> rpcs;
  for (const io::ImageInfo& info : infos) rpcs.emplace_back(info.rpc);

  // 2. Pointing-correction decision.
  bool adjusted = true;
  for (const io::ImageInfo& info : infos) {
    adjusted =
        adjusted && info.rpc_source == io::kRpcSourceJson && IsBundleAdjustedJson(info.rpc_file);
  }
  bool correct = false;
  switch (options.pointing_correction) {
    case PointingCorrectionMode::kAuto:
      correct = !adjusted && infos.size() >= 2;
      local_report.pointing_correction_reason =
          adjusted ? "off: bundle-adjusted RPCs (JSON with keypoints)" : "on: raw RPCs";
      break;
    case PointingCorrectionMode::kOn:
      correct = infos.size() >= 2;
      local_report.pointing_correction_reason = "on: requested";
      break;
    case PointingCorrectionMode::kOff:
      local_report.pointing_correction_reason = "off: --no-pointing-correction";
      break;
  }
  if (infos.size() < 2 && !options.height_range_m) {
    throw InputError("prepare: one view cannot give tie points; give --height-range MIN MAX [" +
                     infos[0].path + "]");
  }

  // 3. Tie points (height range and/or pointing correction).
  std::vector<Eigen::Vector2d> shifts_px(infos.size(), Eigen::Vector2d::Zero());
  io::HeightRange height_range;
  std::optional<match::PointingCorrectionReport> pointing;
  if (correct || !options.height_range_m) {
    std::vector<util::ImageF> images;
    for (const io::ImageInfo& info : infos) images.push_back(io::ReadImagePixels(info.path).dn);
    step(0.1, "reading pixels");
    std::vector<match::TiePointView> views;
    std::vector<const camera::RpcModel*> rpc_pointers;
    for (std::size_t v = 0; v < infos.size(); ++v) {
      if (images[v].width() != infos[v].width || images[v].height() != infos[v].height) {
        throw InputError(
            "prepare: raster size differs from the RPC's image size; expected the "
            "image the RPC describes (width=" +
            std::to_string(images[v].width()) + ") [" + infos[v].path + "]");
      }
      views.push_back({&images[v], &rpcs[v]});
      rpc_pointers.push_back(&rpcs[v]);
    }
    const match::TiePoints tie_points =
        match::MatchTiePoints(views, options.tie_points, util::SubProgress(progress, 0.1, 0.8));
    local_report.num_pairs = static_cast<int>(tie_points.pairs.size());
    local_report.num_tie_point_tracks = static_cast<int>(tie_points.tracks.size());
    for (const match::PairReport& pair : tie_points.pairs) {
      local_report.num_verified_matches += pair.num_verified;
    }
    match::TriangulatedTracks tracks;
    if (correct) {
      pointing = match::EstimatePointingCorrection(rpc_pointers, tie_points, options.pointing);
      for (std::size_t v = 0; v < infos.size(); ++v) shifts_px[v] = pointing->views[v].shift_px;
      local_report.pointing_correction_applied = true;
      local_report.pointing_rms_before_px = pointing->rms_before_px;
      local_report.pointing_rms_after_px = pointing->rms_after_px;
      tracks = pointing->tracks;
    } else {
      tracks =
          match::TriangulateTracks(rpc_pointers, tie_points, {}, options.pointing.triangulation);
    }
    step(0.85, "tie points triangulated");
    if (!options.height_range_m) {
      std::vector<double> heights;
      for (std::size_t t = 0; t < tracks.lon_lat_h.size(); ++t) {
        if (tracks.valid(t)) heights.push_back(tracks.lon_lat_h[t].z());
      }
      const match::HeightRangeEstimate estimate =
          match::EstimateHeightRange(heights, options.height_range);
      height_range.min_m = estimate.min_m;
      height_range.max_m = estimate.max_m;
      height_range.method = "tie_points";
      height_range.num_points = estimate.num_points;
      height_range.low_percentile = options.height_range.low_percentile;
      height_range.high_percentile = options.height_range.high_percentile;
      height_range.margin_m = options.height_range.bottom_margin_m;
      height_range.top_margin_m = estimate.top_margin_m;
    }
  }
  if (options.height_range_m) {
    height_range.min_m = options.height_range_m->first;
    height_range.max_m = options.height_range_m->second;
    height_range.method = "user";
  }

  // 4. Scene frame, affine cameras (pointing correction included), sun and nadir cameras.
  std::vector<camera::RpcView> rpc_views;
  for (std::size_t v = 0; v < infos.size(); ++v) {
    rpc_views.push_back({rpcs[v], infos[v].width, infos[v].height});
  }
  const camera::SceneFrame frame =
      camera::BuildSceneFrame(rpc_views, height_range.min_m, height_range.max_m);
  io::SceneManifest manifest;
  manifest.eogs_version = options.eogs_version;
  manifest.frame.utm_zone = frame.zone.zone;
  manifest.frame.north = frame.zone.north;
  manifest.frame.epsg = frame.zone.Epsg();
  manifest.frame.center_utm = frame.center_utm;
  manifest.frame.scale_m = frame.scale_m;
  manifest.frame.min_world = frame.min_world;
  manifest.frame.max_world = frame.max_world;
  manifest.height_range = height_range;
  manifest.affine_fit_grid = {
      options.affine_fit.num_cols, options.affine_fit.num_rows, options.affine_fit.num_heights};

  const std::string split_dir = FindSplitDir(options, infos);
  std::set<std::string> train, test;
  if (!split_dir.empty()) {
    train = ReadSplitList(fs::path(split_dir) / "train.txt");
    test = ReadSplitList(fs::path(split_dir) / "test.txt");
  }
  for (std::size_t v = 0; v < infos.size(); ++v) {
    const io::ImageInfo& info = infos[v];
    io::ManifestView view;
    view.name = Stem(info.path);
    view.image_path = fs::absolute(info.path).string();
    view.width = info.width;
    view.height = info.height;
    view.bands = info.band_count;
    view.bit_depth = info.bit_depth.bits;
    view.rpc_source = info.rpc_source;
    view.rpc_path = info.rpc_file;
    view.rpc = info.rpc;
    view.sun = info.sun->angles;
    view.acquisition_time = info.acquisition_time ? info.acquisition_time->iso8601 : "";
    if (split_dir.empty()) {
      view.split = "train";
    } else {
      view.split = train.count(view.name) ? "train" : test.count(view.name) ? "test" : "unused";
    }
    const camera::AffineFit fit =
        camera::FitAffineCamera(rpcs[v], info.width, info.height, frame, options.affine_fit);
    view.camera = fit.camera;
    view.fit_residual = {fit.report.rms_px, fit.report.max_px};
    if (pointing) {
      // The corrected camera projects (col, row) + shift (match/pointing_correction.h): with
      // u = 2(col + 0.5)/W - 1 (camera/pixel_convention.h), a shift of `col` pixels adds 2·col/W
      // to u, so b_u += 2·shift_col/W and b_v += 2·shift_row/H.
      view.camera.b.x() += shifts_px[v].x() / camera::PixelsPerNormalizedUnit(info.width);
      view.camera.b.y() += shifts_px[v].y() / camera::PixelsPerNormalizedUnit(info.height);
      const match::ViewPointingCorrection& correction = pointing->views[v];
      view.pointing_correction = io::PointingCorrection{correction.shift_px.x(),
                                                        correction.shift_px.y(),
                                                        correction.residual_rms_px,
                                                        correction.num_tie_points};
    }
    const camera::SunCamera sun =
        camera::MakeSunCamera(view.camera, view.sun.azimuth_deg, view.sun.elevation_deg);
    view.sun_camera = sun.camera;
    view.sun_direction_world = sun.direction_world;
    manifest.views.push_back(std::move(view));
    step(0.85 + 0.15 * (v + 1) / infos.size(), "fitting affine cameras");
  }
  manifest.nadir = camera::NadirCamera(frame, infos[0].width, infos[0].height);
  if (report != nullptr) *report = local_report;
  return manifest;
}

}  // namespace eogs::pipeline
