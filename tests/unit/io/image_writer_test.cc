// Imagery writer: NITF RPC00B / USE00A / IDATIM, GeoTIFF RPC tags with an .IMD sidecar, and the
// PNG mask, read back through GDAL and io's own readers.
#include "io/image_writer.h"

#include "test_support.h"

#include "io/raster_io.h"
#include "io/rpc_io.h"
#include "io/sun_io.h"
#include "util/error.h"

#include <gdal.h>
#include <gdal_priv.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

namespace eogs::io {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// Values the RPC00B TRE holds exactly (integer offsets/scales, 4-decimal degrees, 7 digits).
camera::RpcCoefficients TreRpc() {
  camera::RpcCoefficients r;
  r.line_off = 24;
  r.samp_off = 32;
  r.lat_off = 30.3479;
  r.long_off = -81.6646;
  r.height_off = -10;
  r.line_scale = 25;
  r.samp_scale = 33;
  r.lat_scale = 0.0015;
  r.long_scale = 0.0017;
  r.height_scale = 40;
  r.line_num[0] = 1.234567e-3;
  r.line_num[2] = -1.012345;
  r.line_num[3] = 2.5e-2;
  r.samp_num[1] = 9.876543e-1;
  r.samp_num[3] = -3.141593e-2;
  r.line_den[0] = r.samp_den[0] = 1;
  r.line_den[1] = 1.5e-5;
  return r;
}

util::Image<std::uint16_t> Ramp(int bands) {
  util::Image<std::uint16_t> im(bands, 48, 64);
  for (int b = 0; b < bands; ++b)
    for (int r = 0; r < 48; ++r)
      for (int c = 0; c < 64; ++c)
        im.at(b, r, c) = static_cast<std::uint16_t>((r * 64 + c + 100 * b) % 2048);
  return im;
}

SatelliteImageWriteOptions Options() {
  SatelliteImageWriteOptions o;
  o.acquisition_time_utc = "2015-03-07T16:02:41Z";
  o.use00a = Use00aValues{52.3, 147.8, 21.5, 0.52, 2047, 12};
  o.image_id = "test";
  return o;
}

TEST(ImageWriterTest, NitfCarriesRpc00bSunAnglesAndTime) {
  GDALAllRegister();
  test::TempDir dir;
  const std::string path = (dir.path() / "a.ntf").string();
  const camera::RpcCoefficients rpc = TreRpc();
  WriteNitfWithRpc(path, Ramp(1), rpc, Options());
  GDALDatasetH ds = GDALOpen(path.c_str(), GA_ReadOnly);
  ASSERT_NE(ds, nullptr);
  EXPECT_STREQ(GDALGetDriverShortName(GDALGetDatasetDriver(ds)), "NITF");
  EXPECT_NE(GDALGetMetadataItem(ds, "RPC00B", "TRE"), nullptr);
  EXPECT_STREQ(GDALGetMetadataItem(ds, "NITF_ABPP", nullptr), "11");
  std::uint16_t pixel = 0;
  ASSERT_EQ(
      GDALRasterIO(GDALGetRasterBand(ds, 1), GF_Read, 5, 3, 1, 1, &pixel, 1, 1, GDT_UInt16, 0, 0),
      CE_None);
  EXPECT_EQ(pixel, 3 * 64 + 5);
  GDALClose(ds);

  const auto reading = ReadRasterRpc(path);
  ASSERT_TRUE(reading.has_value());
  EXPECT_EQ(reading->source, kRpcSourceNitfTre);
  EXPECT_DOUBLE_EQ(reading->coefficients.lat_off, rpc.lat_off);
  EXPECT_DOUBLE_EQ(reading->coefficients.long_scale, rpc.long_scale);
  EXPECT_DOUBLE_EQ(reading->coefficients.line_num[2], rpc.line_num[2]);
  EXPECT_DOUBLE_EQ(reading->coefficients.samp_num[3], rpc.samp_num[3]);
  EXPECT_DOUBLE_EQ(reading->coefficients.line_den[1], rpc.line_den[1]);
  const auto sun = ReadRasterSunAngles(path);
  ASSERT_TRUE(sun.has_value());
  EXPECT_EQ(sun->angles.source, kSunSourceNitfUse00a);
  EXPECT_DOUBLE_EQ(sun->angles.elevation_deg, 52.3);
  EXPECT_DOUBLE_EQ(sun->angles.azimuth_deg, 147.8);
  const auto time = ReadRasterAcquisitionTime(path);
  ASSERT_TRUE(time.has_value());
  EXPECT_EQ(time->iso8601, "2015-03-07T16:02:41Z");
  EXPECT_EQ(time->source, kTimeSourceNitfIdatim);
  EXPECT_FALSE(fs::exists(path + ".aux.xml"));
}

TEST(ImageWriterTest, GeoTiffWithRpcTagsAndImdSidecar) {
  GDALAllRegister();
  test::TempDir dir;
  const std::string path = (dir.path() / "b.tif").string();
  WriteGeoTiffWithRpc(path, Ramp(3), TreRpc(), Options());
  ImdSidecar imd;
  imd.first_line_time_utc = imd.generation_time_utc = "2015-03-07T16:02:41Z";
  imd.num_rows = 48;
  imd.num_columns = 64;
  imd.mean_sun_azimuth_deg = 147.8;
  imd.mean_sun_elevation_deg = 52.3;
  WriteImd((dir.path() / "b.IMD").string(), imd);
  const auto reading = ReadRasterRpc(path);
  ASSERT_TRUE(reading.has_value());
  EXPECT_EQ(reading->source, kRpcSourceGeotiffTags);
  EXPECT_DOUBLE_EQ(reading->coefficients.samp_num[1], TreRpc().samp_num[1]);
  const auto sun = ReadRasterSunAngles(path);
  ASSERT_TRUE(sun.has_value());
  EXPECT_EQ(sun->angles.source, kSunSourceImdSidecar);
  EXPECT_DOUBLE_EQ(sun->angles.azimuth_deg, 147.8);
  EXPECT_DOUBLE_EQ(sun->angles.elevation_deg, 52.3);
  const GeoRaster raster = ReadGeoRaster(path);
  EXPECT_EQ(raster.bands(), 3);
  EXPECT_FLOAT_EQ(raster.data.at(2, 1, 2), 200 + 66);
}

TEST(ImageWriterTest, ImdHasDigitalGlobeSyntax) {
  ImdSidecar imd;
  imd.first_line_time_utc = imd.generation_time_utc = "2015-03-07T16:02:41Z";
  imd.mean_sun_elevation_deg = 52.34;
  const std::string text = FormatImd(imd);
  EXPECT_THAT(text, HasSubstr("BEGIN_GROUP = IMAGE_1\n"));
  EXPECT_THAT(text, HasSubstr("\tmeanSunEl = 52.3;\n"));
  EXPECT_THAT(text, HasSubstr("\tfirstLineTime = 2015-03-07T16:02:41.000000Z;\n"));
  EXPECT_THAT(text, HasSubstr("END_GROUP = IMAGE_1\nEND;\n"));
}

TEST(ImageWriterTest, RejectsAnRpcTheTreCannotHoldAndLeavesNoFile) {
  GDALAllRegister();
  test::TempDir dir;
  const std::string path = (dir.path() / "c.ntf").string();
  camera::RpcCoefficients rpc = TreRpc();
  rpc.line_off = 24.3;  // RPC00B LINE_OFF is an integer field
  try {
    WriteNitfWithRpc(path, Ramp(1), rpc, Options());
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("LINE_OFF=24.3"));
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

TEST(ImageWriterTest, PngMaskRoundTrip) {
  GDALAllRegister();
  test::TempDir dir;
  util::Image<std::uint8_t> mask(1, 5, 7, 1);
  mask.at(0, 2, 3) = 0;
  const std::string path = (dir.path() / "m.png").string();
  WritePng8(path, mask);
  const GeoRaster raster = ReadGeoRaster(path);
  EXPECT_EQ(raster.width(), 7);
  EXPECT_FLOAT_EQ(raster.data.at(0, 2, 3), 0.0f);
  EXPECT_FLOAT_EQ(raster.data.at(0, 2, 4), 1.0f);
}

}  // namespace
}  // namespace eogs::io
