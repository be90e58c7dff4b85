#include "io/image_info.h"

#include "io/dataset_json.h"
#include "io/gdal_raii.h"
#include "io/metadata_text.h"
#include "io/rpc_io.h"
#include "util/error.h"

#include <cpl_string.h>
#include <gdal_alg.h>
#include <gdal_priv.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>

namespace eogs::io {
namespace {

namespace fs = std::filesystem;

bool IsJsonPath(const std::string& path) {
  return EqualsIgnoringCase(fs::path(path).extension().string(), ".json");
}

std::string FormatDegrees(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

// Rows read per RasterIO call while scanning: bounded memory on large scenes.
constexpr int kScanRows = 64;

PixelValidity ScanPixels(GDALDataset& dataset, const std::string& path) {
  const int width = dataset.GetRasterXSize();
  const int height = dataset.GetRasterYSize();
  const int bands = dataset.GetRasterCount();
  PixelValidity validity;
  int has_nodata = 0;
  const double nodata = dataset.GetRasterBand(1)->GetNoDataValue(&has_nodata);
  if (has_nodata) validity.nodata = nodata;
  const double empty_value = has_nodata ? nodata : 0.0;
  const bool nodata_is_nan = has_nodata && std::isnan(nodata);
  double min_dn = std::numeric_limits<double>::infinity();
  double max_dn = -std::numeric_limits<double>::infinity();
  std::vector<float> buffer;  // [bands, rows, W]
  ScopedGdalErrorCapture capture;
  for (int y0 = 0; y0 < height; y0 += kScanRows) {
    const int rows = std::min(kScanRows, height - y0);
    const std::size_t plane = static_cast<std::size_t>(rows) * width;
    buffer.resize(plane * bands);
    const CPLErr err = dataset.RasterIO(GF_Read,
                                        0,
                                        y0,
                                        width,
                                        rows,
                                        buffer.data(),
                                        width,
                                        rows,
                                        GDT_Float32,
                                        bands,
                                        nullptr,
                                        0,
                                        0,
                                        0,
                                        nullptr);
    if (err != CE_None) {
      throw InputError("io: cannot read the pixels of '" + path +
                       "'; expected a complete raster, the file may be truncated (rows=" +
                       std::to_string(y0) + "-" + std::to_string(y0 + rows - 1) +
                       ", GDAL: " + capture.last_error() + ") [" + path + "]");
    }
    for (std::size_t p = 0; p < plane; ++p) {
      bool empty = true;
      for (int b = 0; b < bands; ++b) {
        const float v = buffer[static_cast<std::size_t>(b) * plane + p];
        if (!std::isfinite(v)) {
          ++validity.nonfinite_count;
          if (!(nodata_is_nan && std::isnan(v))) empty = false;
          continue;
        }
        min_dn = std::min(min_dn, static_cast<double>(v));
        max_dn = std::max(max_dn, static_cast<double>(v));
        if (nodata_is_nan || v != empty_value) empty = false;
      }
      if (empty) ++validity.empty_count;
    }
  }
  validity.scanned = true;
  validity.pixel_count = static_cast<std::int64_t>(width) * height;
  validity.min_dn = std::isfinite(min_dn) ? min_dn : 0;
  validity.max_dn = std::isfinite(max_dn) ? max_dn : 0;
  return validity;
}

// Without a full scan, the first and last rows are still read: a truncated file fails there.
void ReadEdgeRows(GDALDataset& dataset, const std::string& path) {
  const int width = dataset.GetRasterXSize();
  const int bands = dataset.GetRasterCount();
  std::vector<float> row(static_cast<std::size_t>(width) * bands);
  ScopedGdalErrorCapture capture;
  for (const int y : {0, dataset.GetRasterYSize() - 1}) {
    if (dataset.RasterIO(GF_Read,
                         0,
                         y,
                         width,
                         1,
                         row.data(),
                         width,
                         1,
                         GDT_Float32,
                         bands,
                         nullptr,
                         0,
                         0,
                         0,
                         nullptr) != CE_None) {
      throw InputError("io: cannot read the pixels of '" + path +
                       "'; expected a complete raster, the file may be truncated (rows=" +
                       std::to_string(y) + ", GDAL: " + capture.last_error() + ") [" + path + "]");
    }
  }
}

// 8 for Byte; for 16-bit storage the declared depth (GDAL NBITS, else the NITF ABPP), else the
// data range (max DN <= 2047: 11 bits, the WorldView-3 depth); otherwise the storage size.
BitDepth DetectBitDepth(GDALDataset& dataset, std::optional<double> max_dn) {
  GDALRasterBand* band = dataset.GetRasterBand(1);
  const GDALDataType type = band->GetRasterDataType();
  const int storage_bits = GDALGetDataTypeSizeBits(type);
  if (type == GDT_Byte) return {8, "data_type"};
  if (type != GDT_UInt16 && type != GDT_Int16) return {storage_bits, "data_type"};
  if (const char* nbits = band->GetMetadataItem("NBITS", "IMAGE_STRUCTURE")) {
    const int bits = std::atoi(nbits);
    if (bits > 0 && bits <= 16) return {bits, "nbits_metadata"};
  }
  if (const char* abpp = dataset.GetMetadataItem("NITF_ABPP")) {
    const int bits = std::atoi(abpp);
    if (bits > 8 && bits <= 16) return {bits, "nitf_abpp"};
  }
  if (max_dn) return {*max_dn <= 2047 ? 11 : 16, "data_range"};
  return {storage_bits, "data_type"};
}

GDALRPCInfoV2 ToGdal(const camera::RpcCoefficients& rpc) {
  GDALRPCInfoV2 info{};
  info.dfLINE_OFF = rpc.line_off;
  info.dfSAMP_OFF = rpc.samp_off;
  info.dfLAT_OFF = rpc.lat_off;
  info.dfLONG_OFF = rpc.long_off;
  info.dfHEIGHT_OFF = rpc.height_off;
  info.dfLINE_SCALE = rpc.line_scale;
  info.dfSAMP_SCALE = rpc.samp_scale;
  info.dfLAT_SCALE = rpc.lat_scale;
  info.dfLONG_SCALE = rpc.long_scale;
  info.dfHEIGHT_SCALE = rpc.height_scale;
  std::copy(rpc.line_num.begin(), rpc.line_num.end(), info.adfLINE_NUM_COEFF);
  std::copy(rpc.line_den.begin(), rpc.line_den.end(), info.adfLINE_DEN_COEFF);
  std::copy(rpc.samp_num.begin(), rpc.samp_num.end(), info.adfSAMP_NUM_COEFF);
  std::copy(rpc.samp_den.begin(), rpc.samp_den.end(), info.adfSAMP_DEN_COEFF);
  info.dfMIN_LONG = std::isnan(rpc.min_long) ? -180 : rpc.min_long;
  info.dfMIN_LAT = std::isnan(rpc.min_lat) ? -90 : rpc.min_lat;
  info.dfMAX_LONG = std::isnan(rpc.max_long) ? 180 : rpc.max_long;
  info.dfMAX_LAT = std::isnan(rpc.max_lat) ? 90 : rpc.max_lat;
  info.dfERR_BIAS = -1;
  info.dfERR_RAND = -1;
  return info;
}

// The outer image corners (GDAL pixel/line corner space: (0,0) … (W,H)) localised at the RPC's
// HEIGHT_OFF by GDAL's RPC transformer (the camera module's Localize is not used here so that io
// does not depend on it). Empty when GDAL's inversion fails.
Footprint LocaliseCorners(const camera::RpcCoefficients& rpc,
                          int width,
                          int height,
                          std::vector<std::string>& warnings) {
  Footprint footprint;
  footprint.height_m = rpc.height_off;
  footprint.method = "rpc_corners_at_height_off";
  ScopedGdalErrorCapture capture;
  GDALRPCInfoV2 info = ToGdal(rpc);
  void* transformer = GDALCreateRPCTransformerV2(&info, FALSE, 0.1, nullptr);
  if (transformer == nullptr) {
    warnings.push_back("footprint: GDAL could not build an RPC transformer (" +
                       capture.last_error() + ")");
    return footprint;
  }
  double x[4] = {0, static_cast<double>(width), static_cast<double>(width), 0};
  double y[4] = {0, 0, static_cast<double>(height), static_cast<double>(height)};
  double z[4] = {rpc.height_off, rpc.height_off, rpc.height_off, rpc.height_off};
  int ok[4] = {0, 0, 0, 0};
  GDALRPCTransform(transformer, FALSE, 4, x, y, z, ok);
  GDALDestroyRPCTransformer(transformer);
  if (!(ok[0] && ok[1] && ok[2] && ok[3])) {
    warnings.push_back("footprint: GDAL's RPC localisation of an image corner failed");
    return footprint;
  }
  for (int i = 0; i < 4; ++i) footprint.lon_lat_deg.emplace_back(x[i], y[i]);
  return footprint;
}

DatasetJson ReadMatchingJson(const std::string& json_path, const std::string& raster_path) {
  DatasetJson json = ReadDatasetJson(json_path);
  const std::string name = fs::path(raster_path).filename().string();
  if (json.img != name) {
    throw InputError("io: the JSON describes another image; expected img=" + name +
                     " (img=" + json.img + ") [" + json_path + "]");
  }
  return json;
}

}  // namespace

ImageInfo ReadImageInfo(const std::string& input, const ImageInfoOptions& options) {
  if (options.sun_azimuth_deg.has_value() != options.sun_elevation_deg.has_value()) {
    throw ConfigError(std::string("info: a sun angle given alone; expected both the azimuth and "
                                  "the elevation (") +
                      (options.sun_azimuth_deg ? "sun_elevation_deg" : "sun_azimuth_deg") +
                      "=<missing>)");
  }
  ImageInfo info;
  info.input = input;
  std::optional<DatasetJson> json;
  if (IsJsonPath(input)) {
    json = ReadDatasetJson(input);
    info.path = FindImageForDatasetJson(*json);
  } else {
    info.path = input;
    std::string json_path = options.metadata_json;
    if (json_path.empty() && !options.metadata_dir.empty()) {
      json_path =
          (fs::path(options.metadata_dir) / (fs::path(input).stem().string() + ".json")).string();
    } else if (json_path.empty() && options.auto_metadata_json) {
      json_path = FindDatasetJsonForImage(input);
    }
    if (!json_path.empty()) json = ReadMatchingJson(json_path, input);
  }
  if (json) info.metadata_json = json->path;

  DatasetPtr dataset = OpenRaster(info.path);
  info.driver = dataset->GetDriver() ? dataset->GetDriver()->GetDescription() : "";
  info.width = dataset->GetRasterXSize();
  info.height = dataset->GetRasterYSize();
  info.band_count = dataset->GetRasterCount();
  info.data_type = GDALGetDataTypeName(dataset->GetRasterBand(1)->GetRasterDataType());

  // RPC: an explicit file, else the JSON given as input, else GDAL's, else a metadata JSON's.
  std::optional<RpcReading> rpc;
  if (!options.rpc_file.empty()) {
    rpc = ReadRpcFile(options.rpc_file);
  } else if (IsJsonPath(input) && json->rpc) {
    rpc = RpcReading{*json->rpc, kRpcSourceJson, json->path};
  } else {
    rpc = ReadRasterRpc(info.path);
    if (!rpc && json && json->rpc) rpc = RpcReading{*json->rpc, kRpcSourceJson, json->path};
  }
  if (!rpc) ThrowNoRpc(info.path);
  info.rpc = rpc->coefficients;
  info.rpc_source = rpc->source;
  info.rpc_file = rpc->file;

  // Sun: the command line overrides; else USE00A TRE, .IMD/.XML sidecar, JSON (DESIGN §2).
  if (options.sun_azimuth_deg) {
    const double az = *options.sun_azimuth_deg;
    const double el = *options.sun_elevation_deg;
    if (!(el > 0 && el <= 90) || !(az >= 0 && az < 360)) {
      const bool bad_el = !(el > 0 && el <= 90);
      throw ConfigError(std::string("info: sun angle out of range; expected ") +
                        (bad_el ? "an elevation in (0, 90]" : "an azimuth in [0, 360)") +
                        " degrees (" + (bad_el ? "sun_elevation_deg=" : "sun_azimuth_deg=") +
                        FormatDegrees(bad_el ? el : az) + ")");
    }
    info.sun = SunReading{SunAngles{az, el, kSunSourceUser}, ""};
  } else if (auto own = ReadRasterSunAngles(info.path)) {
    info.sun = own;
  } else if (json && json->sun_azimuth_deg) {
    info.sun = SunReading{
        SunAngles{*json->sun_azimuth_deg, *json->sun_elevation_deg, kSunSourceJson}, json->path};
  }

  info.acquisition_time = ReadRasterAcquisitionTime(info.path);
  if (!info.acquisition_time && json && json->acquisition_time) {
    info.acquisition_time = AcquisitionTime{*json->acquisition_time, kSunSourceJson, json->path};
  }

  if (options.scan_pixels) {
    info.validity = ScanPixels(*dataset, info.path);
  } else {
    ReadEdgeRows(*dataset, info.path);
  }
  info.bit_depth = DetectBitDepth(
      *dataset, info.validity.scanned ? std::optional<double>(info.validity.max_dn) : std::nullopt);

  if (json && json->width > 0 && (json->width != info.width || json->height != info.height)) {
    info.warnings.push_back("the JSON's width x height (" + std::to_string(json->width) + " x " +
                            std::to_string(json->height) + ") differs from the raster's");
  }
  if (!info.sun) info.warnings.push_back("no sun angles; give --sun-az and --sun-el");
  if (info.validity.scanned && info.validity.valid_fraction() == 0) {
    info.warnings.push_back("every pixel is empty (nodata or 0)");
  }
  info.footprint = LocaliseCorners(info.rpc, info.width, info.height, info.warnings);
  return info;
}

std::string ImageInfoJson(const std::vector<ImageInfo>& infos) {
  using nlohmann::json;
  auto or_null = [](double v) { return std::isnan(v) ? json(nullptr) : json(v); };
  json images = json::array();
  for (const ImageInfo& info : infos) {
    const camera::RpcCoefficients& r = info.rpc;
    json rpc = {{"source", info.rpc_source},
                {"file", info.rpc_file},
                {"line_off", r.line_off},
                {"samp_off", r.samp_off},
                {"lat_off", r.lat_off},
                {"long_off", r.long_off},
                {"height_off", r.height_off},
                {"line_scale", r.line_scale},
                {"samp_scale", r.samp_scale},
                {"lat_scale", r.lat_scale},
                {"long_scale", r.long_scale},
                {"height_scale", r.height_scale},
                {"line_num_coeff", r.line_num},
                {"line_den_coeff", r.line_den},
                {"samp_num_coeff", r.samp_num},
                {"samp_den_coeff", r.samp_den},
                {"min_long", or_null(r.min_long)},
                {"min_lat", or_null(r.min_lat)},
                {"max_long", or_null(r.max_long)},
                {"max_lat", or_null(r.max_lat)}};
    json sun = nullptr;
    if (info.sun) {
      sun = {{"azimuth_deg", info.sun->angles.azimuth_deg},
             {"elevation_deg", info.sun->angles.elevation_deg},
             {"source", info.sun->angles.source},
             {"file", info.sun->file}};
    }
    json time = nullptr;
    if (info.acquisition_time) {
      time = {{"utc", info.acquisition_time->iso8601},
              {"source", info.acquisition_time->source},
              {"file", info.acquisition_time->file}};
    }
    json corners = json::array();
    for (const auto& c : info.footprint.lon_lat_deg) corners.push_back({c.x(), c.y()});
    const PixelValidity& v = info.validity;
    json validity = {{"scanned", v.scanned}};
    if (v.scanned) {
      validity.update({{"pixel_count", v.pixel_count},
                       {"empty_count", v.empty_count},
                       {"nonfinite_count", v.nonfinite_count},
                       {"valid_fraction", v.valid_fraction()},
                       {"nodata", v.nodata ? json(*v.nodata) : json(nullptr)},
                       {"min_dn", v.min_dn},
                       {"max_dn", v.max_dn}});
    }
    images.push_back(
        {{"input", info.input},
         {"path", info.path},
         {"metadata_json", info.metadata_json.empty() ? json(nullptr) : json(info.metadata_json)},
         {"driver", info.driver},
         {"width", info.width},
         {"height", info.height},
         {"band_count", info.band_count},
         {"data_type", info.data_type},
         {"bit_depth", {{"bits", info.bit_depth.bits}, {"source", info.bit_depth.source}}},
         {"rpc", rpc},
         {"sun", sun},
         {"acquisition_time", time},
         {"footprint",
          {{"method", info.footprint.method},
           {"height_m", info.footprint.height_m},
           {"lon_lat_deg", corners}}},
         {"validity", validity},
         {"warnings", info.warnings}});
  }
  json document = {{"schema_version", kImageInfoSchemaVersion}, {"images", images}};
  return document.dump(2) + "\n";
}

ImagePixels ReadImagePixels(const std::string& path, const std::vector<int>& bands) {
  DatasetPtr dataset = OpenRaster(path);
  std::vector<int> band_list = bands;
  if (band_list.empty()) {
    for (int b = 1; b <= dataset->GetRasterCount(); ++b) band_list.push_back(b);
  }
  for (int b : band_list) {
    if (b < 1 || b > dataset->GetRasterCount()) {
      throw InputError("io: no such band; expected 1.." +
                       std::to_string(dataset->GetRasterCount()) + " (band=" + std::to_string(b) +
                       ") [" + path + "]");
    }
  }
  const int width = dataset->GetRasterXSize();
  const int height = dataset->GetRasterYSize();
  ImagePixels pixels;
  pixels.dn = util::ImageF(static_cast<int>(band_list.size()), height, width);
  ScopedGdalErrorCapture capture;
  const CPLErr err = dataset->RasterIO(GF_Read,
                                       0,
                                       0,
                                       width,
                                       height,
                                       pixels.dn.data().data(),
                                       width,
                                       height,
                                       GDT_Float32,
                                       static_cast<int>(band_list.size()),
                                       band_list.data(),
                                       0,
                                       0,
                                       0,
                                       nullptr);
  if (err != CE_None) {
    throw InputError("io: cannot read the pixels of '" + path +
                     "'; expected a complete raster, the file may be truncated (GDAL: " +
                     capture.last_error() + ") [" + path + "]");
  }
  std::optional<double> max_dn;
  for (float v : pixels.dn.data()) {
    if (std::isfinite(v)) max_dn = std::max(max_dn.value_or(v), static_cast<double>(v));
  }
  pixels.bit_depth = DetectBitDepth(*dataset, max_dn);
  return pixels;
}

}  // namespace eogs::io
