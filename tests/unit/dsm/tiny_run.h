// Test helper: a small run folder in the formats `eogs train` writes (scene.json through
// io::WriteSceneManifest, model.ply through train::WriteGaussianPly, cameras.json and
// train_report.json with the keys train::LoadTrainedRun reads), for CLI tests that need a run
// without training one: a 64 m-scale scene in UTM 17N, one view "VIEW_001" looking straight
// down, a nadir camera of 64 × 64 px, and a 5 × 5 grid of opaque Gaussians at 3 m.
#pragma once

#include "camera/scene_frame.h"
#include "camera/sun_camera.h"
#include "io/scene_manifest.h"
#include "train/trained_run.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace eogs::dsm::testing {

inline void WriteTinyRun(const std::filesystem::path& run_dir) {
  namespace fs = std::filesystem;
  fs::create_directories(run_dir);
  io::SceneManifest m;
  m.frame.utm_zone = 17;
  m.frame.north = true;
  m.frame.epsg = 32617;
  m.frame.center_utm = Eigen::Vector3d(435100.0, 3354200.0, 0.0);
  m.frame.scale_m = 64.0;
  m.height_range = {-5.0, 10.0, "user", 0, 0, 0, 0};
  camera::SceneFrame frame;
  frame.center_utm = m.frame.center_utm;
  frame.scale_m = m.frame.scale_m;
  m.nadir = camera::NadirCamera(frame, 64, 64);
  io::ManifestView v;
  v.name = "VIEW_001";
  v.image_path = (run_dir / "VIEW_001.tif").string();
  v.width = v.height = 64;
  v.bands = 3;
  v.split = "train";
  v.camera = m.nadir;
  const camera::SunCamera sun = camera::MakeSunCamera(v.camera, 150.0, 60.0);
  v.sun_camera = sun.camera;
  v.sun_direction_world = sun.direction_world;
  v.sun = {150.0, 60.0, "user"};
  m.views.push_back(v);
  const std::string manifest_path = (run_dir / "scene.json").string();
  io::WriteSceneManifest(m, manifest_path);

  splat::GaussianModel model;
  model.Resize(25, 3);
  for (int i = 0; i < 25; ++i) {
    model.means[3 * i + 0] = static_cast<float>((-20.0 + 10.0 * (i % 5)) / frame.scale_m);
    model.means[3 * i + 1] = static_cast<float>((-20.0 + 10.0 * (i / 5)) / frame.scale_m);
    model.means[3 * i + 2] = static_cast<float>(3.0 / frame.scale_m);
    for (int a = 0; a < 3; ++a) model.log_scales[3 * i + a] = std::log(2.0f / 64.0f);
    model.opacity_logits[i] = 6.0f;
    model.features[3 * i + (i % 3)] = 1.0f;
  }
  train::WriteGaussianPly(
      model, frame.scale_m, frame.center_utm, 32617, (run_dir / "model.ply").string());

  const nlohmann::json identity = {{"colour_matrix", {1, 0, 0, 0, 1, 0, 0, 0, 1}},
                                   {"colour_bias", {0, 0, 0}},
                                   {"in_shadow", {0.05, 0.05, 0.05}}};
  nlohmann::json view = identity;
  view["name"] = "VIEW_001";
  const nlohmann::json cameras = {
      {"schema_version", "1.0"}, {"feature_dim", 3}, {"views", {view}}, {"test_average", identity}};
  std::ofstream(run_dir / "cameras.json") << cameras.dump(2);
  const nlohmann::json report = {{"schema_version", "1.0"},
                                 {"scene_manifest", manifest_path},
                                 {"scene", {{"scale_m", 64.0}, {"min_altitude_m", -5.0}}},
                                 {"options", nlohmann::json::object()}};
  std::ofstream(run_dir / "train_report.json") << report.dump(2);
}

}  // namespace eogs::dsm::testing
