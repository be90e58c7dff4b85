// io image reading on real files: every RPC eogs reports equals GDAL's own reading, sun angles and
// times come from the documented source, bit depth and validity are measured.
#include "io/image_info.h"

#include "gdal_reference.h"
#include "test_support.h"

#include "io/dataset_json.h"
#include "io/rpc_io.h"
#include "util/error.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace eogs::test {
namespace {

namespace fs = std::filesystem;
using testing::HasSubstr;

void ExpectSameRpc(const camera::RpcCoefficients& ours, const GDALRPCInfoV2& gdal) {
  EXPECT_EQ(ours.line_off, gdal.dfLINE_OFF);
  EXPECT_EQ(ours.samp_off, gdal.dfSAMP_OFF);
  EXPECT_EQ(ours.lat_off, gdal.dfLAT_OFF);
  EXPECT_EQ(ours.long_off, gdal.dfLONG_OFF);
  EXPECT_EQ(ours.height_off, gdal.dfHEIGHT_OFF);
  EXPECT_EQ(ours.line_scale, gdal.dfLINE_SCALE);
  EXPECT_EQ(ours.samp_scale, gdal.dfSAMP_SCALE);
  EXPECT_EQ(ours.lat_scale, gdal.dfLAT_SCALE);
  EXPECT_EQ(ours.long_scale, gdal.dfLONG_SCALE);
  EXPECT_EQ(ours.height_scale, gdal.dfHEIGHT_SCALE);
  for (int i = 0; i < 20; ++i) {
    EXPECT_EQ(ours.line_num[i], gdal.adfLINE_NUM_COEFF[i]) << i;
    EXPECT_EQ(ours.line_den[i], gdal.adfLINE_DEN_COEFF[i]) << i;
    EXPECT_EQ(ours.samp_num[i], gdal.adfSAMP_NUM_COEFF[i]) << i;
    EXPECT_EQ(ours.samp_den[i], gdal.adfSAMP_DEN_COEFF[i]) << i;
  }
}

nlohmann::json LoadJson(const fs::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

TEST(ImageInfo, Jax068TiffsMatchGdalRpcAndJsonSun) {
  EOGS_REQUIRE_JAX068();
  int count = 0;
  for (const auto& entry : fs::directory_iterator(Jax068Dir() / "images")) {
    const fs::path tif = entry.path();
    if (tif.extension() != ".tif") continue;
    const io::ImageInfo info = io::ReadImageInfo(tif.string());
    SCOPED_TRACE(tif.string());
    EXPECT_EQ(info.rpc_source, io::kRpcSourceGeotiffTags);
    ExpectSameRpc(info.rpc, GdalRpc(tif));
    const auto json = LoadJson(Jax068Dir() / "rpc_raw" / (tif.stem().string() + ".json"));
    ASSERT_TRUE(info.sun.has_value());
    EXPECT_EQ(info.sun->angles.source, io::kSunSourceJson);
    EXPECT_DOUBLE_EQ(info.sun->angles.azimuth_deg,
                     std::stod(json["sun_azimuth"].get<std::string>()));
    EXPECT_DOUBLE_EQ(info.sun->angles.elevation_deg,
                     std::stod(json["sun_elevation"].get<std::string>()));
    EXPECT_EQ(info.width, json["width"].get<int>());
    EXPECT_EQ(info.height, json["height"].get<int>());
    EXPECT_EQ(info.band_count, 3);
    EXPECT_EQ(info.bit_depth.bits, 8);
    ASSERT_TRUE(info.acquisition_time.has_value());
    const std::string date = json["acquisition_date"].get<std::string>();  // 20141005160138
    EXPECT_EQ(info.acquisition_time->iso8601.substr(0, 4), date.substr(0, 4));
    EXPECT_TRUE(info.validity.scanned);
    EXPECT_GT(info.validity.valid_fraction(), 0.99);
    ++count;
  }
  EXPECT_EQ(count, 19);
}

TEST(ImageInfo, FootprintIsTheJsonFootprintWithinAFewMetres) {
  EOGS_REQUIRE_JAX068();
  const auto tif = Jax068Dir() / "images" / "JAX_068_001_RGB.tif";
  const io::ImageInfo info = io::ReadImageInfo(tif.string());
  ASSERT_EQ(info.footprint.lon_lat_deg.size(), 4u);
  // The research JSON's geojson polygon: the same corners localised at another height; 1e-4 deg
  // (~10 m) bounds the parallax of a few tens of metres of height at these view angles.
  const auto json = LoadJson(Jax068Dir() / "rpc_raw" / "JAX_068_001_RGB.json");
  const auto& ring = json["geojson"]["coordinates"][0];
  double lon_mean = 0, lat_mean = 0, ring_lon = 0, ring_lat = 0;
  for (int i = 0; i < 4; ++i) {
    lon_mean += info.footprint.lon_lat_deg[i].x() / 4;
    lat_mean += info.footprint.lon_lat_deg[i].y() / 4;
    ring_lon += ring[i][0].get<double>() / 4;
    ring_lat += ring[i][1].get<double>() / 4;
  }
  EXPECT_NEAR(lon_mean, ring_lon, 1e-4);
  EXPECT_NEAR(lat_mean, ring_lat, 1e-4);
}

TEST(ImageInfo, JsonInputUsesItsRpcAndFindsTheImageInImages) {
  EOGS_REQUIRE_JAX068();
  const auto json_path = Jax068Dir() / "rpc_ba" / "JAX_068_016_RGB.json";
  const io::ImageInfo info = io::ReadImageInfo(json_path.string());
  EXPECT_EQ(fs::path(info.path),
            (Jax068Dir() / "images" / "JAX_068_016_RGB.tif").lexically_normal());
  EXPECT_EQ(info.rpc_source, io::kRpcSourceJson);
  const auto json = LoadJson(json_path);
  EXPECT_EQ(info.rpc.line_off, json["rpc"]["row_offset"].get<double>());
  EXPECT_EQ(info.rpc.samp_scale, json["rpc"]["col_scale"].get<double>());
  for (int i = 0; i < 20; ++i)
    EXPECT_EQ(info.rpc.samp_den[i], json["rpc"]["col_den"][i].get<double>());
  ASSERT_TRUE(info.sun.has_value());
  EXPECT_DOUBLE_EQ(info.sun->angles.elevation_deg, 69.2);
}

TEST(ImageInfo, CommandLineSunOverridesEverySource) {
  EOGS_REQUIRE_JAX068();
  io::ImageInfoOptions options;
  options.sun_azimuth_deg = 10;
  options.sun_elevation_deg = 20;
  const auto info =
      io::ReadImageInfo((Jax068Dir() / "images" / "JAX_068_001_RGB.tif").string(), options);
  ASSERT_TRUE(info.sun.has_value());
  EXPECT_EQ(info.sun->angles.source, io::kSunSourceUser);
  EXPECT_EQ(info.sun->angles.azimuth_deg, 10);
}

TEST(ImageInfo, NitfFromJaxTiffHasRpc00bTreAndUse00aSun) {
  EOGS_REQUIRE_JAX068();
  TempDir tmp;
  const auto ntf = tmp / "view003.ntf";
  // View 003: its offsets fit RPC00B's unsigned integer fields (view 001's SAMP_OFF < 0 does not).
  const auto made = RunShell(
      "GDAL_PAM_ENABLED=NO gdal_translate -q -of NITF -co ICORDS=G -co 'TRE=USE00A=" +
      Use00aTre("+50.8", "150.3") + "' '" +
      (Jax068Dir() / "images" / "JAX_068_003_RGB.tif").string() + "' '" + ntf.string() + "'");
  ASSERT_TRUE(fs::exists(ntf)) << made.err;
  const auto gdalinfo = RunShell("gdalinfo -mdd TRE '" + ntf.string() + "'");
  ASSERT_THAT(gdalinfo.out, HasSubstr("RPC00B="));
  const io::ImageInfo info = io::ReadImageInfo(ntf.string());
  EXPECT_EQ(info.driver, "NITF");
  EXPECT_EQ(info.rpc_source, io::kRpcSourceNitfTre);
  ExpectSameRpc(info.rpc, GdalRpc(ntf));
  ASSERT_TRUE(info.sun.has_value());
  EXPECT_EQ(info.sun->angles.source, io::kSunSourceNitfUse00a);
  EXPECT_DOUBLE_EQ(info.sun->angles.azimuth_deg, 150.3);
  EXPECT_DOUBLE_EQ(info.sun->angles.elevation_deg, 50.8);
  EXPECT_EQ(info.acquisition_time->source, io::kTimeSourceNitfIdatim);
}

TEST(ImageInfo, RpbSidecarAndImdSunMatchGdal) {
  if (!fs::exists(RpcSamplesDir())) GTEST_SKIP() << "no rpc_samples under " << DataDir();
  TempDir tmp;
  MakeRaster(tmp / "scene.tif", 32, 24, 1, "UInt16", 700);
  fs::copy_file(RpcSamplesDir() / "md_dg.RPB", tmp / "scene.RPB");
  WriteText(tmp / "scene.IMD",
            "version = \"28.4\";\nBEGIN_GROUP = IMAGE_1\n\tfirstLineTime = "
            "2015-05-20T16:09:12.123456Z;\n\tmeanSunAz = 150.3;\n\tmeanSunEl = 50.8;\nEND_GROUP "
            "= IMAGE_1\nEND;\n");
  const io::ImageInfo info = io::ReadImageInfo((tmp / "scene.tif").string());
  EXPECT_EQ(info.rpc_source, io::kRpcSourceRpbSidecar);
  EXPECT_EQ(fs::path(info.rpc_file).filename(), "scene.RPB");
  ExpectSameRpc(info.rpc, GdalRpc(tmp / "scene.tif"));
  EXPECT_EQ(info.rpc.line_off, 812);  // md_dg.RPB: lineOffset = 812
  ASSERT_TRUE(info.sun.has_value());
  EXPECT_EQ(info.sun->angles.source, io::kSunSourceImdSidecar);
  EXPECT_DOUBLE_EQ(info.sun->angles.azimuth_deg, 150.3);
  EXPECT_DOUBLE_EQ(info.sun->angles.elevation_deg, 50.8);
  ASSERT_TRUE(info.acquisition_time.has_value());
  EXPECT_EQ(info.acquisition_time->iso8601, "2015-05-20T16:09:12.123456Z");
  // UInt16 without NBITS, max DN 700 <= 2047: 11 bits from the data range.
  EXPECT_EQ(info.bit_depth.bits, 11);
  EXPECT_EQ(info.bit_depth.source, "data_range");
}

TEST(ImageInfo, SkySatRpcTxtSidecarMatchesGdal) {
  if (!fs::exists(RpcSamplesDir())) GTEST_SKIP() << "no rpc_samples under " << DataDir();
  TempDir tmp;
  const std::string stem = "20191015_073816_ssc1d3_0011_basic_l1a_panchromatic_dn";
  MakeRaster(tmp / (stem + ".tif"), 40, 30, 1);
  fs::copy_file(RpcSamplesDir() / (stem + "_RPC.TXT"), tmp / (stem + "_RPC.TXT"));
  const io::ImageInfo info = io::ReadImageInfo((tmp / (stem + ".tif")).string());
  EXPECT_EQ(info.rpc_source, io::kRpcSourceRpcTxtSidecar);
  ExpectSameRpc(info.rpc, GdalRpc(tmp / (stem + ".tif")));
  EXPECT_DOUBLE_EQ(info.rpc.height_scale, 9718.0321);
  EXPECT_FALSE(info.sun.has_value());
  EXPECT_DOUBLE_EQ(info.validity.valid_fraction(), 0.0);  // all zero
}

TEST(ImageInfo, DigitalGlobeXmlSidecarGivesRpcAndSun) {
  if (!fs::exists(RpcSamplesDir())) GTEST_SKIP() << "no rpc_samples under " << DataDir();
  TempDir tmp;
  MakeRaster(tmp / "wv2.tif", 16, 16, 1, "Byte", 5);
  fs::copy_file(RpcSamplesDir() / "rpc_WV2.xml", tmp / "wv2.XML");
  const io::ImageInfo info = io::ReadImageInfo((tmp / "wv2.tif").string());
  EXPECT_EQ(info.rpc_source, io::kRpcSourceXmlSidecar);
  ExpectSameRpc(info.rpc, GdalRpc(tmp / "wv2.tif"));
  ASSERT_TRUE(info.sun.has_value());
  EXPECT_EQ(info.sun->angles.source, io::kSunSourceXmlSidecar);
  EXPECT_DOUBLE_EQ(info.sun->angles.azimuth_deg, 162.1);  // MEANSUNAZ
  EXPECT_DOUBLE_EQ(info.sun->angles.elevation_deg, 40.3);
}

TEST(ImageInfo, StandaloneRpcFileReplacesTheRastersRpc) {
  if (!fs::exists(RpcSamplesDir())) GTEST_SKIP() << "no rpc_samples under " << DataDir();
  TempDir tmp;
  MakeRaster(tmp / "plain.tif", 16, 16, 1);
  io::ImageInfoOptions options;
  options.rpc_file = (RpcSamplesDir() / "md_dg.RPB").string();
  const io::ImageInfo info = io::ReadImageInfo((tmp / "plain.tif").string(), options);
  EXPECT_EQ(info.rpc_source, io::kRpcSourceRpbSidecar);
  EXPECT_EQ(info.rpc.samp_off, 850);
  EXPECT_DOUBLE_EQ(info.rpc.line_num[0], -6.181087E-03);
}

TEST(ImageInfo, BitDepthFromNbitsAndFromRange) {
  if (!fs::exists(RpcSamplesDir())) GTEST_SKIP() << "no rpc_samples under " << DataDir();
  TempDir tmp;
  MakeRaster(tmp / "nbits.tif", 8, 8, 1, "UInt16", 3, "-co NBITS=11");
  MakeRaster(tmp / "wide.tif", 8, 8, 1, "UInt16", 4000);
  for (const char* stem : {"nbits", "wide"}) {
    fs::copy_file(RpcSamplesDir() / "md_dg.RPB", tmp / (std::string(stem) + ".RPB"));
  }
  const auto nbits = io::ReadImageInfo((tmp / "nbits.tif").string());
  EXPECT_EQ(nbits.bit_depth.bits, 11);
  EXPECT_EQ(nbits.bit_depth.source, "nbits_metadata");
  const auto wide = io::ReadImageInfo((tmp / "wide.tif").string());
  EXPECT_EQ(wide.bit_depth.bits, 16);
  EXPECT_EQ(wide.bit_depth.source, "data_range");
  EXPECT_EQ(wide.validity.max_dn, 4000);
}

TEST(ImageInfo, FloatNanSamplesAreCounted) {
  if (!fs::exists(RpcSamplesDir())) GTEST_SKIP() << "no rpc_samples under " << DataDir();
  TempDir tmp;
  MakeRaster(tmp / "f.tif", 10, 10, 1, "Float32", 1.5);
  // Two NaN pixels written through GDAL's raster API.
  GDALAllRegister();
  GDALDatasetH ds = GDALOpen((tmp / "f.tif").c_str(), GA_Update);
  ASSERT_NE(ds, nullptr);
  float nan_pair[2] = {std::nanf(""), std::nanf("")};
  ASSERT_EQ(GDALRasterIO(
                GDALGetRasterBand(ds, 1), GF_Write, 3, 4, 2, 1, nan_pair, 2, 1, GDT_Float32, 0, 0),
            CE_None);
  GDALClose(ds);
  fs::copy_file(RpcSamplesDir() / "md_dg.RPB", tmp / "f.RPB");
  const auto info = io::ReadImageInfo((tmp / "f.tif").string());
  EXPECT_EQ(info.validity.nonfinite_count, 2);
  EXPECT_EQ(info.validity.pixel_count, 100);
  EXPECT_EQ(info.bit_depth.bits, 32);
}

TEST(ImagePixels, RawDnEqualGdalRead) {
  EOGS_REQUIRE_JAX068();
  const auto tif = Jax068Dir() / "images" / "JAX_068_001_RGB.tif";
  const io::ImagePixels pixels = io::ReadImagePixels(tif.string(), {3, 1});
  ASSERT_EQ(pixels.dn.channels(), 2);
  EXPECT_EQ(pixels.dn.width(), 746);
  EXPECT_EQ(pixels.dn.height(), 815);
  EXPECT_EQ(pixels.bit_depth.bits, 8);
  GDALAllRegister();
  GDALDatasetH ds = GDALOpen(tif.c_str(), GA_ReadOnly);
  ASSERT_NE(ds, nullptr);
  unsigned char value = 0;
  for (const auto& [x, y] : {std::pair{0, 0}, std::pair{745, 814}, std::pair{300, 411}}) {
    ASSERT_EQ(
        GDALRasterIO(GDALGetRasterBand(ds, 3), GF_Read, x, y, 1, 1, &value, 1, 1, GDT_Byte, 0, 0),
        CE_None);
    EXPECT_EQ(pixels.dn.at(0, y, x), value);
    ASSERT_EQ(
        GDALRasterIO(GDALGetRasterBand(ds, 1), GF_Read, x, y, 1, 1, &value, 1, 1, GDT_Byte, 0, 0),
        CE_None);
    EXPECT_EQ(pixels.dn.at(1, y, x), value);
  }
  GDALClose(ds);
  EXPECT_THROW(io::ReadImagePixels(tif.string(), {4}), InputError);
}

TEST(RpcIo, FindRpcProblemNamesGdalAndJsonFields) {
  camera::RpcCoefficients rpc;
  rpc.line_den[0] = 1;
  rpc.samp_den[0] = 1;
  EXPECT_FALSE(io::FindRpcProblem(rpc).has_value());
  rpc.samp_num[2] = std::nan("");
  auto problem = io::FindRpcProblem(rpc);
  ASSERT_TRUE(problem.has_value());
  EXPECT_EQ(problem->gdal_field, "SAMP_NUM_COEFF_3");
  EXPECT_EQ(problem->json_field, "rpc.col_num[2]");
  rpc.lat_scale = 0;
  problem = io::FindRpcProblem(rpc);
  ASSERT_TRUE(problem.has_value());
  EXPECT_EQ(problem->gdal_field, "LAT_SCALE");
}

}  // namespace
}  // namespace eogs::test
