// LoadTrainingScene's reduced-resolution training views (train.image_downsample) on real
// JAX_068 windows: block means of the full-resolution targets, and cameras that image the same
// ground at the block centres.
#include "train/training_scene.h"

#include "jax_manifest.h"
#include "test_support.h"

#include "camera/pixel_convention.h"
#include "io/scene_manifest.h"
#include "util/error.h"

#include <gdal.h>
#include <gtest/gtest.h>

namespace eogs::train {
namespace {

TEST(TrainingScene, DownsampledViewsAreBlockMeansSeenThroughTheSameGround) {
  EOGS_REQUIRE_JAX068();
  GDALAllRegister();
  test::TempDir dir;
  // 130 px windows: at k = 3 the last column and row are dropped (43 whole blocks).
  testing::MakeCroppedJaxManifest(test::Jax068Dir(), dir / "scene", 130, 2);
  const io::SceneManifest manifest = io::ReadSceneManifest((dir / "scene/scene.json").string());
  TrainOptions full_options;
  TrainOptions reduced_options;
  reduced_options.image_downsample = 3;
  const TrainingScene full = LoadTrainingScene(manifest, full_options);
  const TrainingScene reduced = LoadTrainingScene(manifest, reduced_options);
  ASSERT_EQ(full.views.size(), 2u);
  ASSERT_EQ(reduced.views.size(), 2u);
  for (std::size_t v = 0; v < full.views.size(); ++v) {
    const TrainingView& f = full.views[v];
    const TrainingView& r = reduced.views[v];
    ASSERT_EQ(r.camera.width, 43);
    ASSERT_EQ(r.camera.height, 43);
    ASSERT_EQ(r.target.width(), 43);
    ASSERT_EQ(r.target.height(), 43);
    EXPECT_EQ(r.sun_camera.width, 86);  // enlargement 2 of the reduced raster
    // Targets: the mean of the 3×3 block.
    for (int c = 0; c < r.target.channels(); ++c)
      for (int y : {0, 20, 42})
        for (int x : {0, 17, 42}) {
          double sum = 0;
          for (int dy = 0; dy < 3; ++dy)
            for (int dx = 0; dx < 3; ++dx) sum += f.target.at(c, 3 * y + dy, 3 * x + dx);
          EXPECT_NEAR(r.target.at(c, y, x), sum / 9, 1e-6) << c << " " << y << " " << x;
        }
    // Cameras: a world point lands at full-resolution pixel 3·p + 1 (the block's centre) when
    // the reduced camera puts it at pixel p; the altitude row is unchanged.
    for (const Eigen::Vector3d& x_world :
         {Eigen::Vector3d(0.01, -0.02, 0.03), Eigen::Vector3d(-0.03, 0.02, -0.05)}) {
      const Eigen::Vector3d pf = f.camera.Project(x_world);
      const Eigen::Vector3d pr = r.camera.Project(x_world);
      EXPECT_NEAR(camera::PixelFromNormalized(pf[0], f.camera.width),
                  3 * camera::PixelFromNormalized(pr[0], r.camera.width) + 1,
                  1e-9);
      EXPECT_NEAR(camera::PixelFromNormalized(pf[1], f.camera.height),
                  3 * camera::PixelFromNormalized(pr[1], r.camera.height) + 1,
                  1e-9);
      EXPECT_NEAR(pf[2], pr[2], 1e-9);
    }
    // The shadow lookup is rebuilt for the reduced raster: the same image motion per metre
    // of climb along the sun ray, in full-resolution pixels.
    EXPECT_NEAR(3 * r.shadow.q_u * 0.5 * r.camera.width, f.shadow.q_u * 0.5 * f.camera.width, 1e-9);
    EXPECT_NEAR(
        3 * r.shadow.q_v * 0.5 * r.camera.height, f.shadow.q_v * 0.5 * f.camera.height, 1e-9);
    EXPECT_NE(f.shadow.q_u, 0.0);
  }
}

TEST(TrainingScene, DownsamplingBelowOnePixelIsABadInput) {
  EOGS_REQUIRE_JAX068();
  GDALAllRegister();
  test::TempDir dir;
  testing::MakeCroppedJaxManifest(test::Jax068Dir(), dir / "scene", 16, 1);
  TrainOptions o;
  o.image_downsample = 17;
  try {
    LoadTrainingScene(io::ReadSceneManifest((dir / "scene/scene.json").string()), o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("smaller than train.image_downsample (17)"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace eogs::train
