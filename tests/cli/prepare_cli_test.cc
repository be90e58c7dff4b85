// `eogs prepare` as a user runs it: the manifest validates against schemas/scene.schema.json,
// the report is printed, and bad inputs exit 2 naming the file and the field, leaving no
// scene.json behind.
#include "test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace eogs::test {
namespace {

namespace fs = std::filesystem;
using testing::HasSubstr;

std::string JaxImage(const std::string& number) {
  return (Jax068Dir() / "images" / ("JAX_068_" + number + "_RGB.tif")).string();
}

TEST(PrepareCli, FourRawViewsValidate) {
  EOGS_REQUIRE_JAX068();
  TempDir dir;
  const fs::path scene = dir / "scene.json";
  const CommandResult result = RunEogs({"prepare",
                                        JaxImage("001"),
                                        JaxImage("002"),
                                        JaxImage("003"),
                                        JaxImage("016"),
                                        "-o",
                                        scene.string()});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_THAT(result.out, HasSubstr("height range:"));
  EXPECT_THAT(result.out, HasSubstr("JAX_068_016_RGB"));
  const CommandResult valid = ValidateAgainstSchema(scene, "scene.schema.json");
  EXPECT_EQ(valid.exit_code, 0) << valid.err << valid.out;
}

TEST(PrepareCli, BundleAdjustedJsonsValidate) {
  EOGS_REQUIRE_JAX068();
  TempDir dir;
  const fs::path scene = dir / "scene.json";
  std::vector<std::string> args = {"prepare"};
  for (const char* number : {"003", "004", "007", "016"}) {
    args.push_back(
        (Jax068Dir() / "rpc_ba" / (std::string("JAX_068_") + number + "_RGB.json")).string());
  }
  args.insert(args.end(), {"-o", scene.string()});
  const CommandResult result = RunEogs(args);
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_THAT(result.out, HasSubstr("off: bundle-adjusted RPCs"));
  const CommandResult valid = ValidateAgainstSchema(scene, "scene.schema.json");
  EXPECT_EQ(valid.exit_code, 0) << valid.err << valid.out;
}

TEST(PrepareCli, UserHeightRangeWithoutPointingCorrectionValidates) {
  EOGS_REQUIRE_JAX068();
  TempDir dir;
  const fs::path scene = dir / "scene.json";
  const CommandResult result = RunEogs({"prepare",
                                        JaxImage("001"),
                                        JaxImage("002"),
                                        "-o",
                                        scene.string(),
                                        "--height-range",
                                        "-30",
                                        "35",
                                        "--no-pointing-correction",
                                        "--json"});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_THAT(result.out, HasSubstr("\"method\": \"user\""));
  const CommandResult valid = ValidateAgainstSchema(scene, "scene.schema.json");
  EXPECT_EQ(valid.exit_code, 0) << valid.err << valid.out;
}

TEST(PrepareCli, MissingFileExits2AndWritesNothing) {
  TempDir dir;
  const fs::path scene = dir / "scene.json";
  const std::string missing = (dir / "nope.tif").string();
  const CommandResult result =
      RunEogs({"prepare", missing, missing, "-o", scene.string(), "--height-range", "0", "10"});
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_THAT(result.err, HasSubstr("nope.tif"));
  EXPECT_FALSE(fs::exists(scene));
}

TEST(PrepareCli, RasterWithoutRpcExits2) {
  EOGS_REQUIRE_JAX068();
  TempDir dir;
  const fs::path plain = dir / "plain.tif";
  const CommandResult made =
      RunShell("gdal_create -q -of GTiff -outsize 64 64 -bands 1 '" + plain.string() + "'");
  ASSERT_EQ(made.exit_code, 0) << made.err;
  const fs::path scene = dir / "scene.json";
  const CommandResult result = RunEogs({"prepare",
                                        plain.string(),
                                        JaxImage("002"),
                                        "-o",
                                        scene.string(),
                                        "--height-range",
                                        "0",
                                        "10"});
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_THAT(result.err, HasSubstr("plain.tif"));
  EXPECT_THAT(result.err, HasSubstr("RPC"));
  EXPECT_FALSE(fs::exists(scene));
}

TEST(PrepareCli, ViewsThatDoNotOverlapExit2) {
  EOGS_REQUIRE_JAX068();
  TempDir dir;
  // The same view with its RPC moved ~1 degree east (LONG_OFF), written as a JSON RPC.
  const fs::path moved_json = dir / "JAX_068_002_RGB.json";
  const std::string source = (Jax068Dir() / "rpc_raw" / "JAX_068_002_RGB.json").string();
  const CommandResult made = RunShell(
      "python3 -c \"import json,sys; d=json.load(open(sys.argv[1])); "
      "d['rpc']['lon_offset']+=1.0; d['img']=sys.argv[3]; json.dump(d, open(sys.argv[2],'w'))\" '" +
      source + "' '" + moved_json.string() + "' '" + JaxImage("002") + "'");
  ASSERT_EQ(made.exit_code, 0) << made.err;
  const fs::path scene = dir / "scene.json";
  const CommandResult result = RunEogs({"prepare",
                                        JaxImage("001"),
                                        moved_json.string(),
                                        JaxImage("003"),
                                        "-o",
                                        scene.string(),
                                        "--height-range",
                                        "-30",
                                        "35"});
  EXPECT_EQ(result.exit_code, 2) << result.out;
  EXPECT_THAT(result.err, HasSubstr("do not overlap"));
  EXPECT_THAT(result.err, HasSubstr("JAX_068_002_RGB"));
  EXPECT_THAT(result.err, HasSubstr("footprint"));
  EXPECT_FALSE(fs::exists(scene));
}

}  // namespace
}  // namespace eogs::test
