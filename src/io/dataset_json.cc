#include "io/dataset_json.h"

#include "io/metadata_text.h"
#include "io/rpc_io.h"
#include "io/sun_io.h"
#include "util/error.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

namespace eogs::io {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

[[noreturn]] void ThrowKey(const std::string& key,
                           const std::string& expected,
                           const std::string& got,
                           const std::string& file) {
  throw InputError("io: bad key '" + key + "' in the image JSON; expected " + expected + " (" +
                   key + "=" + got + ") [" + file + "]");
}

std::string Shown(const json& value) {
  std::string text = value.dump();
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  return text;
}

// A number given as a JSON number or a numeric string ("+50.8", as the research code writes).
double NumberAt(const json& object,
                const std::string& key,
                const std::string& shown_key,
                const std::string& file) {
  const json& value = object.at(key);
  if (value.is_number()) return value.get<double>();
  if (value.is_string()) {
    if (const auto parsed = ParseDouble(value.get<std::string>())) return *parsed;
  }
  ThrowKey(shown_key, "a number", Shown(value), file);
}

camera::RpcCoefficients RpcFromJson(const json& rpc_json, const std::string& file) {
  if (!rpc_json.is_object()) ThrowKey("rpc", "an object", Shown(rpc_json), file);
  struct Scalar {
    const char* key;
    double camera::RpcCoefficients::*member;
  };
  static constexpr Scalar kScalars[] = {
      {"row_offset", &camera::RpcCoefficients::line_off},
      {"col_offset", &camera::RpcCoefficients::samp_off},
      {"lat_offset", &camera::RpcCoefficients::lat_off},
      {"lon_offset", &camera::RpcCoefficients::long_off},
      {"alt_offset", &camera::RpcCoefficients::height_off},
      {"row_scale", &camera::RpcCoefficients::line_scale},
      {"col_scale", &camera::RpcCoefficients::samp_scale},
      {"lat_scale", &camera::RpcCoefficients::lat_scale},
      {"lon_scale", &camera::RpcCoefficients::long_scale},
      {"alt_scale", &camera::RpcCoefficients::height_scale},
  };
  struct Array {
    const char* key;
    std::array<double, 20> camera::RpcCoefficients::*member;
  };
  static constexpr Array kArrays[] = {
      {"row_num", &camera::RpcCoefficients::line_num},
      {"row_den", &camera::RpcCoefficients::line_den},
      {"col_num", &camera::RpcCoefficients::samp_num},
      {"col_den", &camera::RpcCoefficients::samp_den},
  };
  camera::RpcCoefficients rpc;
  for (const auto& field : kScalars) {
    const std::string shown = std::string("rpc.") + field.key;
    if (!rpc_json.contains(field.key)) ThrowKey(shown, "a number", "<missing>", file);
    rpc.*field.member = NumberAt(rpc_json, field.key, shown, file);
  }
  for (const auto& field : kArrays) {
    const std::string shown = std::string("rpc.") + field.key;
    if (!rpc_json.contains(field.key)) ThrowKey(shown, "an array of 20 numbers", "<missing>", file);
    const json& values = rpc_json.at(field.key);
    if (!values.is_array() || values.size() != 20) {
      ThrowKey(shown, "an array of 20 numbers", Shown(values), file);
    }
    for (std::size_t i = 0; i < 20; ++i) {
      if (!values[i].is_number()) {
        ThrowKey(shown + "[" + std::to_string(i) + "]", "a number", Shown(values[i]), file);
      }
      (rpc.*field.member)[i] = values[i].get<double>();
    }
  }
  RequireValidRpc(rpc, file, /*json_names=*/true);
  return rpc;
}

}  // namespace

DatasetJson ReadDatasetJson(const std::string& path) {
  if (!fs::exists(path)) throw InputError("io: cannot open '" + path + "': no such file");
  std::ifstream in(path);
  if (!in) throw InputError("io: cannot read '" + path + "'");
  json document;
  try {
    document = json::parse(in);
  } catch (const json::parse_error& e) {
    throw InputError("io: '" + path + "' is not valid JSON; expected the per-image layout (" +
                     e.what() + ")");
  }
  if (!document.is_object()) ThrowKey("<root>", "an object", Shown(document), path);

  DatasetJson result;
  result.path = path;
  if (!document.contains("img")) ThrowKey("img", "the image file name", "<missing>", path);
  if (!document["img"].is_string() || document["img"].get<std::string>().empty()) {
    ThrowKey("img", "the image file name", Shown(document["img"]), path);
  }
  result.img = document["img"].get<std::string>();
  for (const char* key : {"width", "height"}) {
    if (!document.contains(key)) continue;
    const json& value = document[key];
    if (!value.is_number_integer() || value.get<long long>() <= 0) {
      ThrowKey(key, "a positive integer (pixels)", Shown(value), path);
    }
    (std::string(key) == "width" ? result.width : result.height) = value.get<int>();
  }
  const bool has_az = document.contains("sun_azimuth");
  const bool has_el = document.contains("sun_elevation");
  if (has_az != has_el) {
    ThrowKey(has_az ? "sun_elevation" : "sun_azimuth", "both sun angles", "<missing>", path);
  }
  if (has_az) {
    const double az = NumberAt(document, "sun_azimuth", "sun_azimuth", path);
    const double el = NumberAt(document, "sun_elevation", "sun_elevation", path);
    RequireValidSunAngles(az, el, "sun_azimuth", "sun_elevation", path);
    result.sun_azimuth_deg = az;
    result.sun_elevation_deg = el;
  }
  if (document.contains("acquisition_date")) {
    const json& value = document["acquisition_date"];
    const auto normalised =
        value.is_string() ? NormaliseAcquisitionTime(value.get<std::string>()) : std::nullopt;
    if (!normalised) {
      ThrowKey("acquisition_date", "a UTC time like \"20141005160138\"", Shown(value), path);
    }
    result.acquisition_time = normalised;
  }
  if (document.contains("rpc")) result.rpc = RpcFromJson(document["rpc"], path);
  return result;
}

std::string FindDatasetJsonForImage(const std::string& image_path) {
  const fs::path image(image_path);
  const fs::path dir = image.parent_path().empty() ? fs::path(".") : image.parent_path();
  const std::string stem = image.stem().string();
  for (const fs::path& candidate :
       {dir / (stem + ".json"), dir / ".." / "rpc_raw" / (stem + ".json")}) {
    std::error_code ec;
    if (!fs::is_regular_file(candidate, ec)) continue;
    // Only the `img` key decides; a malformed candidate is reported when it is read.
    std::ifstream in(candidate);
    const json document = json::parse(in, nullptr, /*allow_exceptions=*/false);
    if (document.is_object() && document.contains("img") && document["img"].is_string() &&
        document["img"].get<std::string>() == image.filename().string()) {
      return candidate.lexically_normal().string();
    }
  }
  return "";
}

std::string FindImageForDatasetJson(const DatasetJson& json_info) {
  const fs::path dir = fs::path(json_info.path).parent_path();
  for (const fs::path& candidate : {dir / json_info.img, dir / ".." / "images" / json_info.img}) {
    std::error_code ec;
    if (fs::exists(candidate, ec)) return candidate.lexically_normal().string();
  }
  throw InputError(
      "io: the image named by the JSON is neither beside it nor in ../images/; "
      "expected an existing file (img=" +
      json_info.img + ") [" + json_info.path + "]");
}

}  // namespace eogs::io
