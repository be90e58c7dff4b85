// End to end on real data: a short training on windows of the JAX_068 training views
// (bundle-adjusted RPCs, the train helper's cropped manifest with the LiDAR height range, a
// benchmark-only shortcut until `eogs prepare`), the nadir DSM over the crop through the product
// path (LoadTrainedRun -> MakeDsm -> WriteDsm), scored with the eval library against the LiDAR
// (water classes and tree mask, registration), next to a flat plane on the same grid.
// Measured (2 shared cores): 1500 iterations in 132-162 s wall (76-79 s CPU), MAE 1.74 m (2.05 m
// before train's latest merge) against the flat plane's 6.07 m over the 24 × 24 m grid. Shadow
// mapping from iteration 100 matters here: the ground north of the building is in cast shadow (sun
// azimuth ~155°); starting it at 500 gave 4.4 m (the roof extended over the shadow).
// The fused DSMs of the same run on the same grid (METHOD §8, zero image shifts), measured
// 2026-12-14 under load: TSDF MAE 1.595 m, mesh MAE 1.594 m against nadir 1.743 m (fusion 0.8 s,
// mesh DSM 2.4 s; 539 blocks, 4.1 MiB; 45 components -> 2, holes 6 -> 1 (the outer border)).
#include "jax_crop.h"
#include "test_support.h"

#include "dsm/dsm_product.h"
#include "dsm/fused_products.h"
#include "eval/dsm_evaluation.h"
#include "io/raster_io.h"
#include "io/scene_manifest.h"
#include "train/trained_run.h"
#include "train/trainer.h"
#include "train/training_scene.h"

#include <gdal.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <vector>

namespace eogs::dsm {
namespace {

eval::EvalReport Score(const std::string& prediction) {
  const auto truth = test::Jax068Dir() / "truth";
  eval::EvalInputs in;
  in.prediction_path = prediction;
  in.truth_path = (truth / "JAX_068_DSM.tif").string();
  in.truth_crs = "EPSG:32617";
  in.classification_path = (truth / "JAX_068_CLS.tif").string();
  in.mask_path = (truth / "JAX_068_tree_mask.png").string();
  return eval::EvaluateDsm(in, eval::EvalOptions{});
}

TEST(JaxCropDsm, NadirDsmBeatsAFlatPlaneAgainstTheLidar) {
  EOGS_REQUIRE_JAX068();
  GDALAllRegister();
  test::TempDir temp;
  // EOGS_TEST_KEEP_RUN=FOLDER keeps the scene, run and DSMs there (for measurements with the CLI
  // on the same run: `eogs dsm --method tsdf`, `eogs mesh`).
  const char* keep = std::getenv("EOGS_TEST_KEEP_RUN");
  const std::filesystem::path dir = keep != nullptr ? std::filesystem::path(keep) : temp.path();
  std::filesystem::create_directories(dir);
  const auto start = std::chrono::steady_clock::now();
  constexpr int kCropPx = 128, kViews = 8, kIterations = 1500;
  constexpr double kHalfM = 12;  // DSM half width about the scene centre
  // Windows centred at the LiDAR's median height (a test-only shortcut to place them).
  const io::GeoRaster lidar =
      io::ReadGeoRaster((test::Jax068Dir() / "truth/JAX_068_DSM.tif").string());
  std::vector<float> heights;
  for (float v : lidar.data.data())
    if (std::isfinite(v)) heights.push_back(v);
  std::nth_element(heights.begin(), heights.begin() + heights.size() / 2, heights.end());
  const double ground_m = heights[heights.size() / 2];
  test::MakeJaxCropManifest(
      test::Jax068Dir(), dir / "scene", kCropPx, kViews, ground_m, kHalfM + 10);
  const std::string manifest_path = (dir / "scene/scene.json").string();
  train::TrainOptions o;
  o.iterations = kIterations;
  o.shadow_start_iteration = 100;
  o.consistency_start_iteration = 100;
  // The crop is a test of the fusion against the nadir DSM on one trained model, so its model
  // keeps the pruning it was calibrated with: at the default 0.1 this 38 m crop ends with about
  // 320 Gaussians (from 19 k) and TSDF and nadir DSMs tie within 0.02 m (2.68 / 2.66 m), while
  // the full JAX_068 scene, where the default was measured, gains 0.34 m from it.
  o.prune_translucent_below = 0.03;
  const train::TrainingScene scene =
      train::LoadTrainingScene(io::ReadSceneManifest(manifest_path), o);
  train::TrainControl control;
  control.run_dir = (dir / "run").string();
  control.scene_manifest = manifest_path;
  const train::TrainReport report = train::Train(scene, o, control);
  const double train_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  // ±12 m about the scene centre: inside every window (128 px ≈ 40 m) and the ±22 m box.
  const train::TrainedRun run = train::LoadTrainedRun(control.run_dir);
  const Eigen::Vector3d c = run.manifest->frame.center_utm;
  DsmOptions options;
  options.bounds_m = {{std::floor(c.x()) - kHalfM,
                       std::floor(c.y()) - kHalfM,
                       std::floor(c.x()) + kHalfM,
                       std::floor(c.y()) + kHalfM}};
  const DsmProduct dsm = MakeDsm(run, options);
  const std::string dsm_path = (dir / "dsm.tif").string();
  WriteDsm(dsm, dsm_path);
  EXPECT_GT(dsm.num_valid_cells, 0.95 * dsm.grid.width * dsm.grid.height);

  io::GeoRaster flat = dsm.raster;
  for (float& v : flat.data.data()) v = 0.0f;
  const std::string flat_path = (dir / "flat.tif").string();
  io::WriteGeoRaster(flat_path, flat);

  const eval::EvalReport ours = Score(dsm_path);
  const eval::EvalReport plane = Score(flat_path);
  const double ours_mae = ours.headline().errors.mae_m;
  const double plane_mae = plane.headline().errors.mae_m;
  const double total_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf(
      "[ jax crop ] %d views %dx%d px, %d iterations, %zu -> %zu Gaussians; photometric "
      "%.4f -> %.4f; DSM %dx%d at %.1f m: MAE %.3f m (scored %ld cells, shift %d,%d), "
      "flat plane MAE %.3f m; training %.1f s, total %.1f s\n",
      kViews,
      kCropPx,
      kCropPx,
      report.iterations,
      static_cast<std::size_t>(report.num_initial),
      static_cast<std::size_t>(report.num_final),
      report.photometric_first,
      report.photometric_last,
      dsm.grid.width,
      dsm.grid.height,
      dsm.grid.cell_size_m,
      ours_mae,
      ours.headline().pixels.scored,
      ours.headline().registration.shift.dx,
      ours.headline().registration.shift.dy,
      plane_mae,
      train_s,
      total_s);
  EXPECT_EQ(ours.headline().pixels.scored, plane.headline().pixels.scored);
  EXPECT_GT(ours.headline().pixels.scored, 1500);  // of 48 × 48 cells
  EXPECT_GT(plane_mae, 1.0);  // the crop is not flat, so the comparison means something
  EXPECT_LT(ours_mae, 0.5 * plane_mae);

  // The fused DSMs of the same run on the same grid (METHOD §8): TSDF zero crossing and the
  // cleaned mesh.
  const auto fuse_start = std::chrono::steady_clock::now();
  options.method = "tsdf";
  const DsmProduct tsdf = MakeDsm(run, options);
  const double tsdf_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - fuse_start).count();
  const auto mesh_start = std::chrono::steady_clock::now();
  options.method = "mesh";
  const DsmProduct mesh = MakeDsm(run, options);
  const double mesh_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - mesh_start).count();
  EXPECT_EQ(tsdf.raster.geotransform, dsm.raster.geotransform);
  EXPECT_EQ(mesh.raster.geotransform, dsm.raster.geotransform);
  WriteDsm(tsdf, (dir / "dsm_tsdf.tif").string());
  WriteDsm(mesh, (dir / "dsm_mesh.tif").string());
  const eval::EvalReport tsdf_report = Score((dir / "dsm_tsdf.tif").string());
  const eval::EvalReport mesh_report = Score((dir / "dsm_mesh.tif").string());
  const double tsdf_mae = tsdf_report.headline().errors.mae_m;
  const double mesh_mae = mesh_report.headline().errors.mae_m;
  const mesh::MeshCleanupReport& cleanup = mesh.fusion->cleanup;
  std::printf(
      "[ jax crop ] fused DSMs: TSDF MAE %.3f m (scored %ld cells, %.1f s), mesh MAE %.3f m "
      "(scored %ld cells, %.1f s), nadir MAE %.3f m; volume %ld blocks %.1f MiB; mesh %ld -> "
      "%d faces, %d of %d components removed, holes %d (%.1f m2) -> %d (%.1f m2)\n",
      tsdf_mae,
      tsdf_report.headline().pixels.scored,
      tsdf_s,
      mesh_mae,
      mesh_report.headline().pixels.scored,
      mesh_s,
      ours_mae,
      tsdf.fusion->num_blocks,
      tsdf.fusion->volume_bytes / 1048576.0,
      mesh.fusion->raw_faces,
      cleanup.output_faces,
      cleanup.components_removed,
      cleanup.components_before,
      cleanup.holes_before.count,
      cleanup.holes_before.area_m2,
      cleanup.holes_after.count,
      cleanup.holes_after.area_m2);
  EXPECT_GT(tsdf_report.headline().pixels.scored, 1500);
  // Issue 7's acceptance on this crop: TSDF no worse than nadir (within the crop's run-to-run
  // spread), mesh within 5 cm of TSDF. The training's float rounding depends on the rasterizer's
  // SIMD path, and on so small a crop that moves both scores: TSDF 1.595 vs nadir 1.743 m on the
  // AVX2 machine it was calibrated on (891a87f), 1.444 vs 1.391 m with AVX-512 (2026-12-19). A
  // broken fusion lands far above either.
  EXPECT_LE(tsdf_mae, ours_mae + 0.1);
  EXPECT_LT(std::abs(mesh_mae - tsdf_mae), 0.05);
}

}  // namespace
}  // namespace eogs::dsm
