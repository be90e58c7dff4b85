#include "train/training_scene.h"

#include "io/image_info.h"
#include "util/error.h"

#include <cmath>

namespace eogs::train {

void MakeSunRender(const camera::AffineCamera& view,
                   const Eigen::Vector3d& sun_direction_world,
                   const TrainOptions& options,
                   camera::AffineCamera* sun_camera,
                   ShadowMapping* mapping) {
  const Eigen::Vector3d q = view.A * sun_direction_world;
  Eigen::Matrix3d m_sun = Eigen::Matrix3d::Identity();
  m_sun(0, 2) = -q[0];
  m_sun(1, 2) = -q[1];
  const double f = options.sun_enlargement;
  const Eigen::DiagonalMatrix<double, 3> shrink(1 / f, 1 / f, 1);
  sun_camera->A = shrink * m_sun * view.A;
  sun_camera->b = shrink * view.b;
  sun_camera->width =
      std::max(1, static_cast<int>(std::lround(f * options.sun_render_scale * view.width)));
  sun_camera->height =
      std::max(1, static_cast<int>(std::lround(f * options.sun_render_scale * view.height)));
  mapping->q_u = q[0];
  mapping->q_v = q[1];
  mapping->enlargement = f;
  mapping->slope_per_m = options.shadow_slope_per_m;
  mapping->out_of_frame_altitude_m = options.out_of_frame_altitude_m;
}

TrainingScene LoadTrainingScene(const io::SceneManifest& manifest, const TrainOptions& options) {
  TrainingScene scene;
  scene.min_world = manifest.frame.min_world;
  scene.max_world = manifest.frame.max_world;
  scene.scale_m = manifest.frame.scale_m;
  scene.min_altitude_m = manifest.height_range.min_m;
  scene.center_utm = manifest.frame.center_utm;
  scene.epsg = manifest.frame.epsg;
  std::vector<util::ImageF> dn;
  std::vector<std::string> names;
  int bit_depth = 8;
  for (const io::ManifestView& mv : manifest.views) {
    if (mv.split != "train") continue;
    io::ImagePixels pixels = io::ReadImagePixels(mv.image_path);
    if (pixels.dn.width() != mv.camera.width || pixels.dn.height() != mv.camera.height)
      throw InputError(
          "train: image '" + mv.image_path + "' is " + std::to_string(pixels.dn.width()) + "x" +
          std::to_string(pixels.dn.height()) + " but the manifest's camera of view '" + mv.name +
          "' is " + std::to_string(mv.camera.width) + "x" + std::to_string(mv.camera.height));
    bit_depth = std::max(bit_depth, pixels.bit_depth.bits);
    TrainingView view;
    view.name = mv.name;
    view.camera = mv.camera;
    MakeSunRender(mv.camera, mv.sun_direction_world, options, &view.sun_camera, &view.shadow);
    scene.views.push_back(std::move(view));
    dn.push_back(std::move(pixels.dn));
    names.push_back(mv.name);
  }
  if (scene.views.empty())
    throw InputError("train: the scene manifest has no view with split \"train\"");
  std::vector<util::ImageF> targets =
      MakeTrainingTargets(dn, names, bit_depth, options, &scene.scaling);
  for (std::size_t v = 0; v < targets.size(); ++v) scene.views[v].target = std::move(targets[v]);
  return scene;
}

}  // namespace eogs::train
