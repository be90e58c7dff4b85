// io/raster_io: GeoTIFF round trip (values, NaN, CRS, geotransform, band info, metadata, COG
// layout), atomic writes, nodata handling on read, and resampling onto a grid.
#include "io/raster_io.h"

#include "test_support.h"

#include "util/error.h"

#include <gdal_priv.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <string>

namespace eogs::io {
namespace {

namespace fs = std::filesystem;
using testing::HasSubstr;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

class GdalEnvironment : public ::testing::Environment {
 public:
  void SetUp() override { GDALAllRegister(); }
};
const auto* const kGdalEnvironment = ::testing::AddGlobalTestEnvironment(new GdalEnvironment);

// A 2-band 40×30 raster in UTM 17N with a ramp, a NaN cell and band info.
GeoRaster MakeRaster() {
  GeoRaster r;
  r.data = util::ImageF(2, 30, 40);
  for (int b = 0; b < 2; ++b)
    for (int y = 0; y < 30; ++y)
      for (int x = 0; x < 40; ++x) r.data.at(b, y, x) = static_cast<float>(b * 100 + y * 0.5 + x);
  r.data.at(0, 3, 4) = kNaN;
  r.geotransform = {436000.0, 0.5, 0.0, 3357800.0, 0.0, -0.5};
  r.has_geotransform = true;
  r.crs_wkt = CrsWktFromUserInput("EPSG:32617", "test");
  r.band_descriptions = {"height", "second"};
  r.band_units = {"metre", "metre"};
  r.metadata["VERTICAL_DATUM"] = "heights above the WGS 84 ellipsoid";
  return r;
}

TEST(RasterIo, RoundTripKeepsValuesGeoreferencingAndBandInfo) {
  test::TempDir tmp;
  const GeoRaster in = MakeRaster();
  const std::string path = (tmp / "dsm.tif").string();
  WriteGeoRaster(path, in);
  const GeoRaster out = ReadGeoRaster(path);
  ASSERT_EQ(out.bands(), 2);
  ASSERT_EQ(out.width(), 40);
  ASSERT_EQ(out.height(), 30);
  EXPECT_TRUE(std::isnan(out.data.at(0, 3, 4)));
  EXPECT_FLOAT_EQ(out.data.at(1, 29, 39), 100.0f + 14.5f + 39.0f);
  EXPECT_TRUE(out.has_geotransform);
  for (int i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ(out.geotransform[i], in.geotransform[i]);
  EXPECT_EQ(out.epsg, 32617);
  EXPECT_TRUE(IsSameCrs(out.crs_wkt, in.crs_wkt));
  EXPECT_TRUE(out.has_file_nodata);
  EXPECT_TRUE(std::isnan(out.file_nodata));
  EXPECT_EQ(out.band_descriptions[0], "height");
  EXPECT_EQ(out.band_units[1], "metre");
  EXPECT_EQ(out.metadata.at("VERTICAL_DATUM"), "heights above the WGS 84 ellipsoid");
  EXPECT_EQ(out.metadata.at("AREA_OR_POINT"), "Area");
  EXPECT_FALSE(fs::exists(path + ".tmp"));
}

TEST(RasterIo, DefaultLayoutIsCogWithDeflateAndFloatPredictor) {
  test::TempDir tmp;
  const std::string path = (tmp / "dsm.tif").string();
  WriteGeoRaster(path, MakeRaster());
  GDALDataset* ds = GDALDataset::FromHandle(GDALOpen(path.c_str(), GA_ReadOnly));
  ASSERT_NE(ds, nullptr);
  EXPECT_STREQ(ds->GetMetadataItem("LAYOUT", "IMAGE_STRUCTURE"), "COG");
  EXPECT_STREQ(ds->GetMetadataItem("COMPRESSION", "IMAGE_STRUCTURE"), "DEFLATE");
  EXPECT_STREQ(ds->GetMetadataItem("PREDICTOR", "IMAGE_STRUCTURE"), "3");
  EXPECT_EQ(ds->GetRasterBand(1)->GetRasterDataType(), GDT_Float32);
  GDALClose(GDALDataset::ToHandle(ds));
}

TEST(RasterIo, PlainTiledLayoutOnRequest) {
  test::TempDir tmp;
  const std::string path = (tmp / "dsm.tif").string();
  WriteGeoRasterOptions options;
  options.cloud_optimized = false;
  WriteGeoRaster(path, MakeRaster(), options);
  GDALDataset* ds = GDALDataset::FromHandle(GDALOpen(path.c_str(), GA_ReadOnly));
  ASSERT_NE(ds, nullptr);
  int block_x = 0, block_y = 0;
  ds->GetRasterBand(1)->GetBlockSize(&block_x, &block_y);
  EXPECT_EQ(block_x, 256);
  EXPECT_EQ(block_y, 256);
  EXPECT_STREQ(ds->GetMetadataItem("PREDICTOR", "IMAGE_STRUCTURE"), "3");
  GDALClose(GDALDataset::ToHandle(ds));
}

TEST(RasterIo, StatisticsOfFiniteCellsAreStoredInTheFile) {
  test::TempDir tmp;
  const std::string path = (tmp / "dsm.tif").string();
  GeoRaster raster = MakeRaster();
  for (int x = 0; x < 40; ++x)
    for (int y = 0; y < 30; ++y) raster.data.at(1, y, x) = kNaN;  // band 2: no finite cell
  WriteGeoRaster(path, raster);
  EXPECT_FALSE(fs::exists(path + ".aux.xml")) << "statistics belong in the GeoTIFF itself";
  GDALDataset* ds = GDALDataset::FromHandle(GDALOpen(path.c_str(), GA_ReadOnly));
  ASSERT_NE(ds, nullptr);
  double sum = 0.0;
  int count = 0;
  float min = 1e30f, max = -1e30f;
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 40; ++x) {
      const float v = raster.data.at(0, y, x);
      if (std::isnan(v)) continue;
      sum += v, ++count, min = std::min(min, v), max = std::max(max, v);
    }
  GDALRasterBand* band = ds->GetRasterBand(1);
  ASSERT_NE(band->GetMetadataItem("STATISTICS_MEAN"), nullptr);
  EXPECT_NEAR(std::stod(band->GetMetadataItem("STATISTICS_MEAN")), sum / count, 1e-9);
  EXPECT_DOUBLE_EQ(std::stod(band->GetMetadataItem("STATISTICS_MINIMUM")), min);
  EXPECT_DOUBLE_EQ(std::stod(band->GetMetadataItem("STATISTICS_MAXIMUM")), max);
  EXPECT_EQ(ds->GetRasterBand(2)->GetMetadataItem("STATISTICS_MEAN"), nullptr);
  GDALClose(GDALDataset::ToHandle(ds));
}

TEST(RasterIo, FormatAndCreationOptionsFromTheCommandLine) {
  test::TempDir tmp;
  const std::string path = (tmp / "dsm.tif").string();
  WriteGeoRaster(path,
                 MakeRaster(),
                 MakeWriteGeoRasterOptions("gtiff", {"compress=LZW", "BLOCKXSIZE=16"}, "-of"));
  GDALDataset* ds = GDALDataset::FromHandle(GDALOpen(path.c_str(), GA_ReadOnly));
  ASSERT_NE(ds, nullptr);
  EXPECT_STREQ(ds->GetMetadataItem("COMPRESSION", "IMAGE_STRUCTURE"), "LZW");
  EXPECT_EQ(ds->GetMetadataItem("LAYOUT", "IMAGE_STRUCTURE"), nullptr);
  int block_x = 0, block_y = 0;
  ds->GetRasterBand(1)->GetBlockSize(&block_x, &block_y);
  EXPECT_EQ(block_x, 16);
  GDALClose(GDALDataset::ToHandle(ds));
  EXPECT_TRUE(MakeWriteGeoRasterOptions("COG", {}, "-of").cloud_optimized);
  try {
    MakeWriteGeoRasterOptions("PNG", {}, "-of");
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("(-of=PNG)"));
  }
  try {
    MakeWriteGeoRasterOptions("COG", {"TILED=YES"}, "-of");  // a GTiff option, not a COG one
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("'TILED' is unknown to the GDAL COG driver"));
  }
  EXPECT_THROW(MakeWriteGeoRasterOptions("COG", {"=1"}, "-of"), ConfigError);
}

TEST(RasterIo, WriteIntoMissingFolderFailsCleanlyAndLeavesNothing) {
  test::TempDir tmp;
  const std::string path = (tmp / "no_such_dir" / "dsm.tif").string();
  try {
    WriteGeoRaster(path, MakeRaster());
    FAIL() << "expected IoError";
  } catch (const IoError& e) {
    EXPECT_THAT(e.what(), HasSubstr("io: cannot write '" + path + "'"));
    EXPECT_THAT(e.what(), HasSubstr("does not exist"));
  }
  EXPECT_FALSE(fs::exists(path));
}

TEST(RasterIo, FailedWriteKeepsThePreviousFileIntact) {
  test::TempDir tmp;
  const std::string path = (tmp / "dsm.tif").string();
  WriteGeoRaster(path, MakeRaster());
  const auto size_before = fs::file_size(path);
  // A folder squatting on the temporary name makes GDAL's create fail.
  fs::create_directory(path + ".tmp");
  EXPECT_THROW(WriteGeoRaster(path, MakeRaster()), IoError);
  EXPECT_EQ(fs::file_size(path), size_before);
  EXPECT_TRUE(std::isfinite(ReadGeoRaster(path).data.at(0, 0, 0)));
}

TEST(RasterIo, NodataOfIntegerAndFloat64FilesBecomesNaN) {
  test::TempDir tmp;
  GDALDriver* gtiff = GetGDALDriverManager()->GetDriverByName("GTiff");
  for (const GDALDataType type : {GDT_Int16, GDT_Float64}) {
    const std::string path = (tmp / ("nd_" + std::to_string(type) + ".tif")).string();
    GDALDataset* ds = gtiff->Create(path.c_str(), 4, 3, 1, type, nullptr);
    ASSERT_NE(ds, nullptr);
    double values[12];
    for (int i = 0; i < 12; ++i) values[i] = i;
    values[5] = -9999.0;
    ds->GetRasterBand(1)->SetNoDataValue(-9999.0);
    ASSERT_EQ(ds->GetRasterBand(1)->RasterIO(
                  GF_Write, 0, 0, 4, 3, values, 4, 3, GDT_Float64, 0, 0, nullptr),
              CE_None);
    GDALClose(GDALDataset::ToHandle(ds));
    const GeoRaster r = ReadGeoRaster(path);
    EXPECT_TRUE(std::isnan(r.data.at(0, 1, 1))) << "type " << type;
    EXPECT_FLOAT_EQ(r.data.at(0, 2, 3), 11.0f);
    EXPECT_FALSE(r.has_geotransform);
    EXPECT_TRUE(r.crs_wkt.empty());
    EXPECT_DOUBLE_EQ(r.file_nodata, -9999.0);
  }
}

TEST(RasterIo, MissingFileIsInputError) {
  EXPECT_THROW(ReadGeoRaster("/nonexistent/dsm.tif"), InputError);
}

TEST(RasterIo, ParseResamplingRejectsUnknownNames) {
  EXPECT_EQ(ParseResampling("near"), Resampling::kNearest);
  EXPECT_EQ(ParseResampling("bilinear"), Resampling::kBilinear);
  try {
    ParseResampling("lanczos9");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("resampling=lanczos9"));
  }
}

TEST(WarpToGrid, AlignedGridsAreCopiedExactlyWithNaNOutside) {
  const GeoRaster src = MakeRaster();
  RasterGrid target = GridOf(src);
  target.width = 10;
  target.height = 5;
  target.geotransform[0] += 3 * 0.5;   // 3 columns right
  target.geotransform[3] -= 28 * 0.5;  // 28 rows down: rows 28, 29 inside, the rest outside
  const GeoRaster out = WarpToGrid(src, target, Resampling::kBilinear);
  EXPECT_EQ(out.data.at(1, 0, 0), src.data.at(1, 28, 3));
  EXPECT_EQ(out.data.at(0, 1, 9), src.data.at(0, 29, 12));
  EXPECT_TRUE(std::isnan(out.data.at(0, 2, 0)));
  EXPECT_TRUE(IsSameCrs(out.crs_wkt, src.crs_wkt));
}

TEST(WarpToGrid, CellAlignmentNeedsWholePixelOffsetsAndTheSameCrs) {
  const RasterGrid grid = GridOf(MakeRaster());
  RasterGrid other = grid;
  other.geotransform[0] += 2 * 0.5;
  EXPECT_TRUE(IsCellAligned(grid, other));
  other.geotransform[0] += 0.25;
  EXPECT_FALSE(IsCellAligned(grid, other));
  other = grid;
  other.crs_wkt = CrsWktFromUserInput("EPSG:32618", "test");
  EXPECT_FALSE(IsCellAligned(grid, other));
}

TEST(WarpToGrid, HalfPixelOffsetBilinearAveragesAndNearestPicksACell) {
  GeoRaster src = MakeRaster();
  src.data.at(0, 3, 4) = 4.0f + 1.5f;  // no NaN here: the ramp x + 0.5 y everywhere
  RasterGrid target = GridOf(src);
  target.width = 20;
  target.height = 10;
  target.geotransform[0] += 0.25;  // half a pixel right
  const GeoRaster bilinear = WarpToGrid(src, target, Resampling::kBilinear);
  // Bilinear on a linear ramp is exact: value at column 5.5 of row 2 = 5.5 + 1.
  EXPECT_NEAR(bilinear.data.at(0, 2, 5), 6.5f, 1e-4);
  const GeoRaster nearest = WarpToGrid(src, target, Resampling::kNearest);
  const float v = nearest.data.at(0, 2, 5);
  EXPECT_TRUE(v == 6.0f || v == 7.0f) << v;
}

TEST(WarpToGrid, ReprojectionRoundTripThroughDegreesKeepsHeights) {
  GeoRaster src = MakeRaster();
  RasterGrid geographic;
  geographic.crs_wkt = CrsWktFromUserInput("EPSG:4326", "test");
  const auto b = GridBoundsIn(GridOf(src), geographic.crs_wkt);
  geographic.width = 60;
  geographic.height = 45;
  geographic.geotransform = {b[0], (b[2] - b[0]) / 60, 0.0, b[3], 0.0, -(b[3] - b[1]) / 45};
  const GeoRaster degrees = WarpToGrid(src, geographic, Resampling::kNearest);
  EXPECT_TRUE(IsGeographicCrs(degrees.crs_wkt));
  const GeoRaster back = WarpToGrid(degrees, GridOf(src), Resampling::kNearest);
  int close = 0, finite = 0;
  for (int y = 2; y < 28; ++y)
    for (int x = 2; x < 38; ++x) {
      const float v = back.data.at(1, y, x);
      if (!std::isfinite(v)) continue;
      ++finite;
      if (std::abs(v - src.data.at(1, y, x)) <= 1.0f) ++close;
    }
  EXPECT_GT(finite, 900);
  EXPECT_EQ(close, finite);
}

TEST(WarpToGrid, NaNSourceCellsStayNoData) {
  GeoRaster src = MakeRaster();
  for (float& v : src.data.data()) v = kNaN;
  RasterGrid target = GridOf(src);
  target.geotransform[0] += 0.1;
  const GeoRaster out = WarpToGrid(src, target, Resampling::kBilinear);
  for (const float v : out.data.data()) ASSERT_TRUE(std::isnan(v));
}

TEST(Crs, LabelsAndGeographicTest) {
  EXPECT_EQ(CrsLabel(CrsWktFromUserInput("EPSG:32617", "f")), "EPSG:32617");
  EXPECT_EQ(CrsLabel(""), "none");
  EXPECT_TRUE(IsGeographicCrs(CrsWktFromUserInput("EPSG:4326", "f")));
  EXPECT_FALSE(IsGeographicCrs(CrsWktFromUserInput("EPSG:32617", "f")));
  try {
    CrsWktFromUserInput("EPSG:99999999", "--truth-srs");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("--truth-srs=EPSG:99999999"));
  }
}

}  // namespace
}  // namespace eogs::io
