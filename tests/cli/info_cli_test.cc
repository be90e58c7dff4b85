// `eogs info` as a user runs it: --json on every JAX_068 view matches GDAL's RPC and the JSON's
// sun angles; every bad input exits 2 with one message naming the file and the field.
#include "../unit/io/gdal_reference.h"
#include "test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace eogs::test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::HasSubstr;
using testing::Not;

void ExpectRpcJsonEqualsGdal(const json& rpc, const GDALRPCInfoV2& gdal) {
  EXPECT_EQ(rpc["line_off"].get<double>(), gdal.dfLINE_OFF);
  EXPECT_EQ(rpc["samp_off"].get<double>(), gdal.dfSAMP_OFF);
  EXPECT_EQ(rpc["lat_off"].get<double>(), gdal.dfLAT_OFF);
  EXPECT_EQ(rpc["long_off"].get<double>(), gdal.dfLONG_OFF);
  EXPECT_EQ(rpc["height_off"].get<double>(), gdal.dfHEIGHT_OFF);
  EXPECT_EQ(rpc["line_scale"].get<double>(), gdal.dfLINE_SCALE);
  EXPECT_EQ(rpc["samp_scale"].get<double>(), gdal.dfSAMP_SCALE);
  EXPECT_EQ(rpc["lat_scale"].get<double>(), gdal.dfLAT_SCALE);
  EXPECT_EQ(rpc["long_scale"].get<double>(), gdal.dfLONG_SCALE);
  EXPECT_EQ(rpc["height_scale"].get<double>(), gdal.dfHEIGHT_SCALE);
  for (int i = 0; i < 20; ++i) {
    EXPECT_EQ(rpc["line_num_coeff"][i].get<double>(), gdal.adfLINE_NUM_COEFF[i]) << i;
    EXPECT_EQ(rpc["line_den_coeff"][i].get<double>(), gdal.adfLINE_DEN_COEFF[i]) << i;
    EXPECT_EQ(rpc["samp_num_coeff"][i].get<double>(), gdal.adfSAMP_NUM_COEFF[i]) << i;
    EXPECT_EQ(rpc["samp_den_coeff"][i].get<double>(), gdal.adfSAMP_DEN_COEFF[i]) << i;
  }
}

TEST(InfoCli, JsonOnAllJax068ViewsMatchesGdalAndJsonSun) {
  EOGS_REQUIRE_JAX068();
  std::vector<std::string> args = {"info", "--json"};
  std::vector<fs::path> tiffs;
  for (const auto& e : fs::directory_iterator(Jax068Dir() / "images")) {
    if (e.path().extension() == ".tif") tiffs.push_back(e.path());
  }
  std::sort(tiffs.begin(), tiffs.end());
  ASSERT_EQ(tiffs.size(), 19u);
  for (const auto& t : tiffs) args.push_back(t.string());
  const auto r = RunEogs(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json doc = json::parse(r.out);
  EXPECT_EQ(doc["schema_version"], "1.0");
  ASSERT_EQ(doc["images"].size(), 19u);
  for (std::size_t i = 0; i < tiffs.size(); ++i) {
    SCOPED_TRACE(tiffs[i].string());
    const json& image = doc["images"][i];
    EXPECT_EQ(image["rpc"]["source"], "geotiff_rpc_tags");
    ExpectRpcJsonEqualsGdal(image["rpc"], GdalRpc(tiffs[i]));
    std::ifstream in(Jax068Dir() / "rpc_raw" / (tiffs[i].stem().string() + ".json"));
    const json meta = json::parse(in);
    EXPECT_EQ(image["sun"]["source"], "json");
    EXPECT_DOUBLE_EQ(image["sun"]["azimuth_deg"].get<double>(),
                     std::stod(meta["sun_azimuth"].get<std::string>()));
    EXPECT_DOUBLE_EQ(image["sun"]["elevation_deg"].get<double>(),
                     std::stod(meta["sun_elevation"].get<std::string>()));
    EXPECT_EQ(image["bit_depth"]["bits"], 8);
  }
}

TEST(InfoCli, TextLooksLikeGdalinfo) {
  EOGS_REQUIRE_JAX068();
  const auto r = RunEogs({"info", (Jax068Dir() / "images" / "JAX_068_001_RGB.tif").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("Size is 746, 815"));
  EXPECT_THAT(r.out, HasSubstr("Bands: 3, Type=Byte, bit depth 8"));
  EXPECT_THAT(r.out, HasSubstr("RPC: geotiff_rpc_tags"));
  EXPECT_THAT(r.out, HasSubstr("LINE_OFF=8155.446075"));
  EXPECT_THAT(r.out, HasSubstr("Sun: azimuth 150.3 deg, elevation 50.8 deg (json"));
  EXPECT_THAT(r.out, HasSubstr("Acquired: 2014-10-05T16:01:38Z"));
  EXPECT_THAT(r.out, HasSubstr("Validity: 100.00 %"));
}

TEST(InfoCli, NitfAndSidecarRastersMatchGdal) {
  EOGS_REQUIRE_JAX068();
  TempDir tmp;
  const auto ntf = tmp / "v003.ntf";
  RunShell("GDAL_PAM_ENABLED=NO gdal_translate -q -of NITF -co 'TRE=USE00A=" +
           Use00aTre("+48.5", "150.9") + "' '" +
           (Jax068Dir() / "images" / "JAX_068_003_RGB.tif").string() + "' '" + ntf.string() + "'");
  ASSERT_TRUE(fs::exists(ntf));
  ASSERT_THAT(RunShell("gdalinfo -mdd TRE '" + ntf.string() + "'").out, HasSubstr("RPC00B="));
  MakeRaster(tmp / "dg.tif", 20, 20, 1, "UInt16", 1000);
  fs::copy_file(RpcSamplesDir() / "md_dg.RPB", tmp / "dg.RPB");
  const std::string sky = "20191015_073816_ssc1d3_0011_basic_l1a_panchromatic_dn";
  MakeRaster(tmp / (sky + ".tif"), 20, 20, 1);
  fs::copy_file(RpcSamplesDir() / (sky + "_RPC.TXT"), tmp / (sky + "_RPC.TXT"));
  const std::vector<fs::path> rasters = {ntf, tmp / "dg.tif", tmp / (sky + ".tif")};
  const auto r = RunEogs({"info", "--json", rasters[0], rasters[1], rasters[2]});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json doc = json::parse(r.out);
  const char* sources[] = {"nitf_rpc00b_tre", "rpb_sidecar", "rpc_txt_sidecar"};
  for (int i = 0; i < 3; ++i) {
    SCOPED_TRACE(rasters[i].string());
    EXPECT_EQ(doc["images"][i]["rpc"]["source"], sources[i]);
    ExpectRpcJsonEqualsGdal(doc["images"][i]["rpc"], GdalRpc(rasters[i]));
  }
  EXPECT_EQ(doc["images"][0]["sun"]["source"], "nitf_use00a");
  EXPECT_DOUBLE_EQ(doc["images"][0]["sun"]["elevation_deg"].get<double>(), 48.5);
  EXPECT_EQ(doc["images"][1]["bit_depth"]["bits"], 11);
}

TEST(InfoCli, OutputFileIsWrittenWhole) {
  EOGS_REQUIRE_JAX068();
  TempDir tmp;
  const auto out = tmp / "info.json";
  const auto r = RunEogs(
      {"info", (Jax068Dir() / "rpc_raw" / "JAX_068_002_RGB.json").string(), "-o", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json doc = json::parse(ReadText(out));
  EXPECT_EQ(doc["images"][0]["rpc"]["source"], "json");
  EXPECT_EQ(doc["images"][0]["width"], 799);
  const auto valid = ValidateAgainstSchema(out, "info.schema.json");
  EXPECT_EQ(valid.exit_code, 0) << valid.err;
}

TEST(InfoCli, SidecarAndJaxReportsValidateAgainstSchema) {
  EOGS_REQUIRE_JAX068();
  TempDir tmp;
  MakeRaster(tmp / "dg.tif", 20, 20, 1, "UInt16", 1000);
  fs::copy_file(RpcSamplesDir() / "md_dg.RPB", tmp / "dg.RPB");
  const auto out = tmp / "info.json";
  const auto r = RunEogs({"info",
                          (tmp / "dg.tif").string(),
                          (Jax068Dir() / "images" / "JAX_068_005_RGB.tif").string(),
                          "-o",
                          out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto valid = ValidateAgainstSchema(out, "info.schema.json");
  EXPECT_EQ(valid.exit_code, 0) << valid.err;
  // The schema is strict: a report without its RPC fails.
  json doc = json::parse(ReadText(out));
  doc["images"][0]["rpc"].erase("line_off");
  WriteText(tmp / "broken.json", doc.dump());
  EXPECT_NE(ValidateAgainstSchema(tmp / "broken.json", "info.schema.json").exit_code, 0);
}

TEST(InfoCli, MetadataJsonAssociationRules) {
  EOGS_REQUIRE_JAX068();
  TempDir tmp;
  const auto tif = (Jax068Dir() / "images" / "JAX_068_009_RGB.tif").string();
  // No JSON: the TIFF has no sun angles; a warning says how to give them.
  auto r = RunEogs({"info", "--json", "--no-auto-metadata", tif});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(json::parse(r.out)["images"][0]["sun"].is_null());
  EXPECT_THAT(r.err, HasSubstr("--sun-az"));
  // --metadata-dir picks <stem>.json there (here the bundle-adjusted folder: same sun angles).
  r = RunEogs({"info", "--json", "--metadata-dir", (Jax068Dir() / "rpc_ba").string(), tif});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json image = json::parse(r.out)["images"][0];
  EXPECT_THAT(image["metadata_json"].get<std::string>(), HasSubstr("rpc_ba"));
  EXPECT_DOUBLE_EQ(image["sun"]["elevation_deg"].get<double>(), 36.0);
  EXPECT_EQ(image["rpc"]["source"], "geotiff_rpc_tags");  // the raster's own RPC still wins
  // A copy of the TIFF elsewhere has no JSON beside it.
  fs::copy_file(tif, tmp / "JAX_068_009_RGB.tif");
  r = RunEogs({"info", "--json", (tmp / "JAX_068_009_RGB.tif").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(json::parse(r.out)["images"][0]["metadata_json"].is_null());
}

// --- bad input: exit 2, one ERROR line naming the file and the field, no output file ---------

struct BadCase {
  std::vector<std::string> args;
  std::vector<std::string> expected;  // substrings of stderr
};

void ExpectRejected(const BadCase& c, const TempDir& tmp) {
  std::vector<std::string> args = {"info"};
  args.insert(args.end(), c.args.begin(), c.args.end());
  const auto out = tmp / "must_not_exist.json";
  args.push_back("-o");
  args.push_back(out.string());
  const auto r = RunEogs(args);
  std::string joined;
  for (const auto& a : c.args) joined += a + " ";
  SCOPED_TRACE(joined);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  for (const auto& e : c.expected) EXPECT_THAT(r.err, HasSubstr(e));
  EXPECT_THAT(r.err, HasSubstr("ERROR: "));
  EXPECT_THAT(r.err, Not(HasSubstr("terminate")));
  EXPECT_FALSE(fs::exists(out));
  for (const auto& e : fs::directory_iterator(tmp.path())) {
    EXPECT_THAT(e.path().filename().string(), Not(HasSubstr("must_not_exist")));
  }
}

TEST(InfoCli, MissingFileNotARasterAndTruncatedFile) {
  EOGS_REQUIRE_JAX068();
  TempDir tmp;
  WriteText(tmp / "notes.tif", "this is not an image\n");
  const std::string full = ReadText(Jax068Dir() / "images" / "JAX_068_001_RGB.tif");
  WriteText(tmp / "half.tif", full.substr(0, full.size() / 2));
  ExpectRejected({{(tmp / "absent.tif").string()}, {"absent.tif", "no such file"}}, tmp);
  ExpectRejected({{(tmp / "notes.tif").string()}, {"notes.tif", "as a raster"}}, tmp);
  ExpectRejected({{(tmp / "half.tif").string()}, {"half.tif", "truncated", "rows="}}, tmp);
  ExpectRejected(
      {{"--no-pixel-scan", (tmp / "half.tif").string()}, {"half.tif", "truncated", "rows=814"}},
      tmp);
}

TEST(InfoCli, RasterWithoutRpcAndUnsupportedRpcFile) {
  if (!fs::exists(RpcSamplesDir())) GTEST_SKIP() << "no rpc_samples under " << DataDir();
  TempDir tmp;
  MakeRaster(tmp / "plain.tif", 8, 8, 1);
  ExpectRejected({{(tmp / "plain.tif").string()},
                  {std::string("'").append((tmp / "plain.tif").string()).append("' has no RPC"),
                   "(GDAL domain \"RPC\")",
                   "put an .RPB or _RPC.TXT beside it"}},
                 tmp);
  const auto unsupported = RpcSamplesDir() / "rpc_unsupported.xml";
  // As the input (GDAL opens it as a VRT; its RPC has a negative scale).
  ExpectRejected({{unsupported.string()}, {"rpc_unsupported.xml", "LAT_SCALE=-0.0314"}}, tmp);
  // As an explicit RPC file.
  ExpectRejected({{(tmp / "plain.tif").string(), "--rpc", unsupported.string()},
                  {"rpc_unsupported.xml", "not an RPC file GDAL understands"}},
                 tmp);
  // As a sidecar with the .RPB name GDAL looks for.
  MakeRaster(tmp / "side.tif", 8, 8, 1);
  fs::copy_file(unsupported, tmp / "side.RPB");
  ExpectRejected({{(tmp / "side.tif").string()}, {"side.tif' has no RPC", "side.RPB"}}, tmp);
}

TEST(InfoCli, NanCoefficientAndZeroScale) {
  if (!fs::exists(RpcSamplesDir())) GTEST_SKIP() << "no rpc_samples under " << DataDir();
  TempDir tmp;
  const std::string sample =
      ReadText(RpcSamplesDir() / "20191015_073816_ssc1d3_0011_basic_l1a_panchromatic_dn_RPC.TXT");
  auto replace_line = [&](const std::string& key, const std::string& value) {
    const auto at = sample.find(key + ": ");
    EXPECT_NE(at, std::string::npos);
    const auto end = sample.find('\n', at);
    return sample.substr(0, at) + key + ": " + value + sample.substr(end);
  };
  MakeRaster(tmp / "nan.tif", 8, 8, 1);
  WriteText(tmp / "nan_RPC.TXT", replace_line("LINE_NUM_COEFF_3", "nan"));
  MakeRaster(tmp / "inf.tif", 8, 8, 1);
  WriteText(tmp / "inf_RPC.TXT", replace_line("SAMP_OFF", "inf"));
  MakeRaster(tmp / "zero.tif", 8, 8, 1);
  WriteText(tmp / "zero_RPC.TXT", replace_line("LINE_SCALE", "0"));
  ExpectRejected({{(tmp / "nan.tif").string()}, {"nan_RPC.TXT", "LINE_NUM_COEFF_3=nan"}}, tmp);
  ExpectRejected({{(tmp / "inf.tif").string()}, {"inf_RPC.TXT", "SAMP_OFF=inf"}}, tmp);
  ExpectRejected({{(tmp / "zero.tif").string()}, {"zero_RPC.TXT", "LINE_SCALE=0"}}, tmp);
}

TEST(InfoCli, SunAnglesOutOfRange) {
  EOGS_REQUIRE_JAX068();
  TempDir tmp;
  const auto tif = (Jax068Dir() / "images" / "JAX_068_001_RGB.tif").string();
  ExpectRejected({{tif, "--sun-az", "10", "--sun-el", "95"}, {"--sun-el=95"}}, tmp);
  ExpectRejected({{tif, "--sun-az", "360", "--sun-el", "45"}, {"--sun-az=360"}}, tmp);
  ExpectRejected({{tif, "--sun-az", "10"}, {"--sun-el"}}, tmp);
  // In a JSON (names the key and the file).
  json meta = json::parse(ReadText(Jax068Dir() / "rpc_raw" / "JAX_068_001_RGB.json"));
  meta["sun_elevation"] = "-3.0";
  WriteText(tmp / "low_sun.json", meta.dump());
  ExpectRejected({{tif, "--metadata-json", (tmp / "low_sun.json").string()},
                  {"sun_elevation=-3", "low_sun.json"}},
                 tmp);
  // In an .IMD sidecar.
  MakeRaster(tmp / "imd.tif", 8, 8, 1);
  fs::copy_file(RpcSamplesDir() / "md_dg.RPB", tmp / "imd.RPB");
  WriteText(tmp / "imd.IMD",
            "BEGIN_GROUP = IMAGE_1\n\tmeanSunAz = 400.0;\n\tmeanSunEl = 50.0;\nEND_GROUP = "
            "IMAGE_1\nEND;\n");
  ExpectRejected({{(tmp / "imd.tif").string()}, {"IMAGE_1.meanSunAz=400", "imd.IMD"}}, tmp);
}

TEST(InfoCli, MalformedJsonNamesTheKey) {
  EOGS_REQUIRE_JAX068();
  TempDir tmp;
  const auto tif = (Jax068Dir() / "images" / "JAX_068_001_RGB.tif").string();
  WriteText(tmp / "syntax.json", "{\"img\": \"JAX_068_001_RGB.tif\", \"rpc\": {");
  ExpectRejected(
      {{tif, "--metadata-json", (tmp / "syntax.json").string()}, {"syntax.json", "not valid JSON"}},
      tmp);
  json meta = json::parse(ReadText(Jax068Dir() / "rpc_raw" / "JAX_068_001_RGB.json"));
  meta["rpc"]["row_num"].erase(0);
  WriteText(tmp / "short.json", meta.dump());
  ExpectRejected({{tif, "--metadata-json", (tmp / "short.json").string()},
                  {"'rpc.row_num'", "an array of 20 numbers", "short.json"}},
                 tmp);
  meta = json::parse(ReadText(Jax068Dir() / "rpc_raw" / "JAX_068_001_RGB.json"));
  meta["rpc"]["col_scale"] = 0;
  WriteText(tmp / "zero.json", meta.dump());
  ExpectRejected({{(tmp / "zero.json").string()}, {"rpc.col_scale=0", "zero.json"}}, tmp);
  meta = json::parse(ReadText(Jax068Dir() / "rpc_raw" / "JAX_068_001_RGB.json"));
  meta["img"] = "JAX_068_999_RGB.tif";
  WriteText(tmp / "lost.json", meta.dump());
  ExpectRejected({{(tmp / "lost.json").string()}, {"img=JAX_068_999_RGB.tif", "lost.json"}}, tmp);
  ExpectRejected({{tif, "--metadata-json", (tmp / "lost.json").string()},
                  {"img=JAX_068_999_RGB.tif", "lost.json"}},
                 tmp);
}

}  // namespace
}  // namespace eogs::test
