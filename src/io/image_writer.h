// Writing satellite imagery the way vendors ship it, so that eogs (and GDAL) read it like real
// data: NITF with the RPC00B TRE (through GDAL's NITF driver, which builds the TRE from the
// raster's "RPC" metadata domain), IDATIM acquisition time and a USE00A TRE with sun angles;
// GeoTIFF with the RPC in the RPCCoefficientTag; a DigitalGlobe-style .IMD sidecar; and a plain
// 8-bit PNG for masks. Every file is written under a temporary name and renamed at the end.
// RPC values are written as given (camera/rpc_model.h: integer pixel coordinates = pixel centres,
// which is what the TRE and GDAL's RPC domain hold).
#pragma once

#include "camera/rpc_model.h"
#include "util/image.h"

#include <cstdint>
#include <optional>
#include <string>

namespace eogs::io {

// Values of the NITF USE00A ("exploitation usability") TRE that eogs reads or that a
// photogrammetrist expects; angles in degrees.
struct Use00aValues {
  double sun_elevation_deg = 0;  // (-90, 90]
  double sun_azimuth_deg = 0;    // [0, 360)
  double obliquity_deg = 0;      // OBL_ANG: 90 - satellite elevation, [0, 90]
  double mean_gsd_m = 0;         // MEAN_GSD (written in inches as the TRE wants)
  int dynamic_range = 2047;      // DYNAMIC_RANGE, max DN
  int angle_to_north_deg = 0;    // ANGLE_TO_NORTH, [0, 359]
};

struct SatelliteImageWriteOptions {
  int significant_bits = 11;           // NITF ABPP / TIFF NBITS, 1..16
  std::string acquisition_time_utc;    // ISO 8601 "YYYY-MM-DDThh:mm:ss[.f]Z"; "" = none
  std::optional<Use00aValues> use00a;  // NITF only
  std::string image_id;                // NITF IID2 / TIFF description; "" = none
};

// Writes `image` ([bands, H, W], 1 band = PAN, 3 = RGB) as NITF with the RPC00B TRE. The
// coefficients must fit the TRE's fixed-width fields; the function checks that GDAL's reading
// of the written TRE equals `rpc` within the TRE's precision and throws InternalError if not.
// Throws IoError "io: cannot write '<path>': <GDAL message>".
void WriteNitfWithRpc(const std::string& path,
                      const util::Image<std::uint16_t>& image,
                      const camera::RpcCoefficients& rpc,
                      const SatelliteImageWriteOptions& options);

// Writes `image` as a (tiled, DEFLATE) GeoTIFF with the RPC in the RPCCoefficientTag and the
// acquisition time as the TIFF DateTime and NITF_IDATIM-like metadata item. No geotransform.
void WriteGeoTiffWithRpc(const std::string& path,
                         const util::Image<std::uint16_t>& image,
                         const camera::RpcCoefficients& rpc,
                         const SatelliteImageWriteOptions& options);

// DigitalGlobe .IMD sidecar content (the subset of keys of a WorldView Basic 1B IMD that eogs
// and GDAL's DigitalGlobe metadata reader use).
struct ImdSidecar {
  std::string satellite_id = "WV03";
  std::string band_id = "P";        // "P" (pan) or "RGB"
  std::string first_line_time_utc;  // ISO 8601 with "Z"
  std::string generation_time_utc;  // ISO 8601 with "Z"
  int num_rows = 0, num_columns = 0;
  int bits_per_pixel = 16;
  double mean_sun_azimuth_deg = 0, mean_sun_elevation_deg = 0;
  double mean_satellite_azimuth_deg = 0, mean_satellite_elevation_deg = 0;
  double mean_off_nadir_deg = 0;
  double mean_gsd_m = 0;
  double avg_line_rate_hz = 0;
};

// The .IMD text (DigitalGlobe keyword syntax: `key = value;`, BEGIN_GROUP / END_GROUP, END;).
std::string FormatImd(const ImdSidecar& imd);

// Writes FormatImd(imd) to `path` atomically.
void WriteImd(const std::string& path, const ImdSidecar& imd);

// Writes a single-band 8-bit PNG (no georeferencing), e.g. a mask. Throws IoError.
void WritePng8(const std::string& path, const util::Image<std::uint8_t>& image);

}  // namespace eogs::io
