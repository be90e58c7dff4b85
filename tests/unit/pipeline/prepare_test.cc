// PrepareScene on the real JAX_068 views (skipped without the data): affine-fit residuals, the
// estimated height range against the LiDAR's, the split, and option checks.
#include "pipeline/prepare.h"

#include "test_support.h"

#include "util/error.h"

#include <gdal.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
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

// LiDAR range of the tile (issue 2): the estimate must contain it and be at most 80 m wide.
constexpr double kLidarMinM = -26.3;
constexpr double kLidarMaxM = 29.2;

void ExpectSceneAcceptance(const io::SceneManifest& manifest) {
  EXPECT_EQ(manifest.frame.epsg, 32617);
  EXPECT_EQ(manifest.height_range.method, "tie_points");
  EXPECT_LE(manifest.height_range.min_m, kLidarMinM);
  EXPECT_GE(manifest.height_range.max_m, kLidarMaxM);
  EXPECT_LE(manifest.height_range.max_m - manifest.height_range.min_m, 80.0);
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
