// Test helper: a run with known geometry, in memory (MakeBoxRun) or as a run folder in the
// formats `eogs train` writes (WriteBoxRun: scene.json, model.ply, cameras.json,
// train_report.json). Scene frame: UTM 17N, c = (435100, 3354200, 0), s = 40 m. Opaque, thin
// Gaussians tile the ground at 0 m over ±44 m (grey), a flat roof at kRoofM = 8 m over
// x ∈ [−10, 10] m, y ∈ [−6, 6] m about c (red) and the box's four walls (light grey). Four
// training views look down at 20–26° zenith from the four diagonal azimuths, 220 × 220 px of
// 0.4 m over ±44 m (columns east, rows south); the nadir camera is 160 × 160 px over ±40 m.
#pragma once

#include "camera/scene_frame.h"
#include "camera/sun_camera.h"
#include "io/scene_manifest.h"
#include "splat/gaussian_model.h"
#include "train/trained_run.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

namespace eogs::dsm::testing {

inline constexpr double kBoxScaleM = 40.0;
inline constexpr double kRoofM = 8.0;
inline constexpr double kBoxHalfXM = 10.0;
inline constexpr double kBoxHalfYM = 6.0;
inline constexpr double kBoxMinAltitudeM = -2.0;
inline constexpr double kBoxViewPixelM = 0.4;
inline const Eigen::Vector3d kBoxCenterUtm(435100.0, 3354200.0, 0.0);
inline const Eigen::Vector3f kRoofColour(0.9f, 0.2f, 0.2f);
inline const Eigen::Vector3f kGroundColour(0.4f, 0.4f, 0.4f);

// Distance (metres) of a point about c to the roof's outline.
inline double DistanceToBoxEdge(double x_m, double y_m) {
  const double dx = std::abs(x_m) - kBoxHalfXM, dy = std::abs(y_m) - kBoxHalfYM;
  if (dx <= 0 && dy <= 0) return std::min(-dx, -dy);
  return std::hypot(std::max(dx, 0.0), std::max(dy, 0.0));
}
inline double BoxTruthM(double x_m, double y_m) {
  return std::abs(x_m) <= kBoxHalfXM && std::abs(y_m) <= kBoxHalfYM ? kRoofM : 0.0;
}

// (u, v, a) = A·x + b with x world (metres / s): u = (E − h·tanθ·sinφ)/half,
// v = −(N − h·tanθ·cosφ)/half, a = h; the ray up to the satellite points to azimuth φ.
inline camera::AffineCamera BoxViewCamera(double zenith_deg, double azimuth_deg) {
  const double half_m = 44.0;
  const double t = std::tan(zenith_deg * std::numbers::pi / 180.0);
  const double az = azimuth_deg * std::numbers::pi / 180.0;
  camera::AffineCamera cam;
  cam.A << kBoxScaleM / half_m, 0, -kBoxScaleM * t * std::sin(az) / half_m,  //
      0, -kBoxScaleM / half_m, kBoxScaleM * t * std::cos(az) / half_m,       //
      0, 0, kBoxScaleM;
  cam.b.setZero();
  cam.width = cam.height = static_cast<int>(std::lround(2 * half_m / kBoxViewPixelM));
  return cam;
}

inline io::SceneManifest BoxManifest(const std::string& image_dir) {
  io::SceneManifest m;
  m.frame.utm_zone = 17;
  m.frame.north = true;
  m.frame.epsg = 32617;
  m.frame.center_utm = kBoxCenterUtm;
  m.frame.scale_m = kBoxScaleM;
  m.frame.min_world = Eigen::Vector3d(-1, -1, kBoxMinAltitudeM / kBoxScaleM);
  m.frame.max_world = Eigen::Vector3d(1, 1, 14.0 / kBoxScaleM);
  m.height_range = {kBoxMinAltitudeM, 14.0, "user", 0, 0, 0, 0};
  camera::SceneFrame frame;
  frame.center_utm = m.frame.center_utm;
  frame.scale_m = m.frame.scale_m;
  m.nadir = camera::NadirCamera(frame, 160, 160);
  const double zenith[4] = {20, 24, 22, 26};
  for (int k = 0; k < 4; ++k) {
    io::ManifestView v;
    v.name = "VIEW_00" + std::to_string(k + 1);
    v.image_path = image_dir + "/" + v.name + ".tif";
    v.camera = BoxViewCamera(zenith[k], 45.0 + 90.0 * k);
    v.width = v.camera.width;
    v.height = v.camera.height;
    v.bands = 3;
    v.split = "train";
    const camera::SunCamera sun = camera::MakeSunCamera(v.camera, 150.0, 60.0);
    v.sun_camera = sun.camera;
    v.sun_direction_world = sun.direction_world;
    v.sun = {150.0, 60.0, "user"};
    m.views.push_back(v);
  }
  return m;
}

inline splat::GaussianModel BoxModel() {
  struct Splat {
    Eigen::Vector3d center_m, sigma_m;
    Eigen::Vector3f colour;
  };
  std::vector<Splat> splats;
  const double step = 0.8;
  const Eigen::Vector3f wall(0.7f, 0.7f, 0.7f);
  for (double y = -44; y <= 44; y += step) {
    for (double x = -44; x <= 44; x += step) {
      splats.push_back({{x, y, 0.0}, {0.5, 0.5, 0.05}, kGroundColour});
    }
  }
  for (double y = -kBoxHalfYM; y <= kBoxHalfYM + 1e-9; y += step) {
    for (double x = -kBoxHalfXM; x <= kBoxHalfXM + 1e-9; x += step) {
      splats.push_back({{x, y, kRoofM}, {0.5, 0.5, 0.05}, kRoofColour});
    }
  }
  for (double z = 0.4; z < kRoofM; z += step) {
    for (double x = -kBoxHalfXM; x <= kBoxHalfXM + 1e-9; x += step) {
      for (double side : {-1.0, 1.0}) {
        splats.push_back({{x, side * kBoxHalfYM, z}, {0.5, 0.05, 0.5}, wall});
      }
    }
    for (double y = -kBoxHalfYM; y <= kBoxHalfYM + 1e-9; y += step) {
      for (double side : {-1.0, 1.0}) {
        splats.push_back({{side * kBoxHalfXM, y, z}, {0.05, 0.5, 0.5}, wall});
      }
    }
  }
  splat::GaussianModel model;
  model.Resize(splats.size(), 3);
  for (std::size_t i = 0; i < splats.size(); ++i) {
    for (int a = 0; a < 3; ++a) {
      model.means[3 * i + a] = static_cast<float>(splats[i].center_m[a] / kBoxScaleM);
      model.log_scales[3 * i + a] = static_cast<float>(std::log(splats[i].sigma_m[a] / kBoxScaleM));
      model.features[3 * i + a] = static_cast<float>(splat::ColourToFeature(splats[i].colour[a]));
    }
    model.opacity_logits[i] = 8.0f;
  }
  return model;
}

inline train::TrainedRun MakeBoxRun(const std::string& run_dir) {
  train::TrainedRun run;
  run.run_dir = run_dir;
  run.scene_manifest_path = run_dir + "/scene.json";
  run.manifest = BoxManifest(run_dir);
  run.scale_m = kBoxScaleM;
  run.min_altitude_m = kBoxMinAltitudeM;
  run.model = BoxModel();
  for (const io::ManifestView& v : run.manifest->views) {
    run.view_names.push_back(v.name);
    run.appearances.push_back(train::ViewAppearance::Identity(3));
  }
  run.test_appearance = train::ViewAppearance::Identity(3);
  return run;
}

inline void WriteBoxRun(const std::filesystem::path& run_dir) {
  std::filesystem::create_directories(run_dir);
  const io::SceneManifest m = BoxManifest(run_dir.string());
  const std::string manifest_path = (run_dir / "scene.json").string();
  io::WriteSceneManifest(m, manifest_path);
  train::WriteGaussianPly(
      BoxModel(), kBoxScaleM, kBoxCenterUtm, 32617, (run_dir / "model.ply").string());
  const nlohmann::json identity = {{"colour_matrix", {1, 0, 0, 0, 1, 0, 0, 0, 1}},
                                   {"colour_bias", {0, 0, 0}},
                                   {"in_shadow", {0.05, 0.05, 0.05}}};
  nlohmann::json views = nlohmann::json::array();
  for (const io::ManifestView& v : m.views) {
    nlohmann::json view = identity;
    view["name"] = v.name;
    views.push_back(view);
  }
  const nlohmann::json cameras = {
      {"schema_version", "1.0"}, {"feature_dim", 3}, {"views", views}, {"test_average", identity}};
  std::ofstream(run_dir / "cameras.json") << cameras.dump(2);
  const nlohmann::json report = {
      {"schema_version", "1.0"},
      {"scene_manifest", manifest_path},
      {"scene", {{"scale_m", kBoxScaleM}, {"min_altitude_m", kBoxMinAltitudeM}}},
      {"options", nlohmann::json::object()}};
  std::ofstream(run_dir / "train_report.json") << report.dump(2);
}

}  // namespace eogs::dsm::testing
