// The GDAL conventions every command shares, as a user meets them: --help and --json-usage of
// every command, usage errors (exit 2, one ERROR line naming the command's help, no trace),
// --overwrite, -of / -co, --config, and the layout and metadata of the rasters written
// (statistics, nodata, units, overviews, COG validity by GDAL's own validator).
#include "test_support.h"

#include "io/raster_io.h"

#include <gdal.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

namespace eogs::test {
namespace {

namespace fs = std::filesystem;
using testing::HasSubstr;
using testing::Not;

const std::vector<std::string> kCommands = {"run",
                                            "info",
                                            "prepare",
                                            "train",
                                            "render",
                                            "dsm",
                                            "mesh",
                                            "eval",
                                            "synth",
                                            "bench",
                                            "version"};
// Commands that write files, with arguments that would be valid up to the inputs' content.
const std::vector<std::string> kWritingCommands = {
    "info", "prepare", "render", "dsm", "eval", "synth"};

std::string Slurp(const fs::path& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void ExpectNoTrace(const CommandResult& r) {
  EXPECT_THAT(r.err, Not(HasSubstr("terminate")));
  EXPECT_THAT(r.err, Not(HasSubstr("what()")));
  EXPECT_THAT(r.err, Not(HasSubstr("Aborted")));
}

TEST(ConventionsCli, EveryCommandHasHelpWithTheSharedOptions) {
  for (const std::string& command : kCommands) {
    const auto r = RunEogs({command, "--help"});
    EXPECT_EQ(r.exit_code, 0) << command;
    EXPECT_THAT(r.out, HasSubstr("eogs " + command)) << command;
    for (const char* option : {"--quiet", "--progress", "--config", "--json-usage", "--threads"}) {
      EXPECT_THAT(r.out, HasSubstr(option)) << command << " --help lacks " << option;
    }
  }
  for (const std::string& command : kWritingCommands) {
    EXPECT_THAT(RunEogs({command, "--help"}).out, HasSubstr("--overwrite")) << command;
  }
  for (const std::string command : {"eval", "dsm", "render"}) {
    EXPECT_THAT(RunEogs({command, "--help"}).out, HasSubstr("--co")) << command;
  }
}

TEST(ConventionsCli, JsonUsageOfEveryCommandValidatesAndMatchesHelp) {
  TempDir dir;
  for (const std::string& command : kCommands) {
    // Required arguments are not needed to ask for the usage.
    const auto r = RunEogs({command, "--json-usage"});
    ASSERT_EQ(r.exit_code, 0) << command << ": " << r.err;
    const fs::path path = dir / (command + ".json");
    std::ofstream(path) << r.out;
    const auto valid = ValidateAgainstSchema(path, "json_usage.schema.json");
    EXPECT_EQ(valid.exit_code, 0) << command << ": " << valid.err;
    const auto usage = nlohmann::json::parse(r.out);
    EXPECT_EQ(usage["command"], command);
    const std::string help = RunEogs({command, "--help"}).out;
    for (const auto& argument : usage["arguments"]) {
      EXPECT_THAT(help, HasSubstr(argument["name"].get<std::string>())) << command;
    }
  }
  const auto eval = nlohmann::json::parse(RunEogs({"eval", "--json-usage"}).out);
  std::map<std::string, nlohmann::json> by_name;
  for (const auto& argument : eval["arguments"]) by_name[argument["name"]] = argument;
  EXPECT_EQ(by_name["PRED"]["kind"], "positional");
  EXPECT_EQ(by_name["PRED"]["required"], true);
  EXPECT_EQ(by_name["--of"]["default"], "COG");
  EXPECT_EQ(by_name["--overwrite"]["kind"], "flag");
  EXPECT_EQ(by_name["--co"]["repeatable"], true);
  EXPECT_EQ(by_name["--resampling"]["default"], "bilinear");

  const auto all = RunEogs({"--json-usage"});
  ASSERT_EQ(all.exit_code, 0);
  std::ofstream(dir / "all.json") << all.out;
  EXPECT_EQ(ValidateAgainstSchema(dir / "all.json", "json_usage.schema.json").exit_code, 0);
  EXPECT_EQ(nlohmann::json::parse(all.out)["commands"].size(), kCommands.size());
}

TEST(ConventionsCli, WrongArgumentsAreUsageErrorsNamingTheCommandsHelp) {
  for (const std::string& command : kCommands) {
    const auto r = RunEogs({command, "--no-such-option"});
    EXPECT_EQ(r.exit_code, 2) << command;
    EXPECT_THAT(r.err, HasSubstr("ERROR:")) << command;
    EXPECT_THAT(r.err, HasSubstr("eogs " + command + " --help")) << command;
    ExpectNoTrace(r);
  }
  for (const std::string command : {"eval", "dsm", "prepare", "render", "synth", "info"}) {
    const auto r = RunEogs({command});  // required arguments missing
    EXPECT_EQ(r.exit_code, 2) << command;
    EXPECT_THAT(r.err, HasSubstr("required")) << command << ": " << r.err;
    ExpectNoTrace(r);
  }
  const auto bad_number = RunEogs({"dsm", "run", "-o", "x.tif", "--cell-size", "half"});
  EXPECT_EQ(bad_number.exit_code, 2);
  EXPECT_THAT(bad_number.err, HasSubstr("--cell-size"));
  const auto bad_threads = RunEogs({"dsm", "run", "-o", "x.tif", "--threads", "-1"});
  EXPECT_EQ(bad_threads.exit_code, 2);
  EXPECT_THAT(bad_threads.err, HasSubstr("--threads"));
  const auto bad_format = RunEogs({"eval", "a.tif", "b.tif", "-of", "PNG"});
  EXPECT_EQ(bad_format.exit_code, 2);
  EXPECT_THAT(bad_format.err, HasSubstr("--of"));
}

TEST(ConventionsCli, ExistingOutputsAreRefusedWithoutOverwrite) {
  TempDir dir;
  const std::string taken = (dir / "taken").string();
  std::ofstream(taken) << "precious";
  fs::create_directory(dir / "full");
  std::ofstream(dir / "full" / "file") << "x";
  const std::string missing = (dir / "missing.tif").string();
  const std::vector<std::vector<std::string>> cases = {
      {"eval", missing, missing, "-o", taken},
      {"eval", missing, missing, "--error-map", taken},
      {"eval", missing, missing, "--registered", taken},
      {"prepare", missing, "-o", taken},
      {"info", missing, "-o", taken},
      {"dsm", (dir / "run").string(), "-o", taken},
      {"synth", "-o", (dir / "full").string()},
  };
  for (const auto& args : cases) {
    const auto r = RunEogs(args);
    EXPECT_EQ(r.exit_code, 2) << args[0] << ": " << r.err;
    EXPECT_THAT(r.err, HasSubstr("--overwrite")) << args[0];
    EXPECT_THAT(r.err, HasSubstr(args[0] + ":")) << args[0];
    ExpectNoTrace(r);
  }
  EXPECT_EQ(Slurp(taken), "precious");
  // With --overwrite the same eval gets past the output check and fails on its input instead.
  const auto r = RunEogs({"eval", missing, missing, "-o", taken, "--overwrite"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("missing.tif"));
  EXPECT_THAT(r.err, Not(HasSubstr("--overwrite")));
}

TEST(ConventionsCli, UnknownCreationOptionOrBadConfigIsExitTwo) {
  TempDir dir;
  const std::string missing = (dir / "missing.tif").string();
  const auto co = RunEogs({"eval",
                           missing,
                           missing,
                           "--error-map",
                           (dir / "e.tif").string(),
                           "-co",
                           "NO_SUCH_OPTION=1"});
  EXPECT_EQ(co.exit_code, 2);
  EXPECT_THAT(co.err, HasSubstr("NO_SUCH_OPTION"));
  EXPECT_THAT(co.err, HasSubstr("COG"));
  const auto not_key_value = RunEogs({"eval", missing, missing, "-co", "COMPRESS"});
  EXPECT_EQ(not_key_value.exit_code, 2);
  EXPECT_THAT(not_key_value.err, HasSubstr("KEY=VALUE"));
  const auto config = RunEogs({"--config", "BAD KEY", "1", "eval", missing, missing});
  EXPECT_EQ(config.exit_code, 2);
  EXPECT_THAT(config.err, HasSubstr("--config"));
  EXPECT_FALSE(fs::exists(dir / "e.tif"));
}

// The eval outputs and a DSM-like raster on JAX_068 (the s2p peer DSM against the LiDAR).
class JaxRasterOutputs : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { GDALAllRegister(); }
  void SetUp() override {
    if (Jax068Dir().empty()) GTEST_SKIP() << "JAX_068 data not found under " << DataDir();
    jax_ = Jax068Dir();
  }
  std::vector<std::string> EvalArgs(const std::vector<std::string>& extra) const {
    std::vector<std::string> args = {"eval",
                                     (jax_ / "peers/s2p_6views_ba_dsm.tif").string(),
                                     (jax_ / "truth/JAX_068_DSM.tif").string(),
                                     "--truth-srs",
                                     "EPSG:32617",
                                     "-q"};
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  }
  CommandResult ValidateCog(const fs::path& path) const {
    return RunShell(DebianPython().string() +
                    " -m osgeo_utils.samples.validate_cloud_optimized_geotiff '" + path.string() +
                    "'");
  }
  fs::path jax_;
  TempDir dir_;
};

TEST_F(JaxRasterOutputs, DefaultCogIsValidWithStatisticsNodataUnitsAndOverviews) {
  const fs::path error_map = dir_ / "error_map.tif";
  const fs::path registered = dir_ / "registered.tif";
  const auto r =
      RunEogs(EvalArgs({"--error-map", error_map.string(), "--registered", registered.string()}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const fs::path& path : {error_map, registered}) {
    const auto cog = ValidateCog(path);
    EXPECT_EQ(cog.exit_code, 0) << path << ": " << cog.out << cog.err;
    EXPECT_THAT(cog.out, HasSubstr("is a valid cloud optimized GeoTIFF"));
    // Statistics come from the file itself (no .aux.xml): gdalinfo without -stats shows them.
    EXPECT_FALSE(fs::exists(path.string() + ".aux.xml"));
    const auto info = RunShell("gdalinfo -json '" + path.string() + "'");
    ASSERT_EQ(info.exit_code, 0) << info.err;
    const auto doc = nlohmann::json::parse(info.out);
    const auto& band = doc["bands"][0];
    EXPECT_EQ(band["type"], "Float32");
    EXPECT_EQ(band["noDataValue"], "NaN");
    EXPECT_EQ(band["unit"], "metre");
    EXPECT_FALSE(band["description"].get<std::string>().empty());
    ASSERT_TRUE(band["metadata"][""].contains("STATISTICS_MEAN")) << info.out;
    EXPECT_TRUE(band["metadata"][""].contains("STATISTICS_STDDEV"));
    ASSERT_TRUE(band.contains("overviews")) << "a 512 x 512 raster gets one overview";
    EXPECT_EQ(band["overviews"][0]["size"], nlohmann::json::array({256, 256}));
    EXPECT_THAT(doc["coordinateSystem"]["wkt"].get<std::string>(), HasSubstr("32617"));
  }
  // The error map's statistics are those of the NaN-excluded cells, exactly.
  const io::GeoRaster errors = io::ReadGeoRaster(error_map.string());
  double sum = 0.0;
  long count = 0;
  for (float e : errors.data.data())
    if (std::isfinite(e)) sum += e, ++count;
  const auto doc =
      nlohmann::json::parse(RunShell("gdalinfo -json '" + error_map.string() + "'").out);
  EXPECT_NEAR(std::stod(doc["bands"][0]["metadata"][""]["STATISTICS_MEAN"].get<std::string>()),
              sum / count,
              1e-4);
}

TEST_F(JaxRasterOutputs, GtiffAndCreationOptionsAreHonoured) {
  const fs::path error_map = dir_ / "error_map.tif";
  const auto r = RunEogs(EvalArgs({"--error-map",
                                   error_map.string(),
                                   "-of",
                                   "GTiff",
                                   "-co",
                                   "COMPRESS=LZW",
                                   "-co",
                                   "BLOCKXSIZE=128",
                                   "-co",
                                   "BLOCKYSIZE=128"}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto doc =
      nlohmann::json::parse(RunShell("gdalinfo -json '" + error_map.string() + "'").out);
  EXPECT_EQ(doc["metadata"]["IMAGE_STRUCTURE"]["COMPRESSION"], "LZW");
  EXPECT_EQ(doc["bands"][0]["block"], nlohmann::json::array({128, 128}));
  EXPECT_FALSE(doc["bands"][0].contains("overviews"));
  // Written by the GTiff driver, not the COG one (which marks its files LAYOUT=COG).
  EXPECT_FALSE(doc["metadata"]["IMAGE_STRUCTURE"].contains("LAYOUT"));
}

TEST_F(JaxRasterOutputs, ConfigReachesGdalBeforeTheDriversRegister) {
  // Without the GTiff driver GDAL cannot open the truth: the option was set and applied.
  const auto r = RunEogs({"--config",
                          "GDAL_SKIP",
                          "GTiff",
                          "eval",
                          (jax_ / "peers/s2p_6views_ba_dsm.tif").string(),
                          (jax_ / "truth/JAX_068_DSM.tif").string(),
                          "--truth-srs",
                          "EPSG:32617"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("cannot open"));
  const auto ok = RunEogs(EvalArgs({"--config", "GDAL_CACHEMAX", "64", "--json"}));
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
}

}  // namespace
}  // namespace eogs::test
