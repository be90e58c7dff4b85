// PrepareScene on the real JAX_068 views (skipped without the data): affine-fit residuals, the
// estimated height range against the LiDAR's, the split, and option checks; and on a synthetic
// scene with exact RPCs (`eogs synth`), whose true height range is known.
#include "pipeline/prepare.h"

#include "test_support.h"

#include "synth/synthetic_dataset.h"
#include "util/error.h"

#include <gdal.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace eogs::pipeline {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> JaxInputs(const std::string& folder, const std::string& extension) {
  std::vector<std::string> inputs;
  for (const auto& entry : fs::directory_iterator(test::Jax068Dir() / folder)) {
    if (entry.path().extension() == extension) inputs.push_back(entry.path().string());
  }
  std::sort(inputs.begin(), inputs.end());
  return inputs;
}

// LiDAR range of the tile (issue 2): the estimate must contain it and be at most 100 m wide (the
// margin above grows with the sampled relief: measured -27.7 .. 59.2 m).
constexpr double kLidarMinM = -26.3;
constexpr double kLidarMaxM = 29.2;

void ExpectSceneAcceptance(const io::SceneManifest& manifest) {
  EXPECT_EQ(manifest.frame.epsg, 32617);
  EXPECT_EQ(manifest.height_range.method, "tie_points");
  EXPECT_LE(manifest.height_range.min_m, kLidarMinM);
  EXPECT_GE(manifest.height_range.max_m, kLidarMaxM);
  EXPECT_LE(manifest.height_range.max_m - manifest.height_range.min_m, 100.0);
  std::printf("height range %.2f .. %.2f m from %d tie points (LiDAR %.1f .. %.1f)\n",
              manifest.height_range.min_m,
              manifest.height_range.max_m,
              manifest.height_range.num_points,
              kLidarMinM,
              kLidarMaxM);
  double worst_rms = 0, worst_max = 0;
  int train = 0, test_views = 0;
  for (const io::ManifestView& view : manifest.views) {
    EXPECT_LE(view.fit_residual.rms_px, 0.06) << view.name;
    EXPECT_LE(view.fit_residual.max_px, 0.25) << view.name;
    worst_rms = std::max(worst_rms, view.fit_residual.rms_px);
    worst_max = std::max(worst_max, view.fit_residual.max_px);
    train += view.split == "train";
    test_views += view.split == "test";
  }
  std::printf("affine fit worst rms %.4f px, worst max %.4f px\n", worst_rms, worst_max);
  EXPECT_EQ(train, 8);  // train.txt / test.txt of the data set, auto-detected
  EXPECT_EQ(test_views, 2);
}

TEST(PrepareJax, RawRpcsFromTiffs) {
  EOGS_REQUIRE_JAX068();
  GDALAllRegister();
  PrepareReport report;
  const io::SceneManifest manifest =
      PrepareScene(JaxInputs("images", ".tif"), PrepareOptions{}, util::NoProgress(), &report);
  ASSERT_EQ(manifest.views.size(), 19u);
  ExpectSceneAcceptance(manifest);
  EXPECT_TRUE(report.pointing_correction_applied) << report.pointing_correction_reason;
  for (const io::ManifestView& view : manifest.views) {
    EXPECT_EQ(view.rpc_source, "geotiff_rpc_tags");
    ASSERT_TRUE(view.pointing_correction.has_value()) << view.name;
  }
}

TEST(PrepareJax, BundleAdjustedJsons) {
  EOGS_REQUIRE_JAX068();
  GDALAllRegister();
  PrepareReport report;
  const io::SceneManifest manifest =
      PrepareScene(JaxInputs("rpc_ba", ".json"), PrepareOptions{}, util::NoProgress(), &report);
  ASSERT_EQ(manifest.views.size(), 19u);
  ExpectSceneAcceptance(manifest);
  EXPECT_FALSE(report.pointing_correction_applied);
  for (const io::ManifestView& view : manifest.views) {
    EXPECT_EQ(view.rpc_source, "json");
    EXPECT_FALSE(view.pointing_correction.has_value());
  }
}

// The 128 m scene of the synthetic integration test (1 m GSD, 8 views, 11-bit PAN, exact RPCs):
// few tie points (~70 tracks), some of them wrong matches along the epipolar curve. Before the
// RPC height-domain check they put the range at -93.5 .. 14.2 m, and with it the pointing
// correction diverged to thousands of pixels until its step was damped.
TEST(PrepareSynth, HeightRangeStaysNearTheGeneratedTruth) {
  GDALAllRegister();
  test::TempDir dir;
  synth::SynthOptions options;
  options.scene.size_m = 128;
  options.gsd_m = 1;
  options.num_views = 8;
  options.truth_gsd_m = 1;
  options.supersampling = 1;
  options.seed = 3;
  // The quickstart's built-up scene (buildings over ~35 % of the square): its 40 m tower gets one
  // tie point or none, and the 99th percentile of the others lies 17 m under its roof; the top
  // margin that grows with the sampled relief must reach the roof all the same.
  const synth::SyntheticDataset dataset = synth::GenerateSyntheticDataset(options, {});
  synth::WriteSyntheticDataset(dataset, dir.path().string());
  std::vector<std::string> inputs;
  for (const synth::SyntheticView& view : dataset.views) {
    inputs.push_back((dir.path() / "images" / (view.name + ".ntf")).string());
  }
  PrepareReport report;
  const io::SceneManifest manifest =
      PrepareScene(inputs, PrepareOptions{}, util::NoProgress(), &report);
  const double truth_min = dataset.scene.min_height_m, truth_max = dataset.scene.max_height_m;
  std::printf("height range %.2f .. %.2f m from %d tie points (truth %.2f .. %.2f)\n",
              manifest.height_range.min_m,
              manifest.height_range.max_m,
              manifest.height_range.num_points,
              truth_min,
              truth_max);
  EXPECT_EQ(manifest.height_range.method, "tie_points");
  EXPECT_LE(manifest.height_range.min_m, truth_min);
  EXPECT_GE(manifest.height_range.min_m, truth_min - 15.0);
  // truth_max is the top of the tower's rooftop units (up to 1.5 m above its roof).
  EXPECT_GE(manifest.height_range.max_m, truth_max - 1.5);
  EXPECT_LE(manifest.height_range.max_m, truth_max + 15.0);
  ASSERT_TRUE(report.pointing_correction_applied);
  for (const io::ManifestView& view : manifest.views) {
    ASSERT_TRUE(view.pointing_correction.has_value()) << view.name;
    // Exact RPCs: any correction is noise. Not yet < 0.1 px: a view pair that shares its tracks
    // only with each other gets up to 0.6 px (see the report of issue 8).
    EXPECT_LT(std::hypot(view.pointing_correction->col_px, view.pointing_correction->row_px), 1.0)
        << view.name;
  }
}

TEST(PrepareOptions, RejectsAnEmptyHeightRange) {
  PrepareOptions options;
  options.height_range_m = std::make_pair(10.0, 10.0);
  try {
    options.Check();
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& error) {
    EXPECT_THAT(error.what(), testing::HasSubstr("--height-range"));
  }
}

}  // namespace
}  // namespace eogs::pipeline
