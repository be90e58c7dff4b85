// `eogs eval` as a user runs it on the JAX_068 data: the report (schema-valid, atomically
// written), the GeoTIFF outputs, --json, and exit code 2 with a message naming the file and the
// problem for each bad input, with no report left behind.
#include "test_support.h"

#include "io/raster_io.h"

#include <gdal_priv.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

namespace eogs::test {
namespace {

namespace fs = std::filesystem;
using testing::HasSubstr;

class GdalEnvironment : public ::testing::Environment {
 public:
  void SetUp() override { GDALAllRegister(); }
};
const auto* const kGdalEnvironment = ::testing::AddGlobalTestEnvironment(new GdalEnvironment);

class EvalCli : public ::testing::Test {
 protected:
  void SetUp() override {
    if (Jax068Dir().empty() || !fs::exists(Jax068Dir() / "truth/JAX_068_DSM.tif")) {
      GTEST_SKIP() << "JAX_068 truth not found under " << DataDir();
    }
    truth_ = (Jax068Dir() / "truth/JAX_068_DSM.tif").string();
    cls_ = (Jax068Dir() / "truth/JAX_068_CLS.tif").string();
    tree_ = (Jax068Dir() / "truth/JAX_068_tree_mask.png").string();
    s2p_ = (Jax068Dir() / "peers/s2p_6views_ba_dsm.tif").string();
    report_ = (tmp_ / "report.json").string();
  }

  // The truth with its sidecar georeferencing in UTM 17N, as a GeoTIFF in the temp folder.
  io::GeoRaster GeoTruth() const {
    io::GeoRaster truth = io::ReadGeoRaster(truth_);
    std::ifstream sidecar(Jax068Dir() / "truth/JAX_068_DSM.txt");
    double x = 0, y = 0, size = 0, res = 0;
    sidecar >> x >> y >> size >> res;
    truth.geotransform = {x, res, 0.0, y + size * res, 0.0, -res};
    truth.has_geotransform = true;
    truth.crs_wkt = io::CrsWktFromUserInput("EPSG:32617", "test");
    return truth;
  }
  std::string Write(const std::string& name, const io::GeoRaster& raster) const {
    const std::string path = (tmp_ / name).string();
    io::WriteGeoRaster(path, raster);
    return path;
  }
  CommandResult Eval(const std::string& pred, std::vector<std::string> extra = {}) const {
    std::vector<std::string> args = {
        "eval", pred, truth_, "--truth-srs", "EPSG:32617", "-o", report_};
    args.insert(args.end(), extra.begin(), extra.end());
    return RunEogs(args);
  }
  void ExpectBadInput(const CommandResult& r, const std::vector<std::string>& fragments) const {
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_THAT(r.err, HasSubstr("ERROR: eval:"));
    for (const auto& f : fragments) EXPECT_THAT(r.err, HasSubstr(f));
    EXPECT_FALSE(fs::exists(report_)) << "a report was written despite the error";
    EXPECT_FALSE(fs::exists(report_ + ".tmp"));
  }

  TempDir tmp_;
  std::string truth_, cls_, tree_, s2p_, report_;
};

TEST_F(EvalCli, S2pReportIsSchemaValidAndOutputsAreGeoreferenced) {
  const std::string err_map = (tmp_ / "diff.tif").string();
  const std::string registered = (tmp_ / "registered.tif").string();
  const auto r = Eval(
      s2p_, {"--cls", cls_, "--mask", tree_, "--error-map", err_map, "--registered", registered});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("[with_mask] (headline)"));
  EXPECT_THAT(r.out, HasSubstr("MAE 1.5"));
  const auto valid = ValidateAgainstSchema(report_, "eval_report.schema.json");
  EXPECT_EQ(valid.exit_code, 0) << valid.err << valid.out;

  std::ifstream in(report_);
  const nlohmann::json doc = nlohmann::json::parse(in);
  EXPECT_EQ(doc["schema_version"], "1.0");
  EXPECT_EQ(doc["headline"], "with_mask");
  EXPECT_NEAR(doc["scores"]["with_mask"]["metrics"]["mae_m"].get<double>(), 1.52, 0.02);
  EXPECT_NEAR(doc["scores"]["without_mask"]["metrics"]["mae_m"].get<double>(), 1.55, 0.02);
  EXPECT_EQ(doc["truth"]["georeference_source"], "sidecar");

  for (const auto& path : {err_map, registered}) {
    const io::GeoRaster out = io::ReadGeoRaster(path);
    EXPECT_EQ(out.epsg, 32617) << path;
    EXPECT_TRUE(out.has_file_nodata && std::isnan(out.file_nodata)) << path;
    EXPECT_EQ(out.width(), 512);
    EXPECT_DOUBLE_EQ(out.geotransform[0], GeoTruth().geotransform[0]);
    EXPECT_DOUBLE_EQ(out.geotransform[3], GeoTruth().geotransform[3]);
  }
  // The error map is registered − truth: its mean |e| over finite cells is the headline MAE.
  const io::GeoRaster diff = io::ReadGeoRaster(err_map);
  double sum = 0.0;
  long n = 0;
  for (const float v : diff.data.data()) {
    if (std::isfinite(v)) {
      sum += std::abs(v);
      ++n;
    }
  }
  EXPECT_NEAR(sum / n, doc["scores"]["with_mask"]["metrics"]["mae_m"].get<double>(), 1e-5);
  EXPECT_EQ(n, doc["scores"]["with_mask"]["pixels"]["scored"].get<long>());
}

TEST_F(EvalCli, JsonGoesToStdout) {
  const std::string pred = Write("truth_geo.tif", GeoTruth());
  const auto r = RunEogs({"eval", pred, truth_, "--truth-srs", "EPSG:32617", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["scores"]["without_mask"]["metrics"]["mae_m"].get<double>(), 0.0);
  EXPECT_EQ(doc["scores"]["without_mask"]["completeness"].get<double>(), 1.0);
  EXPECT_EQ(doc["prediction"]["resampled"], false);
}

TEST_F(EvalCli, NoRegisterScoresTheRawDifference) {
  io::GeoRaster raised = GeoTruth();
  for (float& v : raised.data.data()) v += 1.5f;
  const std::string pred = Write("raised.tif", raised);
  const auto raw =
      RunEogs({"eval", pred, truth_, "--truth-srs", "EPSG:32617", "--no-register", "--json"});
  ASSERT_EQ(raw.exit_code, 0) << raw.err;
  const auto raw_doc = nlohmann::json::parse(raw.out)["scores"]["without_mask"];
  EXPECT_NEAR(raw_doc["metrics"]["mae_m"].get<double>(), 1.5, 1e-5);
  EXPECT_NEAR(raw_doc["metrics"]["mean_m"].get<double>(), 1.5, 1e-5);
  EXPECT_EQ(raw_doc["registration"]["enabled"], false);
  const auto reg = RunEogs({"eval", pred, truth_, "--truth-srs", "EPSG:32617", "--json"});
  ASSERT_EQ(reg.exit_code, 0) << reg.err;
  const auto reg_doc = nlohmann::json::parse(reg.out)["scores"]["without_mask"];
  EXPECT_LT(reg_doc["metrics"]["mae_m"].get<double>(), 1e-5);
  EXPECT_NEAR(reg_doc["registration"]["vertical_offset_m"].get<double>(), -1.5, 1e-5);
}

TEST_F(EvalCli, ExcludedClassesAreRemovedFromTheTruthBeforeScoring) {
  // JAX_068's classification has no water, so a synthetic one: class 9 on the top 50 rows, where
  // the prediction is 100 m off.
  io::GeoRaster pred = GeoTruth();
  io::GeoRaster cls = GeoTruth();
  for (int r = 0; r < 512; ++r)
    for (int c = 0; c < 512; ++c) {
      cls.data.at(0, r, c) = r < 50 ? 9.0f : 6.0f;
      if (r < 50) pred.data.at(0, r, c) += 100.0f;
    }
  const std::string pred_path = Write("pred_water.tif", pred);
  const std::string cls_path = Write("cls_water.tif", cls);
  const auto with_cls = RunEogs(
      {"eval", pred_path, truth_, "--truth-srs", "EPSG:32617", "--cls", cls_path, "--json"});
  ASSERT_EQ(with_cls.exit_code, 0) << with_cls.err;
  const auto s = nlohmann::json::parse(with_cls.out)["scores"]["without_mask"];
  EXPECT_EQ(s["metrics"]["mae_m"].get<double>(), 0.0);
  EXPECT_EQ(s["pixels"]["excluded_by_classes"].get<long>(), 50 * 512);
  EXPECT_EQ(s["pixels"]["evaluated"].get<long>(), 462 * 512);
  const auto other = RunEogs({"eval",
                              pred_path,
                              truth_,
                              "--truth-srs",
                              "EPSG:32617",
                              "--cls",
                              cls_path,
                              "--water-classes",
                              "2,5",
                              "--json"});
  ASSERT_EQ(other.exit_code, 0) << other.err;
  const auto o = nlohmann::json::parse(other.out)["scores"]["without_mask"];
  EXPECT_EQ(o["pixels"]["excluded_by_classes"].get<long>(), 0);
  EXPECT_GT(o["metrics"]["mae_m"].get<double>(), 1.0);
}

TEST_F(EvalCli, SidecarIsFoundBesideTheTruthOrGivenExplicitly) {
  const std::string pred = Write("truth_geo.tif", GeoTruth());
  fs::copy_file(truth_, tmp_ / "copy_DSM.tif");
  const auto r = RunEogs({"eval",
                          pred,
                          (tmp_ / "copy_DSM.tif").string(),
                          "--truth-georef",
                          (Jax068Dir() / "truth/JAX_068_DSM.txt").string(),
                          "--truth-srs",
                          "EPSG:32617",
                          "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("\"georeference_source\": \"sidecar\""));
}

TEST_F(EvalCli, NonOverlappingExtentsAreRejected) {
  io::GeoRaster far = GeoTruth();
  far.geotransform[0] += 10000.0;
  ExpectBadInput(Eval(Write("far.tif", far)), {"does not overlap", "far.tif"});
}

TEST_F(EvalCli, TruthWithoutGeoreferencingOrSidecarIsRejected) {
  const std::string pred = Write("truth_geo.tif", GeoTruth());
  const std::string bare = (tmp_ / "bare_DSM.tif").string();
  fs::copy_file(truth_, bare);
  const auto r = RunEogs({"eval", pred, bare, "-o", report_});
  ExpectBadInput(r, {"bare_DSM.tif", "has no georeferencing", "--truth-georef"});
}

TEST_F(EvalCli, TruthWithoutCrsAgainstAPredictionWithOneNeedsTruthSrs) {
  const auto r = RunEogs({"eval", s2p_, truth_, "-o", report_});
  ExpectBadInput(r, {"has no CRS", "--truth-srs", "JAX_068_DSM.tif"});
}

TEST_F(EvalCli, MaskOfTheWrongSizeIsRejected) {
  io::GeoRaster small;
  small.data = util::ImageF(1, 100, 100, 1.0f);
  const std::string mask = Write("small_mask.tif", small);
  ExpectBadInput(Eval(Write("truth_geo.tif", GeoTruth()), {"--mask", mask}),
                 {"small_mask.tif", "100x100", "512x512", "--mask"});
}

TEST_F(EvalCli, AllNaNPredictionIsRejected) {
  io::GeoRaster empty = GeoTruth();
  for (float& v : empty.data.data()) v = std::numeric_limits<float>::quiet_NaN();
  ExpectBadInput(Eval(Write("all_nan.tif", empty)), {"all_nan.tif", "has no valid height"});
}

TEST_F(EvalCli, PredictionInDegreesWithoutCrsIsRejected) {
  io::GeoRaster degrees = GeoTruth();
  degrees.crs_wkt.clear();
  degrees.geotransform = {-81.66509, 5.2e-6, 0.0, 30.34997, 0.0, -5.2e-6};
  ExpectBadInput(Eval(Write("degrees.tif", degrees)), {"degrees.tif", "looks like degrees"});
}

TEST_F(EvalCli, DegreesLabelledAsUtmAreRejectedWithAHint) {
  io::GeoRaster degrees = GeoTruth();  // keeps EPSG:32617
  degrees.geotransform = {-81.66509, 5.2e-6, 0.0, 30.34997, 0.0, -5.2e-6};
  ExpectBadInput(Eval(Write("utm_degrees.tif", degrees)),
                 {"utm_degrees.tif", "does not overlap", "look like degrees"});
}

TEST_F(EvalCli, MetresLabelledAsGeographicAreRejected) {
  io::GeoRaster wrong = GeoTruth();
  wrong.crs_wkt = io::CrsWktFromUserInput("EPSG:4326", "test");
  ExpectBadInput(Eval(Write("metres_as_degrees.tif", wrong)),
                 {"metres_as_degrees.tif", "is not in degrees"});
}

TEST_F(EvalCli, MissingOutputFolderIsRejectedBeforeAnythingIsWritten) {
  const std::string pred = Write("truth_geo.tif", GeoTruth());
  const std::string diff = (tmp_ / "no_such" / "diff.tif").string();
  const auto r = Eval(pred, {"--error-map", diff});
  ExpectBadInput(r, {"--error-map", "does not exist"});
}

}  // namespace
}  // namespace eogs::test
