// What training needs of a scene, in memory: the training views (affine camera, enlarged sun
// camera and shadow lookup geometry, target image) and the scene box. Built from a scene
// manifest (io/scene_manifest.h) and its images, or directly by tests.
#pragma once

#include "camera/affine_camera.h"
#include "io/scene_manifest.h"
#include "train/appearance.h"
#include "train/train_options.h"
#include "train/training_targets.h"
#include "util/image.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace eogs::train {

struct TrainingView {
  std::string name;
  camera::AffineCamera camera;      // the view's affine camera, raster W × H
  camera::AffineCamera sun_camera;  // enlarged sun camera (METHOD §1.5), raster ≈ f·r·W × f·r·H
  ShadowMapping shadow;             // q_u, q_v, f of the view (slope, out-of-frame set too)
  util::ImageF target;              // [3 or 1, H, W] in [0, 1]
};

struct TrainingScene {
  std::vector<TrainingView> views;                       // training views, in manifest order
  Eigen::Vector3d min_world = -Eigen::Vector3d::Ones();  // box of the views, world units
  Eigen::Vector3d max_world = Eigen::Vector3d::Ones();
  double scale_m = 1;         // s
  double min_altitude_m = 0;  // background altitude of every render (height range minimum)
  Eigen::Vector3d center_utm = Eigen::Vector3d::Zero();  // (E0, N0, 0), metres
  int epsg = 0;                                          // UTM zone of center_utm, 0 = unknown
  TargetScaling scaling;
};

// The enlarged sun camera of METHOD §1.5 for a view: A' = diag(1/f, 1/f, 1)·M_sun·A,
// b' = diag(1/f, 1/f, 1)·b, raster round(f·r·W) × round(f·r·H) (r = sun_render_scale), and the
// lookup geometry q = A·d_sun. `sun_direction_world` is d with (A·d)_3 = 1.
void MakeSunRender(const camera::AffineCamera& view,
                   const Eigen::Vector3d& sun_direction_world,
                   const TrainOptions& options,
                   camera::AffineCamera* sun_camera,
                   ShadowMapping* mapping);

// The training views of `manifest` (split "train") with their images read through io and
// turned into targets (training_targets.h). Throws InputError when there is no training view,
// an image cannot be read or its size differs from the manifest's.
TrainingScene LoadTrainingScene(const io::SceneManifest& manifest, const TrainOptions& options);

}  // namespace eogs::train
