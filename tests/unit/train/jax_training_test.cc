// A short training on a 128 × 128 px window of three JAX_068 training views (bundle-adjusted
// RPCs): the photometric loss must fall. Minutes at most on 2 cores.
#include "jax_manifest.h"
#include "test_support.h"

#include "camera/pixel_convention.h"
#include "io/image_info.h"
#include "train/trainer.h"

#include <gdal.h>
#include <gtest/gtest.h>

#include <cmath>

namespace eogs::train {
namespace {

constexpr int kCrop = 128;

util::ImageF CropImage(const util::ImageF& img, int col0, int row0) {
  util::ImageF out(img.channels(), kCrop, kCrop);
  for (int c = 0; c < img.channels(); ++c)
    for (int y = 0; y < kCrop; ++y)
      for (int x = 0; x < kCrop; ++x) out.at(c, y, x) = img.at(c, row0 + y, col0 + x);
  return out;
}

TEST(JaxTraining, PhotometricLossFallsOnACrop) {
  EOGS_REQUIRE_JAX068();
  GDALAllRegister();  // what apps/main.cc does for the binary
  const io::SceneManifest manifest = testing::MakeJaxManifest(test::Jax068Dir());
  TrainOptions o;
  o.iterations = 300;
  o.shadow_start_iteration = 100;
  o.consistency_start_iteration = 100;
  TrainingScene scene;
  scene.scale_m = manifest.frame.scale_m;
  scene.min_altitude_m = manifest.height_range.min_m;
  const double half = 25.0 / scene.scale_m;  // a 50 m square about the scene centre
  scene.min_world = Eigen::Vector3d(-half, -half, manifest.height_range.min_m / scene.scale_m);
  scene.max_world = Eigen::Vector3d(half, half, manifest.height_range.max_m / scene.scale_m);
  std::vector<util::ImageF> dn;
  std::vector<std::string> names;
  for (const io::ManifestView& mv : manifest.views) {
    if (mv.split != "train" || scene.views.size() == 3) continue;
    const Eigen::Vector3d uva = mv.camera.Project(Eigen::Vector3d::Zero());
    const int col0 = static_cast<int>(
        std::lround(camera::PixelFromNormalized(uva[0], mv.camera.width) - kCrop / 2));
    const int row0 = static_cast<int>(
        std::lround(camera::PixelFromNormalized(uva[1], mv.camera.height) - kCrop / 2));
    ASSERT_GE(col0, 0);
    ASSERT_GE(row0, 0);
    TrainingView view;
    view.name = mv.name;
    view.camera = testing::CropCamera(mv.camera, col0, row0, kCrop, kCrop);
    MakeSunRender(view.camera, mv.sun_direction_world, o, &view.sun_camera, &view.shadow);
    dn.push_back(CropImage(io::ReadImagePixels(mv.image_path).dn, col0, row0));
    names.push_back(mv.name);
    scene.views.push_back(std::move(view));
  }
  ASSERT_EQ(scene.views.size(), 3u);
  auto targets = MakeTrainingTargets(dn, names, 8, o, &scene.scaling);
  for (std::size_t v = 0; v < targets.size(); ++v) scene.views[v].target = std::move(targets[v]);
  test::TempDir dir;
  TrainControl control;
  control.run_dir = dir.path().string();
  const TrainReport r = Train(scene, o, control);
  EXPECT_EQ(r.iterations, 300);
  EXPECT_LT(r.photometric_last, 0.8 * r.photometric_first)
      << r.photometric_first << " -> " << r.photometric_last;
  EXPECT_LT(r.num_final, r.num_initial);
}

}  // namespace
}  // namespace eogs::train
