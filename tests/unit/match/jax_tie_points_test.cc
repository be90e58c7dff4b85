// Tie points, pointing correction and height range on the real JAX_068 views (skipped without
// the data).
#include "test_support.h"

#include "camera/local_frame.h"
#include "camera/rpc_model.h"
#include "io/image_info.h"
#include "match/height_range.h"
#include "match/pointing_correction.h"
#include "match/tie_points.h"

#include <Eigen/Cholesky>
#include <gdal.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace eogs::match {
namespace {

namespace fs = std::filesystem;

struct JaxViews {
  std::vector<std::string> names;
  std::vector<util::ImageF> images;
  std::vector<camera::RpcModel> rpcs;
};

JaxViews LoadJax(const std::string& rpc_folder) {
  GDALAllRegister();  // the binary does this in main(); the library expects it done
  JaxViews views;
  std::vector<fs::path> images;
  for (const auto& entry : fs::directory_iterator(test::Jax068Dir() / "images")) {
    if (entry.path().extension() == ".tif") images.push_back(entry.path());
  }
  std::sort(images.begin(), images.end());
  for (const fs::path& image : images) {
    const std::string stem = image.stem().string();
    io::ImageInfoOptions options;
    options.scan_pixels = false;
    std::string input = image.string();
    if (!rpc_folder.empty()) input = (test::Jax068Dir() / rpc_folder / (stem + ".json")).string();
    const io::ImageInfo info = io::ReadImageInfo(input, options);
    views.names.push_back(stem);
    views.rpcs.emplace_back(info.rpc);
    views.images.push_back(io::ReadImagePixels(info.path).dn);
  }
  return views;
}

// Measurement of the feature types (run with --gtest_also_run_disabled_tests).
TEST(JaxTiePoints, DISABLED_FeatureTypes) {
  EOGS_REQUIRE_JAX068();
  JaxViews jax = LoadJax("");
  for (FeatureType type : {FeatureType::kSift, FeatureType::kAkaze, FeatureType::kOrb}) {
    TiePointOptions options;
    options.features.type = type;
    std::vector<TiePointView> views;
    for (std::size_t v = 0; v < jax.images.size(); ++v)
      views.push_back({&jax.images[v], &jax.rpcs[v]});
    const auto start = std::chrono::steady_clock::now();
    const TiePoints tie_points = MatchTiePoints(views, options);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    int candidates = 0, verified = 0;
    for (const PairReport& pair : tie_points.pairs) {
      candidates += pair.num_descriptor_matches;
      verified += pair.num_verified;
    }
    std::printf("%s: %d candidates, %d verified, %zu tracks, %.2f s\n",
                FeatureTypeName(type).c_str(),
                candidates,
                verified,
                tie_points.tracks.size(),
                seconds);
  }
}


// JAX_068's ground height (m, ellipsoidal): where the gauge's RPC Jacobians are taken when no
// triangulated height is at hand.
constexpr double kJaxGroundHeightM = -25.0;

// The LiDAR tile's corner (UTM 17N) and extent, from truth/JAX_068_DSM.txt.
struct LidarTile {
  double easting_m = 0, northing_m = 0, size_m = 0;
};

LidarTile ReadLidarTile() {
  std::ifstream tile_file(test::Jax068Dir() / "truth" / "JAX_068_DSM.txt");
  double easting = 0, northing = 0, size = 0, resolution = 0;
  tile_file >> easting >> northing >> size >> resolution;
  return {easting, northing, size * resolution};
}

// Reference pointing correction of each raw RPC: the mean of (bundle-adjusted - raw) projections
// over a 3D grid covering the LiDAR tile (11 x 11 x 5 points, -30..35 m). On JAX_068 the
// difference is a translation: it varies by at most 0.01 px over the grid.
std::vector<Eigen::Vector2d> ReferenceCorrections(const JaxViews& raw, const JaxViews& adjusted) {
  const LidarTile tile = ReadLidarTile();
  const camera::UtmProjection utm(camera::UtmZone{17, true});
  std::vector<Eigen::Vector2d> corrections;
  for (std::size_t v = 0; v < raw.rpcs.size(); ++v) {
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    int count = 0;
    for (int i = 0; i <= 10; ++i) {
      for (int j = 0; j <= 10; ++j) {
        const Eigen::Vector2d lon_lat = utm.LonLatFromUtm(
            {tile.easting_m + tile.size_m * i / 10.0, tile.northing_m + tile.size_m * j / 10.0});
        for (int k = 0; k <= 4; ++k) {
          const Eigen::Vector3d x(lon_lat.x(), lon_lat.y(), -30.0 + 65.0 * k / 4.0);
          sum += adjusted.rpcs[v].Project(x) - raw.rpcs[v].Project(x);
          ++count;
        }
      }
    }
    corrections.push_back(sum / count);
  }
  return corrections;
}

// The one shift by which two solutions of the tie-point problem may differ: a common translation
// ΔX of the scene (its gauge), which moves view v by J_v·ΔX, J_v the view's RPC Jacobian in
// pixels per metre (east, north, up) at the tile centre. Not one image-space shift for all views:
// JAX_068's views are not all oriented alike (001 and 002 scan with their columns north and their
// rows east, the other 17 with columns east and rows south), so a scene translation moves those two
// along the other image axis. Returns J_v·ΔX per view, ΔX fitted to `differences` by least squares
// over the views whose `fitted` is true.
std::vector<Eigen::Vector2d> CommonSceneShift(const JaxViews& raw,
                                              const std::vector<Eigen::Vector2d>& differences,
                                              const std::vector<bool>& fitted,
                                              double height_m,
                                              Eigen::Vector3d* translation_m) {
  const LidarTile tile = ReadLidarTile();
  const camera::UtmProjection utm(camera::UtmZone{17, true});
  const Eigen::Vector2d lon_lat = utm.LonLatFromUtm(
      {tile.easting_m + tile.size_m / 2, tile.northing_m + tile.size_m / 2});
  const Eigen::Vector3d center(lon_lat.x(), lon_lat.y(), height_m);
  constexpr double kMetresPerDegree = 111320.0;
  const Eigen::Vector3d degrees_per_metre(
      1.0 / (kMetresPerDegree * std::cos(center.y() * M_PI / 180.0)), 1.0 / kMetresPerDegree, 1.0);
  std::vector<Eigen::Matrix<double, 2, 3>> jacobians;
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  for (std::size_t v = 0; v < raw.rpcs.size(); ++v) {
    jacobians.push_back(raw.rpcs[v].ProjectJacobian(center) * degrees_per_metre.asDiagonal());
    if (!fitted[v]) continue;
    normal += jacobians[v].transpose() * jacobians[v];
    rhs += jacobians[v].transpose() * differences[v];
  }
  *translation_m = normal.ldlt().solve(rhs);
  std::vector<Eigen::Vector2d> shifts;
  for (const auto& jacobian : jacobians) shifts.push_back(jacobian * *translation_m);
  return shifts;
}

TEST(JaxTiePoints, PointingCorrectionMatchesBundleAdjustment) {
  EOGS_REQUIRE_JAX068();
  const JaxViews raw = LoadJax("");
  const JaxViews adjusted = LoadJax("rpc_ba");
  std::vector<TiePointView> views;
  std::vector<const camera::RpcModel*> rpcs;
  for (std::size_t v = 0; v < raw.images.size(); ++v) {
    views.push_back({&raw.images[v], &raw.rpcs[v]});
    rpcs.push_back(&raw.rpcs[v]);
  }
  const auto start = std::chrono::steady_clock::now();
  const TiePoints tie_points = MatchTiePoints(views);
  const auto matched = std::chrono::steady_clock::now();
  const PointingCorrectionReport report = EstimatePointingCorrection(rpcs, tie_points);
  const auto corrected = std::chrono::steady_clock::now();
  std::printf(
      "%zu pairs, %zu tracks; matching %.1f s, correction %.2f s, %d iterations, "
      "rms %.3f -> %.3f px\n",
      tie_points.pairs.size(),
      tie_points.tracks.size(),
      std::chrono::duration<double>(matched - start).count(),
      std::chrono::duration<double>(corrected - matched).count(),
      report.iterations,
      report.rms_before_px,
      report.rms_after_px);
  std::vector<double> heights;
  for (std::size_t t = 0; t < report.tracks.lon_lat_h.size(); ++t) {
    if (report.tracks.valid(t)) heights.push_back(report.tracks.lon_lat_h[t].z());
  }
  ASSERT_FALSE(heights.empty());
  std::vector<double> sorted_heights = heights;
  std::nth_element(sorted_heights.begin(),
                   sorted_heights.begin() + sorted_heights.size() / 2,
                   sorted_heights.end());
  const double median_height_m = sorted_heights[sorted_heights.size() / 2];

  const std::vector<Eigen::Vector2d> reference = ReferenceCorrections(raw, adjusted);
  std::vector<Eigen::Vector2d> differences;
  for (std::size_t v = 0; v < reference.size(); ++v)
    differences.push_back(report.views[v].shift_px - reference[v]);
  Eigen::Vector3d translation_m;
  const std::vector<Eigen::Vector2d> common =
      CommonSceneShift(raw,
                       differences,
                       std::vector<bool>(raw.rpcs.size(), true),
                       median_height_m,
                       &translation_m);
  std::printf("common scene translation (ours - reference): %+.3f E %+.3f N %+.3f U m\n",
              translation_m.x(),
              translation_m.y(),
              translation_m.z());
  std::printf("%-16s %9s %9s %9s %9s %7s %7s %7s %7s %6s %6s\n",
              "view",
              "ours_col",
              "ours_row",
              "ref_col",
              "ref_row",
              "JdX_col",
              "JdX_row",
              "d_col",
              "d_row",
              "rms",
              "obs");
  for (std::size_t v = 0; v < reference.size(); ++v) {
    const ViewPointingCorrection& view = report.views[v];
    const Eigen::Vector2d difference = differences[v] - common[v];
    std::printf("%-16s %+9.3f %+9.3f %+9.3f %+9.3f %+7.3f %+7.3f %+7.3f %+7.3f %6.3f %6d\n",
                raw.names[v].c_str(),
                view.shift_px.x(),
                view.shift_px.y(),
                reference[v].x(),
                reference[v].y(),
                common[v].x(),
                common[v].y(),
                difference.x(),
                difference.y(),
                view.residual_rms_px,
                view.num_tie_points);
    EXPECT_TRUE(view.estimated) << raw.names[v];
    EXPECT_LT(difference.norm(), 0.5) << raw.names[v];  // issue 6: every view, 016 included
  }
  // The two solutions place the scene alike: a scene translation of decimetres, not metres.
  EXPECT_LT(translation_m.norm(), 1.0);
  const HeightRangeEstimate range = EstimateHeightRange(heights);
  std::printf("height range %.2f .. %.2f m (percentiles %.2f .. %.2f, %d points)\n",
              range.min_m,
              range.max_m,
              range.low_percentile_m,
              range.high_percentile_m,
              range.num_points);
  EXPECT_LE(range.min_m, -26.3);
  EXPECT_GE(range.max_m, 29.2);
  EXPECT_LE(range.max_m - range.min_m, 100.0);
}


// A known pointing error put into one bundle-adjusted RPC through SAMP_OFF / LINE_OFF must come
// back as the estimated correction of that view (relative to the unperturbed solution, the
// gauge's redistribution over the other views removed).
TEST(JaxTiePoints, RecoversAKnownRpcOffset) {
  EOGS_REQUIRE_JAX068();
  JaxViews jax = LoadJax("rpc_ba");
  std::vector<TiePointView> views;
  std::vector<const camera::RpcModel*> rpcs;
  for (std::size_t v = 0; v < jax.images.size(); ++v) {
    views.push_back({&jax.images[v], &jax.rpcs[v]});
    rpcs.push_back(&jax.rpcs[v]);
  }
  TiePointOptions options;
  options.partners_per_view = 4;  // fewer pairs: this test is about the estimator
  const TiePoints tie_points = MatchTiePoints(views, options);
  const PointingCorrectionReport before = EstimatePointingCorrection(rpcs, tie_points);

  constexpr int kMoved = 4;  // JAX_068_005
  camera::RpcCoefficients moved = jax.rpcs[kMoved].coefficients();
  moved.samp_off += 2.5;  // the RPC now projects 2.5 px right and 1.5 px up of the truth
  moved.line_off -= 1.5;
  const camera::RpcModel moved_rpc(moved);
  rpcs[kMoved] = &moved_rpc;
  const PointingCorrectionReport after = EstimatePointingCorrection(rpcs, tie_points);

  // The gauge may move the solution by a scene translation: fitted on the unmoved views only.
  std::vector<Eigen::Vector2d> changes;
  std::vector<bool> unmoved;
  for (std::size_t v = 0; v < rpcs.size(); ++v) {
    changes.push_back(after.views[v].shift_px - before.views[v].shift_px);
    unmoved.push_back(static_cast<int>(v) != kMoved);
  }
  Eigen::Vector3d translation_m;
  const std::vector<Eigen::Vector2d> gauge =
      CommonSceneShift(jax, changes, unmoved, kJaxGroundHeightM, &translation_m);
  const Eigen::Vector2d recovered = changes[kMoved] - gauge[kMoved];
  std::printf("recovered correction of %s: %+.3f %+.3f px (expected -2.5 +1.5)\n",
              jax.names[kMoved].c_str(),
              recovered.x(),
              recovered.y());
  // Issue 6 asks for 0.2 px; with the scene-translation gauge it comes back to 0.001 px
  // (an image-space mean over the other views left 0.10 px).
  EXPECT_NEAR(recovered.x(), -2.5, 0.05);
  EXPECT_NEAR(recovered.y(), +1.5, 0.05);
}

}  // namespace
}  // namespace eogs::match
