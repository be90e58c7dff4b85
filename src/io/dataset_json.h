// The per-image JSON of the DFC2019 research layout (SatNeRF create_satellite_dataset.py;
// METHOD §1.1): `img`, `width`, `height`, `sun_elevation`, `sun_azimuth` (degrees, strings),
// `acquisition_date`, and `rpc` (rpcm keys row_offset…, row_num[20]… in RPC00B order).
// How such a JSON is tied to its image is stated here once (and in `eogs info --help`).
#pragma once

#include "camera/rpc_model.h"

#include <optional>
#include <string>

namespace eogs::io {

struct DatasetJson {
  std::string path;  // the JSON file
  std::string img;   // image file name the JSON describes, e.g. "JAX_068_001_RGB.tif"
  int width = 0;     // raster size the RPC refers to, pixels; 0 when absent
  int height = 0;
  std::optional<double> sun_azimuth_deg;        // clockwise from north, validated in [0, 360)
  std::optional<double> sun_elevation_deg;      // validated in (0, 90]
  std::optional<std::string> acquisition_time;  // ISO 8601 UTC (from "20141005160138")
  std::optional<camera::RpcCoefficients> rpc;   // validated (finite, positive scales)
};

// Reads and validates one JSON. Throws InputError naming the file and the key on malformed JSON,
// a missing `img`, a wrong type ("'rpc.row_num' must be an array of 20 numbers"), an RPC NaN or
// zero scale, or sun angles out of range.
DatasetJson ReadDatasetJson(const std::string& path);

// The JSON that describes `image_path`, found automatically: `<dir>/<stem>.json`, then
// `<dir>/../rpc_raw/<stem>.json` (the research layout: images/ beside rpc_raw/). A candidate
// counts only when its `img` is the image's file name. "" when none.
std::string FindDatasetJsonForImage(const std::string& image_path);

// The image a JSON describes: `<json dir>/<img>`, then `<json dir>/../images/<img>`. Throws
// InputError naming the JSON and the `img` value when neither exists.
std::string FindImageForDatasetJson(const DatasetJson& json);

}  // namespace eogs::io
