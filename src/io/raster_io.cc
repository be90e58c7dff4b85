#include "io/raster_io.h"

#include "io/gdal_raii.h"
#include "util/error.h"

#include <cpl_conv.h>
#include <cpl_string.h>
#include <gdal_utils.h>
#include <ogr_spatialref.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <system_error>

namespace eogs::io {
namespace {

namespace fs = std::filesystem;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

struct SrsDeleter {
  void operator()(OGRSpatialReference* srs) const {
    OGRSpatialReference::DestroySpatialReference(srs);
  }
};

// Parses WKT (or any user CRS text) into an SRS with the traditional GIS axis order (x = easting
// or longitude), which is what geotransforms assume. Returns false on failure.
bool ImportCrs(const std::string& text, OGRSpatialReference* srs) {
  if (srs->SetFromUserInput(text.c_str()) != OGRERR_NONE) return false;
  srs->SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  return true;
}

std::string ExportWkt(const OGRSpatialReference& srs) {
  char* wkt = nullptr;
  const char* const options[] = {"FORMAT=WKT2_2018", nullptr};
  srs.exportToWkt(&wkt, options);
  std::string result = wkt != nullptr ? wkt : "";
  CPLFree(wkt);
  return result;
}

int EpsgOf(const OGRSpatialReference& srs) {
  std::unique_ptr<OGRSpatialReference, SrsDeleter> copy(srs.Clone());
  const char* authority = copy->GetAuthorityName(nullptr);
  if (authority == nullptr) {
    copy->AutoIdentifyEPSG();
    authority = copy->GetAuthorityName(nullptr);
  }
  if (authority == nullptr || !EQUAL(authority, "EPSG")) return 0;
  const char* code = copy->GetAuthorityCode(nullptr);
  return code != nullptr ? std::atoi(code) : 0;
}

// An in-memory GDAL dataset holding `data` with the given georeferencing; NaN is nodata.
DatasetPtr MakeMemDataset(const util::ImageF& data,
                          const std::array<double, 6>* geotransform,
                          const std::string& crs_wkt) {
  GDALDriver* mem = GetGDALDriverManager()->GetDriverByName("MEM");
  EOGS_CHECK(mem != nullptr) << "GDAL MEM driver missing (GDALAllRegister not called?)";
  DatasetPtr ds(
      mem->Create("", data.width(), data.height(), data.channels(), GDT_Float32, nullptr));
  EOGS_CHECK(ds != nullptr);
  for (int b = 0; b < data.channels(); ++b) {
    GDALRasterBand* band = ds->GetRasterBand(b + 1);
    band->SetNoDataValue(std::numeric_limits<double>::quiet_NaN());
    const CPLErr err = band->RasterIO(GF_Write,
                                      0,
                                      0,
                                      data.width(),
                                      data.height(),
                                      const_cast<float*>(data.plane(b)),
                                      data.width(),
                                      data.height(),
                                      GDT_Float32,
                                      0,
                                      0,
                                      nullptr);
    EOGS_CHECK(err == CE_None);
  }
  if (geotransform != nullptr) ds->SetGeoTransform(const_cast<double*>(geotransform->data()));
  if (!crs_wkt.empty()) {
    OGRSpatialReference srs;
    if (ImportCrs(crs_wkt, &srs)) ds->SetSpatialRef(&srs);
  }
  return ds;
}

// Stores exact STATISTICS_MINIMUM/MAXIMUM/MEAN/STDDEV (and VALID_PERCENT) on every band of
// `dataset` holding `data`, NaN cells excluded; a band without a finite cell gets none.
void ComputeBandStatistics(const util::ImageF& data, GDALDataset* dataset) {
  for (int b = 0; b < data.channels(); ++b) {
    const float* plane = data.plane(b);
    const std::size_t size = static_cast<std::size_t>(data.width()) * data.height();
    if (std::none_of(plane, plane + size, [](float v) { return std::isfinite(v); })) continue;
    double min = 0.0, max = 0.0, mean = 0.0, stddev = 0.0;
    const CPLErr err = dataset->GetRasterBand(b + 1)->ComputeStatistics(
        FALSE, &min, &max, &mean, &stddev, nullptr, nullptr);
    EOGS_CHECK(err == CE_None) << "GDAL statistics of a band with finite cells failed";
  }
}

void ReadBandsInto(GDALDataset& ds, util::ImageF* data) {
  for (int b = 0; b < data->channels(); ++b) {
    const CPLErr err = ds.GetRasterBand(b + 1)->RasterIO(GF_Read,
                                                         0,
                                                         0,
                                                         data->width(),
                                                         data->height(),
                                                         data->plane(b),
                                                         data->width(),
                                                         data->height(),
                                                         GDT_Float32,
                                                         0,
                                                         0,
                                                         nullptr);
    EOGS_CHECK(err == CE_None);
  }
}

bool NearInteger(double v, double* rounded) {
  *rounded = std::round(v);
  return std::abs(v - *rounded) <= 1e-6;
}

// True when target pixels are source pixels shifted by a whole (col_offset, row_offset).
bool AlignedOffset(const RasterGrid& source,
                   const RasterGrid& target,
                   long* col_offset,
                   long* row_offset) {
  const auto& s = source.geotransform;
  const auto& t = target.geotransform;
  if (s[2] != 0.0 || s[4] != 0.0 || t[2] != 0.0 || t[4] != 0.0) return false;
  if (std::abs(s[1] - t[1]) > 1e-9 * std::abs(s[1]) ||
      std::abs(s[5] - t[5]) > 1e-9 * std::abs(s[5]))
    return false;
  if (!source.crs_wkt.empty() && !target.crs_wkt.empty() &&
      !IsSameCrs(source.crs_wkt, target.crs_wkt))
    return false;
  double col = 0.0;
  double row = 0.0;
  if (!NearInteger((t[0] - s[0]) / s[1], &col) || !NearInteger((t[3] - s[3]) / s[5], &row))
    return false;
  *col_offset = static_cast<long>(col);
  *row_offset = static_cast<long>(row);
  return true;
}

}  // namespace

GeoRaster ReadGeoRaster(const std::string& path) {
  DatasetPtr ds = OpenRaster(path);
  ScopedGdalErrorCapture capture;
  const int width = ds->GetRasterXSize();
  const int height = ds->GetRasterYSize();
  const int bands = ds->GetRasterCount();
  GeoRaster raster;
  raster.data = util::ImageF(bands, height, width);
  std::vector<double> buffer(static_cast<std::size_t>(width) * height);  // [H, W]
  for (int b = 0; b < bands; ++b) {
    GDALRasterBand* band = ds->GetRasterBand(b + 1);
    int has_nodata = 0;
    const double nodata = band->GetNoDataValue(&has_nodata);
    if (b == 0) {
      raster.has_file_nodata = has_nodata != 0;
      raster.file_nodata = nodata;
    }
    if (band->RasterIO(GF_Read,
                       0,
                       0,
                       width,
                       height,
                       buffer.data(),
                       width,
                       height,
                       GDT_Float64,
                       0,
                       0,
                       nullptr) != CE_None) {
      throw InputError("io: cannot read band " + std::to_string(b + 1) + " of '" + path +
                       "': " + capture.last_error());
    }
    float* out = raster.data.plane(b);
    const bool nan_nodata = has_nodata != 0 && std::isnan(nodata);
    for (std::size_t i = 0; i < buffer.size(); ++i) {
      const double v = buffer[i];
      const bool missing = has_nodata != 0 && (nan_nodata ? std::isnan(v) : v == nodata);
      out[i] = missing ? kNaN : static_cast<float>(v);
    }
    raster.band_descriptions.emplace_back(band->GetDescription());
    raster.band_units.emplace_back(band->GetUnitType());
  }
  raster.has_geotransform = ds->GetGeoTransform(raster.geotransform.data()) == CE_None;
  if (const OGRSpatialReference* srs = ds->GetSpatialRef(); srs != nullptr && !srs->IsEmpty()) {
    raster.crs_wkt = ExportWkt(*srs);
    raster.epsg = EpsgOf(*srs);
  }
  if (char** md = ds->GetMetadata(); md != nullptr) {
    for (int i = 0; md[i] != nullptr; ++i) {
      char* key = nullptr;
      const char* value = CPLParseNameValue(md[i], &key);
      if (key != nullptr && value != nullptr) raster.metadata[key] = value;
      CPLFree(key);
    }
  }
  return raster;
}

void WriteGeoRaster(const std::string& path,
                    const GeoRaster& raster,
                    const WriteGeoRasterOptions& options) {
  auto fail = [&path](const std::string& why) {
    throw IoError("io: cannot write '" + path + "': " + why);
  };
  if (raster.data.empty()) fail("the raster is empty");
  const fs::path target(path);
  const fs::path folder = target.has_parent_path() ? target.parent_path() : fs::path(".");
  if (!fs::is_directory(folder)) fail("folder '" + folder.string() + "' does not exist");
  const std::string temporary = path + ".tmp";

  ScopedGdalErrorCapture capture;
  DatasetPtr source = MakeMemDataset(
      raster.data, raster.has_geotransform ? &raster.geotransform : nullptr, raster.crs_wkt);
  for (int b = 0; b < raster.bands(); ++b) {
    GDALRasterBand* band = source->GetRasterBand(b + 1);
    if (b < static_cast<int>(raster.band_descriptions.size()))
      band->SetDescription(raster.band_descriptions[b].c_str());
    if (b < static_cast<int>(raster.band_units.size()))
      band->SetUnitType(raster.band_units[b].c_str());
  }
  for (const auto& [key, value] : raster.metadata) {
    source->SetMetadataItem(key.c_str(), value.c_str());
  }
  source->SetMetadataItem(GDALMD_AREA_OR_POINT, GDALMD_AOP_AREA);
  if (options.compute_statistics) ComputeBandStatistics(raster.data, source.get());

  CPLStringList creation;
  GDALDriver* driver = nullptr;
  if (options.cloud_optimized) {
    driver = GetGDALDriverManager()->GetDriverByName("COG");
    creation.SetNameValue("COMPRESS", "DEFLATE");
    creation.SetNameValue("PREDICTOR", "YES");  // floating-point predictor (3) for Float32
    creation.SetNameValue("BLOCKSIZE", "256");  // a 512 px tile still gets one overview
    creation.SetNameValue("OVERVIEWS", "AUTO");
    creation.SetNameValue("RESAMPLING", "AVERAGE");  // NaN-aware overview averaging
  } else {
    driver = GetGDALDriverManager()->GetDriverByName("GTiff");
    creation.SetNameValue("TILED", "YES");
    creation.SetNameValue("BLOCKXSIZE", "256");
    creation.SetNameValue("BLOCKYSIZE", "256");
    creation.SetNameValue("COMPRESS", "DEFLATE");
    creation.SetNameValue("PREDICTOR", "3");
  }
  if (driver == nullptr) fail("GDAL GeoTIFF/COG driver not available");
  for (const std::string& option : options.creation_options) {
    char* key = nullptr;
    const char* value = CPLParseNameValue(option.c_str(), &key);
    if (key == nullptr || value == nullptr) {
      CPLFree(key);
      fail("creation option '" + option + "' is not KEY=VALUE");
    }
    creation.SetNameValue(key, value);
    CPLFree(key);
  }

  auto remove_temporary = [&temporary] {
    std::error_code ec;
    fs::remove(temporary, ec);
    fs::remove(temporary + ".aux.xml", ec);
  };
  DatasetPtr written(driver->CreateCopy(
      temporary.c_str(), source.get(), FALSE, creation.List(), nullptr, nullptr));
  if (!written) {
    remove_temporary();
    fail(capture.last_error().empty() ? "GDAL could not create the file" : capture.last_error());
  }
  written.reset();  // flushes and closes; a full disk shows up as an error here
  if (!capture.last_error().empty()) {
    remove_temporary();
    fail(capture.last_error());
  }
  std::error_code ec;
  fs::rename(temporary, target, ec);
  if (ec) {
    remove_temporary();
    fail(ec.message());
  }
  if (fs::exists(temporary + ".aux.xml")) fs::rename(temporary + ".aux.xml", path + ".aux.xml", ec);
}

WriteGeoRasterOptions MakeWriteGeoRasterOptions(const std::string& format,
                                                const std::vector<std::string>& creation_options,
                                                const std::string& field) {
  WriteGeoRasterOptions options;
  if (EQUAL(format.c_str(), "COG")) {
    options.cloud_optimized = true;
  } else if (EQUAL(format.c_str(), "GTiff")) {
    options.cloud_optimized = false;
  } else {
    throw ConfigError("io: unsupported raster output format '" + format +
                      "'; expected COG or GTiff (" + field + "=" + format + ")");
  }
  GDALDriver* driver =
      GetGDALDriverManager()->GetDriverByName(options.cloud_optimized ? "COG" : "GTiff");
  if (driver == nullptr) {
    throw ConfigError("io: the GDAL driver " + format + " is not available (" + field + "=" +
                      format + ")");
  }
  const char* known_xml = driver->GetMetadataItem(GDAL_DMD_CREATIONOPTIONLIST);
  const std::string known = CPLString(known_xml != nullptr ? known_xml : "").toupper();
  for (const std::string& option : creation_options) {
    const std::size_t equals = option.find('=');
    if (equals == std::string::npos || equals == 0) {
      throw ConfigError("io: creation option '" + option + "' is not KEY=VALUE (-co=" + option +
                        ")");
    }
    const std::string key = CPLString(option.substr(0, equals)).toupper();
    if (known.find("NAME='" + key + "'") == std::string::npos &&
        known.find("NAME=\"" + key + "\"") == std::string::npos) {
      throw ConfigError("io: creation option '" + key + "' is unknown to the GDAL " + format +
                        " driver; expected one listed by 'gdalinfo --format " + format +
                        "' (-co=" + option + ")");
    }
    options.creation_options.push_back(option);
  }
  return options;
}

Resampling ParseResampling(const std::string& name) {
  if (name == "near" || name == "nearest") return Resampling::kNearest;
  if (name == "bilinear") return Resampling::kBilinear;
  if (name == "cubic") return Resampling::kCubic;
  if (name == "average") return Resampling::kAverage;
  throw ConfigError("io: unknown resampling method '" + name +
                    "'; expected near, bilinear, cubic or average (resampling=" + name + ")");
}

const char* ResamplingName(Resampling resampling) {
  switch (resampling) {
    case Resampling::kNearest:
      return "near";
    case Resampling::kBilinear:
      return "bilinear";
    case Resampling::kCubic:
      return "cubic";
    case Resampling::kAverage:
      return "average";
  }
  return "bilinear";
}

RasterGrid GridOf(const GeoRaster& raster) {
  return RasterGrid{raster.width(), raster.height(), raster.geotransform, raster.crs_wkt};
}

bool IsCellAligned(const RasterGrid& source, const RasterGrid& target) {
  long col_offset = 0;
  long row_offset = 0;
  return AlignedOffset(source, target, &col_offset, &row_offset);
}

GeoRaster WarpToGrid(const GeoRaster& source, const RasterGrid& target, Resampling resampling) {
  EOGS_CHECK(source.has_geotransform) << "WarpToGrid needs a georeferenced source";
  GeoRaster result;
  result.geotransform = target.geotransform;
  result.has_geotransform = true;
  result.crs_wkt = target.crs_wkt;
  result.epsg = target.crs_wkt.empty() ? 0 : EpsgOfCrs(target.crs_wkt);
  result.band_descriptions = source.band_descriptions;
  result.band_units = source.band_units;
  result.metadata = source.metadata;
  result.data = util::ImageF(source.bands(), target.height, target.width, kNaN);

  long col_offset = 0;
  long row_offset = 0;
  if (AlignedOffset(GridOf(source), target, &col_offset, &row_offset)) {
    for (int b = 0; b < source.bands(); ++b) {
      for (int row = 0; row < target.height; ++row) {
        const long src_row = row + row_offset;
        if (src_row < 0 || src_row >= source.height()) continue;
        for (int col = 0; col < target.width; ++col) {
          const long src_col = col + col_offset;
          if (src_col < 0 || src_col >= source.width()) continue;
          result.data.at(b, row, col) =
              source.data.at(b, static_cast<int>(src_row), static_cast<int>(src_col));
        }
      }
    }
    return result;
  }

  // Reproject only when both sides name a CRS (otherwise both are taken to share coordinates).
  const bool reproject = !source.crs_wkt.empty() && !target.crs_wkt.empty();
  ScopedGdalErrorCapture capture;
  DatasetPtr src =
      MakeMemDataset(source.data, &source.geotransform, reproject ? source.crs_wkt : std::string());
  DatasetPtr dst =
      MakeMemDataset(result.data, &target.geotransform, reproject ? target.crs_wkt : std::string());
  // -et 0: exact transformation per pixel (no approximation of the reprojection).
  const char* const argv[] = {"-r",
                              ResamplingName(resampling),
                              "-srcnodata",
                              "nan",
                              "-dstnodata",
                              "nan",
                              "-et",
                              "0",
                              "-wo",
                              "INIT_DEST=NO_DATA",
                              nullptr};
  std::unique_ptr<GDALWarpAppOptions, decltype(&GDALWarpAppOptionsFree)> warp_options(
      GDALWarpAppOptionsNew(const_cast<char**>(argv), nullptr), &GDALWarpAppOptionsFree);
  EOGS_CHECK(warp_options != nullptr) << capture.last_error();
  GDALDatasetH sources[] = {GDALDataset::ToHandle(src.get())};
  int usage_error = 0;
  GDALDatasetH out = GDALWarp(
      nullptr, GDALDataset::ToHandle(dst.get()), 1, sources, warp_options.get(), &usage_error);
  if (out == nullptr) {
    throw InputError(
        "io: cannot resample the raster onto the target grid: " +
        (capture.last_error().empty() ? std::string("GDAL warp failed") : capture.last_error()));
  }
  ReadBandsInto(*dst, &result.data);
  return result;
}

std::string CrsWktFromUserInput(const std::string& text, const std::string& field) {
  OGRSpatialReference srs;
  ScopedGdalErrorCapture capture;
  if (text.empty() || !ImportCrs(text, &srs)) {
    throw ConfigError("io: cannot interpret '" + text +
                      "' as a coordinate reference system; expected e.g. EPSG:32617 (" + field +
                      "=" + text + ")");
  }
  return ExportWkt(srs);
}

int EpsgOfCrs(const std::string& crs_wkt) {
  OGRSpatialReference srs;
  ScopedGdalErrorCapture capture;
  if (crs_wkt.empty() || !ImportCrs(crs_wkt, &srs)) return 0;
  return EpsgOf(srs);
}

bool IsGeographicCrs(const std::string& crs_wkt) {
  OGRSpatialReference srs;
  ScopedGdalErrorCapture capture;
  if (crs_wkt.empty() || !ImportCrs(crs_wkt, &srs)) return false;
  return srs.IsGeographic();
}

bool IsSameCrs(const std::string& a_wkt, const std::string& b_wkt) {
  if (a_wkt.empty() || b_wkt.empty()) return false;
  if (a_wkt == b_wkt) return true;
  OGRSpatialReference a;
  OGRSpatialReference b;
  ScopedGdalErrorCapture capture;
  if (!ImportCrs(a_wkt, &a) || !ImportCrs(b_wkt, &b)) return false;
  const char* const criteria[] = {"IGNORE_DATA_AXIS_TO_SRS_AXIS_MAPPING=YES",
                                  "CRITERION=EQUIVALENT_EXCEPT_AXIS_ORDER_GEOGCRS",
                                  nullptr};
  return a.IsSame(&b, criteria);
}

std::string CrsLabel(const std::string& crs_wkt) {
  if (crs_wkt.empty()) return "none";
  OGRSpatialReference srs;
  ScopedGdalErrorCapture capture;
  if (!ImportCrs(crs_wkt, &srs)) return "unreadable CRS";
  if (const int epsg = EpsgOf(srs); epsg != 0) return "EPSG:" + std::to_string(epsg);
  const char* name = srs.GetName();
  return name != nullptr ? name : "unnamed CRS";
}

std::array<double, 4> GridBounds(const RasterGrid& grid) {
  const auto& gt = grid.geotransform;
  std::array<double, 4> bounds = {std::numeric_limits<double>::infinity(),
                                  std::numeric_limits<double>::infinity(),
                                  -std::numeric_limits<double>::infinity(),
                                  -std::numeric_limits<double>::infinity()};
  for (const double col : {0.0, static_cast<double>(grid.width)}) {
    for (const double row : {0.0, static_cast<double>(grid.height)}) {
      const double x = gt[0] + col * gt[1] + row * gt[2];
      const double y = gt[3] + col * gt[4] + row * gt[5];
      bounds[0] = std::min(bounds[0], x);
      bounds[1] = std::min(bounds[1], y);
      bounds[2] = std::max(bounds[2], x);
      bounds[3] = std::max(bounds[3], y);
    }
  }
  return bounds;
}

std::array<double, 4> GridBoundsIn(const RasterGrid& grid, const std::string& target_crs_wkt) {
  const std::array<double, 4> own = GridBounds(grid);
  if (grid.crs_wkt.empty() || target_crs_wkt.empty() || IsSameCrs(grid.crs_wkt, target_crs_wkt))
    return own;
  ScopedGdalErrorCapture capture;
  OGRSpatialReference source;
  OGRSpatialReference target;
  if (!ImportCrs(grid.crs_wkt, &source) || !ImportCrs(target_crs_wkt, &target)) {
    throw InputError("io: cannot read the CRS of the raster: " + capture.last_error());
  }
  std::unique_ptr<OGRCoordinateTransformation> transform(
      OGRCreateCoordinateTransformation(&source, &target));
  std::array<double, 4> out{};
  if (transform == nullptr ||
      !transform->TransformBounds(
          own[0], own[1], own[2], own[3], &out[0], &out[1], &out[2], &out[3], 21) ||
      !std::all_of(out.begin(), out.end(), [](double v) { return std::isfinite(v); })) {
    throw InputError("io: cannot transform the extent [" + std::to_string(own[0]) + ", " +
                     std::to_string(own[1]) + ", " + std::to_string(own[2]) + ", " +
                     std::to_string(own[3]) + "] from " + CrsLabel(grid.crs_wkt) + " to " +
                     CrsLabel(target_crs_wkt) + ": " + capture.last_error());
  }
  return out;
}

}  // namespace eogs::io
