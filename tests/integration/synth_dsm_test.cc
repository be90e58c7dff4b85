// End to end on synthetic data with exact truth: `eogs synth` (96 m scene, 0.5 m GSD, 12 dates,
// 11-bit PAN NITF with RPC00B) -> scene manifest (research_manifest.h; height range from the
// truth DSM ± 1 m as the reference does) -> a short EOGS++-preset training with densification ->
// `eogs dsm` (TSDF) on the truth grid -> scored with the eval library against the generated
// truth, next to a flat plane.
#include "known_answer_scene.h"
#include "research_manifest.h"
#include "test_support.h"

#include "eval/dsm_evaluation.h"
#include "io/raster_io.h"
#include "io/scene_manifest.h"
#include "train/trainer.h"
#include "train/training_scene.h"

#include <gdal.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

namespace eogs::dsm {
namespace {

namespace fs = std::filesystem;

eval::EvalReport Score(const std::string& prediction, const fs::path& truth) {
  eval::EvalInputs in;
  in.prediction_path = prediction;
  in.truth_path = (truth / "SYN_DSM.tif").string();
  in.classification_path = (truth / "SYN_CLS.tif").string();
  in.mask_path = (truth / "SYN_tree_mask.png").string();
  return eval::EvaluateDsm(in, eval::EvalOptions{});
}

struct KnownAnswer {
  double ours_mae_m = 0, plane_mae_m = 0, completeness = 0, seconds = 0;
};

// `eogs synth` (96 m, 0.5 m GSD, 12 dates, buildings up to 20 m over ~0.25 of the square, seed
// 1) -> manifest -> an EOGS++-preset training with densification of `iterations` on 2 threads
// -> `eogs dsm` (TSDF) on the truth grid -> scored against the truth, next to a flat plane.
KnownAnswer TrainAndScore(int iterations) {
  GDALAllRegister();
  test::TempDir dir;
  const auto start = std::chrono::steady_clock::now();
  const fs::path syn = dir / "syn";
  const test::CommandResult made = test::MakeKnownAnswerScene(syn, 12);
  EXPECT_EQ(made.exit_code, 0) << made.err;
  if (made.exit_code != 0) return {};

  const io::GeoRaster truth = io::ReadGeoRaster((syn / "truth/SYN_DSM.tif").string());
  float lo = std::numeric_limits<float>::infinity(), hi = -lo;
  for (float v : truth.data.data()) {
    if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  }
  io::SceneManifest manifest =
      test::MakeResearchManifest(syn, "rpc_raw", std::round(lo - 1.0), std::round(hi + 1.0), 1, 11);
  const std::string manifest_path = (dir / "scene.json").string();
  io::WriteSceneManifest(manifest, manifest_path);

  train::TrainOptions o = train::PresetOptions("eogspp");
  o.iterations = iterations;
  o.threads = 2;
  o.densify_until_iteration = 2000;
  const train::TrainingScene scene =
      train::LoadTrainingScene(io::ReadSceneManifest(manifest_path), o);
  train::TrainControl control;
  control.run_dir = (dir / "run").string();
  control.scene_manifest = manifest_path;
  const train::TrainReport report = train::Train(scene, o, control);

  // The DSM on the truth grid (same origin and cell) through the command line.
  const auto& gt = truth.geotransform;
  const double x_max = gt[0] + truth.width() * gt[1], y_min = gt[3] + truth.height() * gt[5];
  const std::string dsm_path = (dir / "dsm.tif").string();
  const test::CommandResult dsm = test::RunEogs({"dsm",
                                                 control.run_dir,
                                                 "-o",
                                                 dsm_path,
                                                 "--method",
                                                 "tsdf",
                                                 "--threads",
                                                 "2",
                                                 "--cell-size",
                                                 std::to_string(gt[1]),
                                                 "--bounds",
                                                 std::to_string(gt[0]),
                                                 std::to_string(y_min),
                                                 std::to_string(x_max),
                                                 std::to_string(gt[3])});
  EXPECT_EQ(dsm.exit_code, 0) << dsm.err;
  if (dsm.exit_code != 0) return {};

  io::GeoRaster flat = io::ReadGeoRaster(dsm_path);
  for (float& v : flat.data.data()) v = 0.0f;
  const std::string flat_path = (dir / "flat.tif").string();
  io::WriteGeoRaster(flat_path, flat);

  const eval::EvalReport ours = Score(dsm_path, syn / "truth");
  const eval::EvalReport plane = Score(flat_path, syn / "truth");
  KnownAnswer k;
  k.ours_mae_m = ours.headline().errors.mae_m;
  k.plane_mae_m = plane.headline().errors.mae_m;
  k.completeness = ours.headline().completeness;
  k.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf(
      "[ synth ] %zu views, %d iterations, %zu -> %zu Gaussians; photometric %.4f -> %.4f; TSDF "
      "DSM MAE %.3f m (completeness %.3f, shift %d,%d), flat plane MAE %.3f m; %.1f s\n",
      scene.views.size(),
      report.iterations,
      static_cast<std::size_t>(report.num_initial),
      static_cast<std::size_t>(report.num_final),
      report.photometric_first,
      report.photometric_last,
      k.ours_mae_m,
      k.completeness,
      ours.headline().registration.shift.dx,
      ours.headline().registration.shift.dy,
      k.plane_mae_m,
      k.seconds);
  return k;
}

// Issue 8's target: MAE <= 1.0 m and under a quarter of the flat plane's. The 5 minutes on
// 2 cores is printed, not asserted (timings belong in benchmarks): measured here (2 threads,
// machine shared with a JAX_068 training) 0.806 m against the plane's 4.883 m (0.165), 11 293
// Gaussians at the end, 204 s in all, with the preset's damped flow warp (0.815 m, 11 253
// Gaussians, 241 s before it). What gets it there: the generator's default 12 dates (10
// training views) instead of 8 and densification until iteration 2000 (`eogs run`, 3000
// iterations, TSDF: EOGS preset 0.81 m with seed 1337 and 0.79 with seed 2, EOGS++ 0.82; with
// 8 dates 1.02-1.10 m; with 12 and no densification 1.06 m; 8 and none 1.20-1.29 m). On JAX_068
// densification changes nothing (README), so it stays off by default.
TEST(SynthDsm, ShortTrainingRecoversTheGeneratedTruth) {
  const KnownAnswer k = TrainAndScore(3000);
  EXPECT_GT(k.completeness, 0.95);
  EXPECT_GT(k.plane_mae_m, 3.5);  // the scene is built up (a flat one would make this vacuous)
  EXPECT_LE(k.ours_mae_m, 1.0);
  EXPECT_LT(k.ours_mae_m, 0.25 * k.plane_mae_m);
}

}  // namespace
}  // namespace eogs::dsm
