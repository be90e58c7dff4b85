// eval/dsm_evaluation: the protocol on synthetic grids (masks before registration, clipping,
// completeness) and the acceptance cases of issue 4 on the real JAX_068 truth: truth vs itself,
// a shifted and raised truth, a flat DSM, the truth through EPSG:4326, and the s2p peer DSM.
#include "eval/dsm_evaluation.h"

#include "test_support.h"

#include "eval/eval_report.h"
#include "io/raster_io.h"
#include "util/error.h"

#include <gdal_priv.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <vector>

namespace eogs::eval {
namespace {

namespace fs = std::filesystem;
using testing::HasSubstr;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

class GdalEnvironment : public ::testing::Environment {
 public:
  void SetUp() override { GDALAllRegister(); }
};
const auto* const kGdalEnvironment = ::testing::AddGlobalTestEnvironment(new GdalEnvironment);

// ---- synthetic ----

util::ImageF Ramp(int height, int width) {
  util::ImageF image(1, height, width);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      image.at(0, y, x) = static_cast<float>(std::sin(x * 0.3) * 5 + std::cos(y * 0.2) * 4 +
                                             ((x / 7 + y / 5) % 3) * 3);
  return image;
}

TEST(ScoreOnTruthGrid, CompletenessCountsPredictionHolesBeforeRegistration) {
  const util::ImageF truth = Ramp(60, 60);
  util::ImageF pred = truth;
  for (int x = 0; x < 60; ++x) pred.at(0, 0, x) = kNaN;  // one row of 60 missing
  EvalOptions options;
  options.register_dsm = false;
  const DsmScore s = ScoreOnTruthGrid(truth, pred, options);
  EXPECT_EQ(s.pixels.evaluated, 3600);
  EXPECT_EQ(s.pixels.prediction_valid, 3540);
  EXPECT_DOUBLE_EQ(s.completeness, 3540.0 / 3600.0);
  EXPECT_DOUBLE_EQ(s.errors.mae_m, 0.0);
}

TEST(ScoreOnTruthGrid, ClipsToTheTruthRangePlusMargin) {
  const util::ImageF truth = Ramp(40, 40);
  const auto [lo, hi] = std::minmax_element(truth.data().begin(), truth.data().end());
  util::ImageF pred = truth;
  pred.at(0, 5, 5) = 1e4f;  // a spike
  EvalOptions options;
  options.register_dsm = false;
  const DsmScore s = ScoreOnTruthGrid(truth, pred, options);
  EXPECT_NEAR(s.registered.at(0, 5, 5), *hi + 10.0, 1e-4);
  EXPECT_NEAR(s.errors.max_abs_m, *hi + 10.0 - truth.at(0, 5, 5), 1e-4);
  EXPECT_GT(*hi, *lo);
}

TEST(ScoreOnTruthGrid, RecoversShiftAndOffsetAndSignedErrorConvention) {
  const util::ImageF truth = Ramp(90, 90);
  util::ImageF pred = ApplyShift(truth, PixelShift{-2, 1});  // content 2 right, 1 up
  for (float& v : pred.data()) v += 0.75f;
  const DsmScore s = ScoreOnTruthGrid(truth, pred, EvalOptions{});
  EXPECT_EQ(s.registration.shift.dx, 2);
  EXPECT_EQ(s.registration.shift.dy, -1);
  EXPECT_NEAR(s.registration.vertical_offset_m, -0.75, 1e-5);
  EXPECT_LT(s.errors.mae_m, 1e-5);
  // Without registration the 0.75 m bias shows in the signed mean.
  EvalOptions off;
  off.register_dsm = false;
  const DsmScore raw = ScoreOnTruthGrid(truth, ApplyShift(pred, PixelShift{2, -1}), off);
  EXPECT_NEAR(raw.errors.mean_m, 0.75, 1e-5);
}

TEST(ScoreOnTruthGrid, FullyMaskedTruthIsInputError) {
  const util::ImageF truth(1, 10, 10, kNaN);
  EXPECT_THROW(ScoreOnTruthGrid(truth, Ramp(10, 10), EvalOptions{}), InputError);
}

TEST(Dfc2019Georef, ParsesTheFourNumbersAndRejectsOthers) {
  test::TempDir tmp;
  {
    std::ofstream(tmp / "ok.txt") << "436078.995946\n3357495.999923\n512.000000\n0.500000\n";
    std::ofstream(tmp / "three.txt") << "1 2 3\n";
    std::ofstream(tmp / "text.txt") << "1 2 x 4\n";
  }
  const Dfc2019Georef g = ReadDfc2019Georef((tmp / "ok.txt").string());
  EXPECT_EQ(g.size_px, 512);
  const auto gt = g.Geotransform();
  EXPECT_DOUBLE_EQ(gt[0], 436078.995946);
  EXPECT_DOUBLE_EQ(gt[3], 3357495.999923 + 256.0);  // top edge = lower-left + size * res
  EXPECT_DOUBLE_EQ(gt[5], -0.5);
  try {
    ReadDfc2019Georef((tmp / "three.txt").string());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("holds 3 numbers; expected 4"));
  }
  EXPECT_THROW(ReadDfc2019Georef((tmp / "text.txt").string()), InputError);
}

TEST(EvalOptions, CheckNamesTheField) {
  EvalOptions options;
  options.clip_margin_m = -1;
  try {
    options.Check();
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("clip_margin_m=-1"));
  }
}

// ---- JAX_068 acceptance ----

struct Jax {
  fs::path dir;
  std::string truth() const { return (dir / "truth/JAX_068_DSM.tif").string(); }
  std::string cls() const { return (dir / "truth/JAX_068_CLS.tif").string(); }
  std::string tree() const { return (dir / "truth/JAX_068_tree_mask.png").string(); }
  std::string s2p() const { return (dir / "peers/s2p_6views_ba_dsm.tif").string(); }
};

// The LiDAR truth with its sidecar georeferencing and UTM 17N.
io::GeoRaster GeoreferencedTruth(const Jax& jax) {
  io::GeoRaster truth = io::ReadGeoRaster(jax.truth());
  truth.geotransform =
      ReadDfc2019Georef((jax.dir / "truth/JAX_068_DSM.txt").string()).Geotransform();
  truth.has_geotransform = true;
  truth.crs_wkt = io::CrsWktFromUserInput("EPSG:32617", "test");
  return truth;
}

EvalInputs JaxInputs(const Jax& jax, const std::string& prediction, bool water, bool tree) {
  EvalInputs in;
  in.prediction_path = prediction;
  in.truth_path = jax.truth();
  in.truth_crs = "EPSG:32617";
  if (water) in.classification_path = jax.cls();
  if (tree) in.mask_path = jax.tree();
  return in;
}

class JaxEval : public ::testing::Test {
 protected:
  void SetUp() override {
    if (test::Jax068Dir().empty() || !fs::exists(test::Jax068Dir() / "truth/JAX_068_DSM.tif")) {
      GTEST_SKIP() << "JAX_068 truth not found under " << test::DataDir();
    }
    jax_.dir = test::Jax068Dir();
  }
  Jax jax_;
  test::TempDir tmp_;
};

TEST_F(JaxEval, TruthAgainstItselfIsPerfect) {
  const std::string pred = (tmp_ / "truth_geo.tif").string();
  io::WriteGeoRaster(pred, GeoreferencedTruth(jax_));
  const EvalReport report = EvaluateDsm(JaxInputs(jax_, pred, true, false), EvalOptions{});
  ASSERT_EQ(report.scores.size(), 1u);
  const DsmScore& s = report.headline();
  EXPECT_EQ(report.truth_georef_source, "sidecar");
  EXPECT_EQ(s.errors.mae_m, 0.0);
  EXPECT_EQ(s.completeness, 1.0);
  EXPECT_EQ(s.registration.shift.dx, 0);
  EXPECT_EQ(s.registration.shift.dy, 0);
  EXPECT_EQ(s.registration.vertical_offset_m, 0.0);
  EXPECT_EQ(s.pixels.scored, 512 * 512);
}

TEST_F(JaxEval, ShiftedAndRaisedTruthIsRegisteredExactly) {
  io::GeoRaster shifted = GeoreferencedTruth(jax_);
  const util::ImageF original = shifted.data;
  // Content moved 3 columns right (east) and 2 rows up (north), then raised by 1.5 m.
  for (int r = 0; r < 512; ++r)
    for (int c = 0; c < 512; ++c) {
      const int src_r = r + 2, src_c = c - 3;
      shifted.data.at(0, r, c) =
          (src_r < 512 && src_c >= 0) ? original.at(0, src_r, src_c) + 1.5f : kNaN;
    }
  const std::string pred = (tmp_ / "shifted.tif").string();
  io::WriteGeoRaster(pred, shifted);
  const EvalReport report = EvaluateDsm(JaxInputs(jax_, pred, true, false), EvalOptions{});
  const DsmScore& s = report.headline();
  EXPECT_EQ(s.registration.shift.dx, 3);
  EXPECT_EQ(s.registration.shift.dy, -2);
  EXPECT_DOUBLE_EQ(s.registration.shift_east_m, 1.5);
  EXPECT_DOUBLE_EQ(s.registration.shift_north_m, 1.0);
  EXPECT_NEAR(s.registration.vertical_offset_m, -1.5, 1e-5);
  EXPECT_LT(s.errors.mae_m, 1e-6);
  EXPECT_EQ(s.registration.pyramid_levels, 3);
  EXPECT_NEAR(s.completeness, (510.0 * 509.0) / (512.0 * 512.0), 1e-12);
}

TEST_F(JaxEval, FlatDsmAtTheMedianHeight) {
  io::GeoRaster flat = GeoreferencedTruth(jax_);
  std::vector<float> heights = flat.data.data();
  std::nth_element(heights.begin(), heights.begin() + heights.size() / 2, heights.end());
  std::fill(flat.data.data().begin(), flat.data.data().end(), heights[heights.size() / 2]);
  const std::string pred = (tmp_ / "flat.tif").string();
  io::WriteGeoRaster(pred, flat);
  const EvalReport water = EvaluateDsm(JaxInputs(jax_, pred, true, false), EvalOptions{});
  EXPECT_NEAR(water.headline().errors.mae_m, 7.97, 0.01);
  const EvalReport both = EvaluateDsm(JaxInputs(jax_, pred, true, true), EvalOptions{});
  ASSERT_EQ(both.scores.size(), 2u);
  EXPECT_NEAR(both.scores[0].errors.mae_m, 7.97, 0.01);
  EXPECT_NEAR(both.headline().errors.mae_m, 8.22, 0.01);
  EXPECT_EQ(both.headline().name, "with_mask");
  EXPECT_GT(both.headline().pixels.excluded_by_mask, 0);
}

TEST_F(JaxEval, TruthReprojectedToDegreesWithNearestNeighbour) {
  const std::string utm = (tmp_ / "truth_utm.tif").string();
  const std::string wgs84 = (tmp_ / "truth_4326.tif").string();
  io::WriteGeoRaster(utm, GeoreferencedTruth(jax_));
  const auto warp =
      test::RunShell("gdalwarp -q -t_srs EPSG:4326 -r near '" + utm + "' '" + wgs84 + "'");
  ASSERT_EQ(warp.exit_code, 0) << warp.err;
  const EvalReport report = EvaluateDsm(JaxInputs(jax_, wgs84, true, false), EvalOptions{});
  const DsmScore& s = report.headline();
  EXPECT_TRUE(report.prediction_resampled);
  EXPECT_LE(s.errors.mae_m, 0.2);
  EXPECT_GE(s.completeness, 0.99);
  EXPECT_EQ(s.registration.shift.dx, 0);
  EXPECT_EQ(s.registration.shift.dy, 0);
}

// The data README: s2p (6 views, bundle-adjusted RPC) scores MAE 1.52 m with the water and tree
// masks over ~79 % of the grid, 1.55 m without the tree mask.
TEST_F(JaxEval, S2pPeerDsmMatchesThePublishedProtocolNumbers) {
  if (!fs::exists(jax_.s2p())) GTEST_SKIP() << "s2p peer DSM not found: " << jax_.s2p();
  const EvalReport report = EvaluateDsm(JaxInputs(jax_, jax_.s2p(), true, true), EvalOptions{});
  ASSERT_EQ(report.scores.size(), 2u);
  EXPECT_NEAR(report.scores[1].errors.mae_m, 1.52, 0.02);
  EXPECT_NEAR(report.scores[0].errors.mae_m, 1.55, 0.02);
  const double coverage = static_cast<double>(report.scores[0].pixels.scored) /
                          static_cast<double>(report.scores[0].pixels.grid);
  EXPECT_NEAR(coverage, 0.79, 0.01);
}

}  // namespace
}  // namespace eogs::eval
