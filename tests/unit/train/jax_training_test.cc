// A short training on 128 × 128 px windows of three JAX_068 training views (bundle-adjusted
// RPCs), through the product path (manifest -> LoadTrainingScene -> Train): the photometric
// loss must fall. About a minute on 2 cores.
#include "jax_manifest.h"
#include "test_support.h"

#include "io/scene_manifest.h"
#include "train/trainer.h"
#include "train/training_scene.h"

#include <gdal.h>
#include <gtest/gtest.h>

namespace eogs::train {
namespace {

TEST(JaxTraining, PhotometricLossFallsOnACrop) {
  EOGS_REQUIRE_JAX068();
  GDALAllRegister();  // what apps/main.cc does for the binary
  test::TempDir dir;
  const io::SceneManifest manifest =
      testing::MakeCroppedJaxManifest(test::Jax068Dir(), dir / "scene", 128, 3);
  TrainOptions o;
  o.iterations = 300;
  o.shadow_start_iteration = 100;
  o.consistency_start_iteration = 100;
  const TrainingScene scene =
      LoadTrainingScene(io::ReadSceneManifest((dir / "scene/scene.json").string()), o);
  ASSERT_EQ(scene.views.size(), 3u);
  EXPECT_EQ(scene.scaling.rule, "divide_by_255");
  TrainControl control;
  control.run_dir = (dir / "run").string();
  const TrainReport r = Train(scene, o, control);
  EXPECT_EQ(r.iterations, 300);
  EXPECT_LT(r.photometric_last, 0.8 * r.photometric_first)
      << r.photometric_first << " -> " << r.photometric_last;
  EXPECT_LT(r.num_final, r.num_initial);
}

}  // namespace
}  // namespace eogs::train
