#include "io/rpc_io.h"

#include "io/dataset_json.h"
#include "io/gdal_raii.h"
#include "io/metadata_text.h"
#include "util/error.h"

#include <cpl_string.h>
#include <cpl_vsi.h>
#include <gdal_priv.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

namespace eogs::io {
namespace {

namespace fs = std::filesystem;

struct ScalarField {
  const char* gdal;
  const char* json;
  double camera::RpcCoefficients::*member;
  bool is_scale;
};

constexpr ScalarField kScalarFields[] = {
    {"LINE_OFF", "rpc.row_offset", &camera::RpcCoefficients::line_off, false},
    {"SAMP_OFF", "rpc.col_offset", &camera::RpcCoefficients::samp_off, false},
    {"LAT_OFF", "rpc.lat_offset", &camera::RpcCoefficients::lat_off, false},
    {"LONG_OFF", "rpc.lon_offset", &camera::RpcCoefficients::long_off, false},
    {"HEIGHT_OFF", "rpc.alt_offset", &camera::RpcCoefficients::height_off, false},
    {"LINE_SCALE", "rpc.row_scale", &camera::RpcCoefficients::line_scale, true},
    {"SAMP_SCALE", "rpc.col_scale", &camera::RpcCoefficients::samp_scale, true},
    {"LAT_SCALE", "rpc.lat_scale", &camera::RpcCoefficients::lat_scale, true},
    {"LONG_SCALE", "rpc.lon_scale", &camera::RpcCoefficients::long_scale, true},
    {"HEIGHT_SCALE", "rpc.alt_scale", &camera::RpcCoefficients::height_scale, true},
};

struct ArrayField {
  const char* gdal;  // GDAL's space-separated item
  const char* json;
  std::array<double, 20> camera::RpcCoefficients::*member;
};

constexpr ArrayField kArrayFields[] = {
    {"LINE_NUM_COEFF", "rpc.row_num", &camera::RpcCoefficients::line_num},
    {"LINE_DEN_COEFF", "rpc.row_den", &camera::RpcCoefficients::line_den},
    {"SAMP_NUM_COEFF", "rpc.col_num", &camera::RpcCoefficients::samp_num},
    {"SAMP_DEN_COEFF", "rpc.col_den", &camera::RpcCoefficients::samp_den},
};

std::string FormatValue(double value) {
  std::ostringstream out;
  out.precision(15);
  out << value;
  return out.str();
}

// The coefficients from GDAL's "RPC" domain strings; throws InputError naming a missing or
// unparsable field.
camera::RpcCoefficients RpcFromGdalMetadata(CSLConstList metadata, const std::string& file) {
  camera::RpcCoefficients rpc;
  auto require = [&](const char* key) -> std::string {
    const char* value = CSLFetchNameValue(metadata, key);
    if (value == nullptr) {
      throw InputError(std::string("io: incomplete RPC; expected the field ") + key +
                       " in GDAL domain \"RPC\" [" + file + "]");
    }
    return value;
  };
  for (const auto& field : kScalarFields) {
    const std::string text = require(field.gdal);
    const auto value = ParseDouble(text);
    if (!value) {
      throw InputError(std::string("io: unreadable RPC value; expected a number (") + field.gdal +
                       "=" + text + ") [" + file + "]");
    }
    rpc.*field.member = *value;
  }
  for (const auto& field : kArrayFields) {
    const std::string text = require(field.gdal);
    std::istringstream in(text);
    std::vector<double> values;
    std::string token;
    while (in >> token) {
      const auto value = ParseDouble(token);
      if (!value) {
        throw InputError(std::string("io: unreadable RPC coefficient; expected a number (") +
                         field.gdal + "_" + std::to_string(values.size() + 1) + "=" + token +
                         ") [" + file + "]");
      }
      values.push_back(*value);
    }
    if (values.size() != 20) {
      throw InputError(std::string("io: wrong RPC coefficient count; expected 20 (") + field.gdal +
                       " has " + std::to_string(values.size()) + ") [" + file + "]");
    }
    std::copy(values.begin(), values.end(), (rpc.*field.member).begin());
  }
  auto optional_box = [&](const char* key, double& out) {
    const char* value = CSLFetchNameValue(metadata, key);
    if (value == nullptr) return;
    if (const auto parsed = ParseDouble(value)) out = *parsed;
  };
  optional_box("MIN_LONG", rpc.min_long);
  optional_box("MIN_LAT", rpc.min_lat);
  optional_box("MAX_LONG", rpc.max_long);
  optional_box("MAX_LAT", rpc.max_lat);
  return rpc;
}

bool HasSuffixIgnoringCase(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() &&
         EqualsIgnoringCase(text.substr(text.size() - suffix.size()), suffix);
}

// Sidecars GDAL's metadata readers look for beside `raster` (the name patterns of GDAL's
// DigitalGlobe and RPC metadata readers).
std::vector<fs::path> SidecarCandidates(const fs::path& raster) {
  const fs::path dir = raster.parent_path();
  const std::string stem = raster.stem().string();
  std::vector<fs::path> candidates;
  for (const char* suffix : {".RPB", ".rpb", "_RPC.TXT", "_rpc.txt", ".XML", ".xml"}) {
    candidates.push_back(dir / (stem + suffix));
  }
  return candidates;
}

// Which reader GDAL took the RPC domain from: the NITF TRE, a sidecar GDAL lists among the
// dataset's files (GTiff prefers a sidecar over its tags), or the GeoTIFF tags.
std::pair<std::string, std::string> DetectRpcSource(GDALDataset& dataset, const std::string& path) {
  const std::string driver = dataset.GetDriver() ? dataset.GetDriver()->GetDescription() : "";
  if (driver == "NITF" && dataset.GetMetadataItem("RPC00B", "TRE") != nullptr) {
    return {kRpcSourceNitfTre, path};
  }
  char** files = dataset.GetFileList();
  std::pair<std::string, std::string> found;
  for (int i = 0; files != nullptr && files[i] != nullptr && found.first.empty(); ++i) {
    const std::string name = fs::path(files[i]).filename().string();
    if (HasSuffixIgnoringCase(name, ".RPB")) {
      found = {kRpcSourceRpbSidecar, files[i]};
    } else if (HasSuffixIgnoringCase(name, "_RPC.TXT")) {
      found = {kRpcSourceRpcTxtSidecar, files[i]};
    } else if (HasSuffixIgnoringCase(name, ".XML") && !HasSuffixIgnoringCase(name, ".aux.xml") &&
               i > 0) {
      found = {kRpcSourceXmlSidecar, files[i]};
    }
  }
  CSLDestroy(files);
  if (!found.first.empty()) return found;
  if (driver == "GTiff") return {kRpcSourceGeotiffTags, path};
  return {kRpcSourceGdalMetadata, path};
}

// GDAL's sidecar parsers are not exported, so a standalone sidecar is read the way GDAL reads
// one: beside a 1×1 raster in GDAL's in-memory file system, under the matching base name.
std::optional<camera::RpcCoefficients> ReadSidecarThroughGdal(const std::string& sidecar_path,
                                                              const std::string& sidecar_suffix) {
  static std::atomic<int> counter{0};
  const std::string dir = "/vsimem/eogs_rpc_probe_" + std::to_string(counter++);
  const std::string probe = dir + "/probe.tif";
  std::ifstream in(sidecar_path, std::ios::binary);
  std::ostringstream content;
  content << in.rdbuf();
  const std::string bytes = content.str();

  ScopedGdalErrorCapture capture;
  GDALDriver* gtiff = GetGDALDriverManager()->GetDriverByName("GTiff");
  if (gtiff == nullptr) throw InternalError("io: GDAL GTiff driver missing");
  VSIMkdir(dir.c_str(), 0755);
  {
    DatasetPtr created(gtiff->Create(probe.c_str(), 1, 1, 1, GDT_Byte, nullptr));
    if (!created) throw InternalError("io: cannot create the in-memory RPC probe raster");
  }
  const std::string sidecar = dir + "/probe" + sidecar_suffix;
  VSILFILE* handle = VSIFOpenL(sidecar.c_str(), "wb");
  if (handle != nullptr) {
    VSIFWriteL(bytes.data(), 1, bytes.size(), handle);
    VSIFCloseL(handle);
  }
  std::optional<camera::RpcCoefficients> rpc;
  {
    DatasetPtr dataset(GDALDataset::FromHandle(
        GDALOpenEx(probe.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY, nullptr, nullptr, nullptr)));
    if (dataset) {
      CSLConstList metadata = dataset->GetMetadata("RPC");
      if (metadata != nullptr && CSLFetchNameValue(metadata, "LINE_OFF") != nullptr) {
        rpc = RpcFromGdalMetadata(metadata, sidecar_path);
      }
    }
  }
  VSIRmdirRecursive(dir.c_str());
  return rpc;
}

}  // namespace

std::optional<RpcFieldProblem> FindRpcProblem(const camera::RpcCoefficients& rpc) {
  for (const auto& field : kScalarFields) {
    const double value = rpc.*field.member;
    if (!std::isfinite(value))
      return RpcFieldProblem{field.gdal, field.json, value, "a finite value"};
    if (field.is_scale && !(value > 0)) {
      return RpcFieldProblem{field.gdal, field.json, value, "a positive scale (RPC00B)"};
    }
  }
  for (const auto& field : kArrayFields) {
    const auto& values = rpc.*field.member;
    for (std::size_t i = 0; i < values.size(); ++i) {
      if (!std::isfinite(values[i])) {
        return RpcFieldProblem{std::string(field.gdal) + "_" + std::to_string(i + 1),
                               std::string(field.json) + "[" + std::to_string(i) + "]",
                               values[i],
                               "finite coefficients"};
      }
    }
  }
  return std::nullopt;
}

void RequireValidRpc(const camera::RpcCoefficients& rpc, const std::string& file, bool json_names) {
  if (const auto problem = FindRpcProblem(rpc)) {
    throw InputError("io: invalid RPC; expected " + problem->expected + " (" +
                     (json_names ? problem->json_field : problem->gdal_field) + "=" +
                     FormatValue(problem->value) + ") [" + file + "]");
  }
}

std::optional<RpcReading> ReadRasterRpc(const std::string& raster_path) {
  DatasetPtr dataset = OpenRaster(raster_path);
  ScopedGdalErrorCapture capture;
  CSLConstList metadata = dataset->GetMetadata("RPC");
  if (metadata == nullptr || CSLCount(metadata) == 0) return std::nullopt;
  auto [source, file] = DetectRpcSource(*dataset, raster_path);
  RpcReading reading{RpcFromGdalMetadata(metadata, file), source, file};
  RequireValidRpc(reading.coefficients, file);
  return reading;
}

RpcReading ReadRpcFile(const std::string& path) {
  if (!fs::exists(path)) throw InputError("io: cannot open '" + path + "': no such file");
  if (HasSuffixIgnoringCase(path, ".json")) {
    const DatasetJson json = ReadDatasetJson(path);
    if (!json.rpc) {
      throw InputError("io: no RPC in the JSON; expected an object (rpc=<missing>) [" + path + "]");
    }
    return RpcReading{*json.rpc, kRpcSourceJson, path};
  }
  // Try the reader the name asks for first, then the other one.
  std::vector<std::pair<std::string, const char*>> attempts = {
      {".RPB", kRpcSourceRpbSidecar}, {"_RPC.TXT", kRpcSourceRpcTxtSidecar}};
  if (HasSuffixIgnoringCase(path, ".TXT")) {
    std::swap(attempts[0], attempts[1]);
  }
  for (const auto& [suffix, source] : attempts) {
    if (auto rpc = ReadSidecarThroughGdal(path, suffix)) {
      RequireValidRpc(*rpc, path);
      return RpcReading{*rpc, source, path};
    }
  }
  throw InputError("io: '" + path +
                   "' is not an RPC file GDAL understands; expected a DigitalGlobe .RPB, a "
                   "_RPC.TXT (KEY: value lines) or a research JSON with an 'rpc' object "
                   "(format=unrecognised)");
}

void ThrowNoRpc(const std::string& raster_path) {
  std::string unread;
  for (const auto& candidate : SidecarCandidates(raster_path)) {
    std::error_code ec;
    if (fs::exists(candidate, ec)) {
      if (!unread.empty()) unread.append(", ");
      unread.append("'").append(candidate.string()).append("'");
    }
  }
  std::string message = "io: '" + raster_path +
                        "' has no RPC (GDAL domain \"RPC\"); put an .RPB or _RPC.TXT beside it";
  if (!unread.empty()) {
    message += "; GDAL found no RPC it understands in " + unread +
               " (expected a DigitalGlobe .RPB, a _RPC.TXT or a DigitalGlobe .XML)";
  }
  throw InputError(message + " [" + raster_path + "]");
}

}  // namespace eogs::io
