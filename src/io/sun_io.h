// Sun angles and acquisition time from a raster's own metadata, through GDAL: the NITF USE00A
// TRE (GDAL items NITF_USE00A_SUN_AZ / NITF_USE00A_SUN_EL), then a DigitalGlobe .IMD or .XML
// sidecar (GDAL domain "IMD": meanSunAz / meanSunEl, else sunAz / sunEl), in that priority
// (DESIGN §2). Angles in degrees: azimuth clockwise from north in [0, 360), elevation in (0, 90].
#pragma once

#include "io/scene_manifest.h"

#include <optional>
#include <string>

namespace eogs::io {

// Source names (SunAngles::source and AcquisitionTime::source).
inline constexpr const char* kSunSourceNitfUse00a = "nitf_use00a";
inline constexpr const char* kSunSourceImdSidecar = "imd_sidecar";
inline constexpr const char* kSunSourceXmlSidecar = "xml_sidecar";
inline constexpr const char* kSunSourceJson = "json";
inline constexpr const char* kSunSourceUser = "user";
inline constexpr const char* kTimeSourceNitfIdatim = "nitf_idatim";  // NITF image header IDATIM

struct SunReading {
  SunAngles angles;
  std::string file;  // where the angles were read ("" for the command line)
};

struct AcquisitionTime {
  std::string iso8601;  // UTC, e.g. "2014-10-05T16:01:38Z"
  std::string source;   // "nitf_idatim", "imd_sidecar", "xml_sidecar", "json"
  std::string file;
};

// Throws InputError "io: sun angle out of range; expected an elevation in (0, 90] degrees
// (<el_field>=<value>) [<file>]" (and likewise azimuth in [0, 360)).
void RequireValidSunAngles(double azimuth_deg,
                           double elevation_deg,
                           const std::string& az_field,
                           const std::string& el_field,
                           const std::string& file);

// The raster's own sun angles (USE00A TRE, then .IMD/.XML sidecar), validated; std::nullopt when
// it has none. Throws InputError when present but unreadable or out of range.
std::optional<SunReading> ReadRasterSunAngles(const std::string& raster_path);

// The raster's own acquisition time: NITF_IDATIM (NITF header, also kept in the JAX_068 GeoTIFF
// metadata), then the sidecar's first line time (GDAL domain "IMAGERY"). std::nullopt when none.
std::optional<AcquisitionTime> ReadRasterAcquisitionTime(const std::string& raster_path);

}  // namespace eogs::io
