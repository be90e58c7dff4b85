// A tiny synthetic training scene for the train tests: a ground-truth model (a coloured height
// field of Gaussians with a "building") rendered by the real rasterizer through three oblique
// affine cameras; the renders are the targets. Scene scale 12 m, so the random initialisation
// has about a thousand Gaussians.
#pragma once

#include "splat/gaussian_model.h"
#include "splat/rasterizer.h"
#include "train/training_scene.h"

#include <cmath>
#include <random>

namespace eogs::train::testing {

inline camera::AffineCamera SyntheticCamera(double tilt_u, double tilt_v, int size, double s) {
  camera::AffineCamera c;
  c.A << 1.1, 0.05, tilt_u, -0.05, -1.1, tilt_v, 0, 0, s;  // rows u, v, a (a = s·z metres)
  c.b = Eigen::Vector3d::Zero();
  c.width = size;
  c.height = size;
  return c;
}

inline splat::GaussianModel GroundTruthModel(double s) {
  splat::GaussianModel m;
  const int grid = 24;
  m.Resize(static_cast<std::size_t>(grid * grid), 3);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> jitter(-0.2f, 0.2f);
  for (int j = 0; j < grid; ++j) {
    for (int i = 0; i < grid; ++i) {
      const std::size_t k = static_cast<std::size_t>(j * grid + i);
      const double x = -0.75 + 1.5 * (i + 0.5) / grid;
      const double y = -0.75 + 1.5 * (j + 0.5) / grid;
      const bool roof = std::abs(x - 0.1) < 0.25 && std::abs(y + 0.1) < 0.2;
      const double h_m = roof ? 3.0 : 0.3 * std::sin(3 * x);
      m.means[3 * k] = static_cast<float>(x);
      m.means[3 * k + 1] = static_cast<float>(y);
      m.means[3 * k + 2] = static_cast<float>(h_m / s);
      for (int a = 0; a < 3; ++a) m.log_scales[3 * k + a] = std::log(0.045f);
      m.log_scales[3 * k + 2] = std::log(0.01f);
      m.opacity_logits[k] = 3.0f;
      const float r = roof ? 0.8f : 0.3f + 0.2f * static_cast<float>(x);
      const float g = roof ? 0.3f : 0.5f + jitter(rng);
      const float b = roof ? 0.2f : 0.4f + 0.3f * static_cast<float>(y);
      m.features[3 * k] = static_cast<float>(splat::ColourToFeature(r));
      m.features[3 * k + 1] = static_cast<float>(splat::ColourToFeature(g));
      m.features[3 * k + 2] = static_cast<float>(splat::ColourToFeature(b));
    }
  }
  return m;
}

inline TrainingScene SyntheticScene(const TrainOptions& options, int size = 32) {
  const double s = 12.0;
  TrainingScene scene;
  scene.scale_m = s;
  scene.min_world = Eigen::Vector3d(-0.8, -0.8, -1.0 / s);
  scene.max_world = Eigen::Vector3d(0.8, 0.8, 4.0 / s);
  scene.min_altitude_m = -1.0;
  scene.scaling.rule = "divide_by_255";
  const splat::GaussianModel truth = GroundTruthModel(s);
  const double tilts[3][2] = {{0.0, 0.0}, {0.25, -0.1}, {-0.2, 0.2}};
  const Eigen::Vector3d sun_dir = Eigen::Vector3d(0.4, -0.3, 1.0) / s;  // (A·d)_3 = 1
  for (int v = 0; v < 3; ++v) {
    TrainingView view;
    view.name = "synthetic_" + std::to_string(v);
    view.camera = SyntheticCamera(tilts[v][0], tilts[v][1], size, s);
    MakeSunRender(view.camera, sun_dir, options, &view.sun_camera, &view.shadow);
    splat::RenderSettings settings;
    settings.background = {0.5f, 0.5f, 0.5f};
    settings.background_altitude_m = -1.0f;
    splat::RenderState state;
    view.target = splat::RasterizeForward(truth, view.camera, settings, &state).features;
    for (float& x : view.target.data()) x = std::clamp(x, 0.0f, 1.0f);
    scene.views.push_back(std::move(view));
  }
  return scene;
}

}  // namespace eogs::train::testing
