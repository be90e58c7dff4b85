// The documents and rasters a short real pipeline writes, checked as other tools read them:
// `eogs train` on a cropped JAX_068 scene, then `eogs dsm`; train_report.json and cameras.json
// against their schemas, the DSM's sidecar against run_metadata, and the DSM as a valid COG
// with CRS, NaN nodata, unit, statistics and a description (gdalinfo, GDAL's COG validator).
#include "jax_manifest.h"
#include "test_support.h"

#include <gdal.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>

namespace eogs::test {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

TEST(ProductsCli, TrainAndDsmDocumentsValidateAndTheDsmIsAValidCog) {
  if (Jax068Dir().empty()) GTEST_SKIP() << "JAX_068 data not found under " << DataDir();
  GDALAllRegister();
  TempDir tmp;
  train::testing::MakeCroppedJaxManifest(Jax068Dir(), tmp / "scene", 64, 2, 12.0);
  const fs::path run = tmp / "run";
  const CommandResult trained = RunEogs({"train",
                                         (tmp / "scene/scene.json").string(),
                                         "-o",
                                         run.string(),
                                         "--iterations",
                                         "3",
                                         "--threads",
                                         "2",
                                         "-q"});
  ASSERT_EQ(trained.exit_code, 0) << trained.err;
  for (const auto& [file, schema] : {std::pair{"train_report.json", "train_report.schema.json"},
                                     std::pair{"cameras.json", "cameras.schema.json"},
                                     std::pair{"train_log.jsonl", "train_log.schema.json"}}) {
    const CommandResult valid = ValidateAgainstSchema(run / file, schema);
    EXPECT_EQ(valid.exit_code, 0) << file << ": " << valid.err;
  }

  const fs::path dsm = tmp / "dsm.tif";
  const CommandResult made =
      RunEogs({"dsm", run.string(), "-o", dsm.string(), "--cell-size", "0.5", "-q"});
  ASSERT_EQ(made.exit_code, 0) << made.err;
  const CommandResult sidecar =
      ValidateAgainstSchema(dsm.string() + ".json", "run_metadata.schema.json");
  EXPECT_EQ(sidecar.exit_code, 0) << sidecar.err;
  const CommandResult cog =
      RunShell(DebianPython().string() +
               " -m osgeo_utils.samples.validate_cloud_optimized_geotiff '" + dsm.string() + "'");
  EXPECT_EQ(cog.exit_code, 0) << cog.out << cog.err;
  EXPECT_THAT(cog.out, HasSubstr("is a valid cloud optimized GeoTIFF"));
  const CommandResult info = RunShell("gdalinfo -json '" + dsm.string() + "'");
  ASSERT_EQ(info.exit_code, 0) << info.err;
  const auto doc = nlohmann::json::parse(info.out);
  EXPECT_THAT(doc["coordinateSystem"]["wkt"].get<std::string>(), HasSubstr("32617"));
  const auto& band = doc["bands"][0];
  EXPECT_EQ(band["noDataValue"], "NaN");
  EXPECT_EQ(band["unit"], "metre");
  EXPECT_FALSE(band["description"].get<std::string>().empty());
  EXPECT_TRUE(band["metadata"][""].contains("STATISTICS_MINIMUM")) << info.out;
}

}  // namespace
}  // namespace eogs::test
