#include "train/training_scene.h"

#include "io/image_info.h"
#include "util/error.h"

#include <cmath>
#include <utility>

namespace eogs::train {
namespace {

// The camera and image of the raster reduced k times per axis: cropped to whole k×k blocks
// (dropping fewer than k trailing columns and rows) and each block averaged. Averaging keeps the
// normalised coordinates of the kept window, so the camera is the window's (CropRaster) with
// its raster size divided by k.
void Downsample(int k, camera::AffineCamera* camera, util::ImageF* image) {
  const int w = image->width() / k, h = image->height() / k;
  *camera = camera::CropRaster(*camera, 0, 0, w * k, h * k);
  camera->width = w;
  camera->height = h;
  util::ImageF out(image->channels(), h, w);
  const float inv = 1.0f / static_cast<float>(k * k);
  for (int c = 0; c < image->channels(); ++c)
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        float sum = 0;
        for (int dy = 0; dy < k; ++dy)
          for (int dx = 0; dx < k; ++dx) sum += image->at(c, y * k + dy, x * k + dx);
        out.at(c, y, x) = sum * inv;
      }
  *image = std::move(out);
}

}  // namespace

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
  std::vector<Eigen::Vector3d> sun_directions;
  int bit_depth = 8;
  for (const io::ManifestView& mv : manifest.views) {
    if (mv.split != "train") continue;
    io::ImagePixels pixels = io::ReadImagePixels(mv.image_path);
    if (pixels.dn.width() != mv.camera.width || pixels.dn.height() != mv.camera.height)
      throw InputError(
          "train: image '" + mv.image_path + "' is " + std::to_string(pixels.dn.width()) + "x" +
          std::to_string(pixels.dn.height()) + " but the manifest's camera of view '" + mv.name +
          "' is " + std::to_string(mv.camera.width) + "x" + std::to_string(mv.camera.height));
    if (pixels.dn.width() < options.image_downsample ||
        pixels.dn.height() < options.image_downsample)
      throw InputError(
          "train: image '" + mv.image_path + "' (" + std::to_string(pixels.dn.width()) + "x" +
          std::to_string(pixels.dn.height()) + ") is smaller than train.image_downsample (" +
          std::to_string(options.image_downsample) + ") in a dimension");
    bit_depth = std::max(bit_depth, pixels.bit_depth.bits);
    TrainingView view;
    view.name = mv.name;
    view.camera = mv.camera;
    sun_directions.push_back(mv.sun_direction_world);
    scene.views.push_back(std::move(view));
    dn.push_back(std::move(pixels.dn));
    names.push_back(mv.name);
  }
  if (scene.views.empty())
    throw InputError("train: the scene manifest has no view with split \"train\"");
  std::vector<util::ImageF> targets =
      MakeTrainingTargets(dn, names, bit_depth, options, &scene.scaling);
  for (std::size_t v = 0; v < targets.size(); ++v) {
    TrainingView& view = scene.views[v];
    view.target = std::move(targets[v]);
    if (options.image_downsample > 1)
      Downsample(options.image_downsample, &view.camera, &view.target);
    MakeSunRender(view.camera, sun_directions[v], options, &view.sun_camera, &view.shadow);
  }
  return scene;
}

}  // namespace eogs::train
