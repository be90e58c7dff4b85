#include "io/sun_io.h"

#include "io/gdal_raii.h"
#include "io/metadata_text.h"
#include "util/error.h"

#include <cpl_string.h>
#include <gdal_priv.h>

#include <filesystem>
#include <sstream>

namespace eogs::io {
namespace {

namespace fs = std::filesystem;

std::string Shown(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

// The sidecar GDAL read the "IMD" domain from, and its source name.
std::pair<std::string, const char*> ImdSidecar(GDALDataset& dataset) {
  char** files = dataset.GetFileList();
  std::pair<std::string, const char*> found{"", kSunSourceImdSidecar};
  for (int i = 1; files != nullptr && files[i] != nullptr; ++i) {
    const std::string ext = fs::path(files[i]).extension().string();
    if (EqualsIgnoringCase(ext, ".IMD")) {
      found = {files[i], kSunSourceImdSidecar};
      break;
    }
    if (EqualsIgnoringCase(ext, ".XML") && found.first.empty()) {
      found = {files[i], kSunSourceXmlSidecar};
    }
  }
  CSLDestroy(files);
  return found;
}

// The value of the first "IMD" item whose last dotted component is one of `names` (case
// ignored), e.g. "IMAGE_1.meanSunEl" or "IMAGE.MEANSUNEL"; with its full key.
std::optional<std::pair<std::string, std::string>> FindImdItem(
    CSLConstList imd, std::initializer_list<const char*> names) {
  for (const char* name : names) {
    for (int i = 0; imd != nullptr && imd[i] != nullptr; ++i) {
      char* key = nullptr;
      const char* value = CPLParseNameValue(imd[i], &key);
      if (key == nullptr || value == nullptr) {
        CPLFree(key);
        continue;
      }
      std::string full_key = key;
      CPLFree(key);
      const auto dot = full_key.rfind('.');
      const std::string last = dot == std::string::npos ? full_key : full_key.substr(dot + 1);
      if (EqualsIgnoringCase(last, name)) return std::make_pair(full_key, std::string(value));
    }
  }
  return std::nullopt;
}

double RequireNumber(const std::string& text, const std::string& field, const std::string& file) {
  const auto value = ParseDouble(text);
  if (!value) {
    throw InputError("io: unreadable sun angle; expected a number in degrees (" + field + "=" +
                     text + ") [" + file + "]");
  }
  return *value;
}

}  // namespace

void RequireValidSunAngles(double azimuth_deg,
                           double elevation_deg,
                           const std::string& az_field,
                           const std::string& el_field,
                           const std::string& file) {
  if (!(elevation_deg > 0 && elevation_deg <= 90)) {
    throw InputError("io: sun angle out of range; expected an elevation in (0, 90] degrees (" +
                     el_field + "=" + Shown(elevation_deg) + ") [" + file + "]");
  }
  if (!(azimuth_deg >= 0 && azimuth_deg < 360)) {
    throw InputError("io: sun angle out of range; expected an azimuth in [0, 360) degrees (" +
                     az_field + "=" + Shown(azimuth_deg) + ") [" + file + "]");
  }
}

std::optional<SunReading> ReadRasterSunAngles(const std::string& raster_path) {
  DatasetPtr dataset = OpenRaster(raster_path);
  ScopedGdalErrorCapture capture;
  const char* az = dataset->GetMetadataItem("NITF_USE00A_SUN_AZ");
  const char* el = dataset->GetMetadataItem("NITF_USE00A_SUN_EL");
  if (az != nullptr && el != nullptr) {
    SunReading reading;
    reading.angles.azimuth_deg = RequireNumber(az, "NITF_USE00A_SUN_AZ", raster_path);
    reading.angles.elevation_deg = RequireNumber(el, "NITF_USE00A_SUN_EL", raster_path);
    reading.angles.source = kSunSourceNitfUse00a;
    reading.file = raster_path;
    RequireValidSunAngles(reading.angles.azimuth_deg,
                          reading.angles.elevation_deg,
                          "NITF_USE00A_SUN_AZ",
                          "NITF_USE00A_SUN_EL",
                          raster_path);
    return reading;
  }
  CSLConstList imd = dataset->GetMetadata("IMD");
  const auto imd_az = FindImdItem(imd, {"meanSunAz", "sunAz"});
  const auto imd_el = FindImdItem(imd, {"meanSunEl", "sunEl"});
  if (!imd_az || !imd_el) return std::nullopt;
  const auto [sidecar, source] = ImdSidecar(*dataset);
  const std::string file = sidecar.empty() ? raster_path : sidecar;
  SunReading reading;
  reading.angles.azimuth_deg = RequireNumber(imd_az->second, imd_az->first, file);
  reading.angles.elevation_deg = RequireNumber(imd_el->second, imd_el->first, file);
  reading.angles.source = source;
  reading.file = file;
  RequireValidSunAngles(
      reading.angles.azimuth_deg, reading.angles.elevation_deg, imd_az->first, imd_el->first, file);
  return reading;
}

std::optional<AcquisitionTime> ReadRasterAcquisitionTime(const std::string& raster_path) {
  DatasetPtr dataset = OpenRaster(raster_path);
  ScopedGdalErrorCapture capture;
  if (const char* idatim = dataset->GetMetadataItem("NITF_IDATIM")) {
    if (const auto iso = NormaliseAcquisitionTime(idatim)) {
      return AcquisitionTime{*iso, kTimeSourceNitfIdatim, raster_path};
    }
  }
  CSLConstList imd = dataset->GetMetadata("IMD");
  const auto first_line = FindImdItem(imd, {"firstLineTime", "earliestAcqTime"});
  const char* imagery = dataset->GetMetadataItem("ACQUISITIONDATETIME", "IMAGERY");
  const std::string text = first_line ? first_line->second : (imagery ? imagery : "");
  if (const auto iso = NormaliseAcquisitionTime(text)) {
    const auto [sidecar, source] = ImdSidecar(*dataset);
    return AcquisitionTime{*iso, source, sidecar.empty() ? raster_path : sidecar};
  }
  return std::nullopt;
}

}  // namespace eogs::io
