// What eogs sees in one input image (`eogs info`): raster size, bands, bit depth, RPC camera,
// sun angles, acquisition time, footprint and pixel validity, each value with where it came
// from. Also the raw-DN pixel reader used by training. GDAL stays inside io.
#pragma once

#include "camera/rpc_model.h"
#include "io/sun_io.h"
#include "util/image.h"

#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace eogs::io {

inline constexpr const char* kImageInfoSchemaVersion = "1.0";

// Where the raster's values may come from besides the raster itself. Rules (also in `eogs info
// --help`): an input ending in .json is a research-layout JSON; its image is found with
// FindImageForDatasetJson and its `rpc` is the camera. For a raster input, the JSON is
// `metadata_json` when given, else `<metadata_dir>/<stem>.json` when a folder is given, else the
// automatic FindDatasetJsonForImage (unless `auto_metadata_json` is false); such a JSON only
// supplies values the raster lacks (sun angles, time, and the RPC when GDAL finds none).
struct ImageInfoOptions {
  std::string rpc_file;            // RPC replacing the raster's (.RPB, _RPC.TXT, .json); "" = none
  std::string metadata_json;       // JSON for a raster input; "" = none
  std::string metadata_dir;        // folder of per-image JSONs named <stem>.json; "" = none
  bool auto_metadata_json = true;  // look for the JSON beside the image or in ../rpc_raw/
  std::optional<double> sun_azimuth_deg;    // command-line override, [0, 360)
  std::optional<double> sun_elevation_deg;  // command-line override, (0, 90]
  // Read every pixel for validity (detects any truncation); false reads only the first and last
  // rows (a file cut short fails there) and leaves `validity.scanned` false.
  bool scan_pixels = true;
};

struct BitDepth {
  int bits = 8;        // 8, 11 (in 16-bit storage), 12, 16, 32 ...
  std::string source;  // "data_type", "nbits_metadata", "nitf_abpp", "data_range"
};

struct Footprint {
  std::vector<Eigen::Vector2d> lon_lat_deg;  // [4] outer image corners: (0,0), (W,0), (W,H), (0,H)
  double height_m = 0;                       // ellipsoidal height the corners are localised at
  std::string method;                        // "rpc_corners_at_height_off" (GDAL RPC transformer)
};

// Counts over all bands (a pixel is "empty" when every band is nodata, or 0 without nodata).
struct PixelValidity {
  bool scanned = false;
  std::int64_t pixel_count = 0;
  std::int64_t empty_count = 0;      // all bands == nodata (or 0)
  std::int64_t nonfinite_count = 0;  // NaN/Inf samples (float data)
  std::optional<double> nodata;      // band 1 nodata value, when set
  double min_dn = 0;                 // over finite samples of all bands
  double max_dn = 0;
  double valid_fraction() const {
    return pixel_count == 0 ? 0.0 : 1.0 - static_cast<double>(empty_count) / pixel_count;
  }
};

struct ImageInfo {
  std::string input;          // as given (raster or JSON)
  std::string path;           // the raster
  std::string metadata_json;  // the research JSON used, "" when none
  std::string driver;         // GDAL short name, e.g. "GTiff", "NITF"
  int width = 0;
  int height = 0;
  int band_count = 0;
  std::string data_type;  // GDAL name: "Byte", "UInt16", "Float32", ...
  BitDepth bit_depth;
  camera::RpcCoefficients rpc;
  std::string rpc_source;  // io/rpc_io.h kRpcSource*
  std::string rpc_file;
  std::optional<SunReading> sun;
  std::optional<AcquisitionTime> acquisition_time;
  Footprint footprint;
  PixelValidity validity;
  std::vector<std::string> warnings;  // values that are still usable but questionable
};

// Gathers everything above for one input (raster or research JSON). Throws InputError naming the
// file and the field for: a missing file, a non-raster, a truncated raster (pixels unreadable),
// no RPC, an RPC file GDAL does not understand, NaN/Inf coefficients or non-positive scales, sun
// angles out of range, a malformed JSON. ConfigError for out-of-range command-line values.
ImageInfo ReadImageInfo(const std::string& input, const ImageInfoOptions& options = {});

// The `eogs info --json` document: {"schema_version": "1.0", "images": [one object per image]},
// every RPC coefficient included (GDAL field names in lower case: line_off, line_num[20] ...).
std::string ImageInfoJson(const std::vector<ImageInfo>& infos);

struct ImagePixels {
  util::ImageF dn;  // [bands, H, W], raw digital numbers (no scaling)
  BitDepth bit_depth;
};

// The raster's pixels as float raw DN. `bands` are 1-based GDAL band numbers (empty = all).
// Throws InputError naming the file and band when a band does not exist or the data cannot be
// read (e.g. a truncated file).
ImagePixels ReadImagePixels(const std::string& path, const std::vector<int>& bands = {});

}  // namespace eogs::io
