// RPC cameras from files: a raster's GDAL "RPC" metadata domain (NITF RPC00B TRE, GeoTIFF RPC
// tags, .RPB / _RPC.TXT / DigitalGlobe .XML sidecars) or a standalone RPC file. Values are
// returned exactly as written (RPC00B term order, GDAL field names); no pixel-convention shift.
#pragma once

#include "camera/rpc_model.h"

#include <optional>
#include <string>

namespace eogs::io {

// Where an RPC came from; the names are the manifest's `rpc_source` values.
inline constexpr const char* kRpcSourceNitfTre = "nitf_rpc00b_tre";
inline constexpr const char* kRpcSourceGeotiffTags = "geotiff_rpc_tags";
inline constexpr const char* kRpcSourceRpbSidecar = "rpb_sidecar";
inline constexpr const char* kRpcSourceRpcTxtSidecar = "rpc_txt_sidecar";
inline constexpr const char* kRpcSourceXmlSidecar = "xml_sidecar";      // DigitalGlobe .XML
inline constexpr const char* kRpcSourceGdalMetadata = "gdal_metadata";  // e.g. VRT, .aux.xml
inline constexpr const char* kRpcSourceJson = "json";                   // research JSON layout

struct RpcReading {
  camera::RpcCoefficients coefficients;
  std::string source;  // one of kRpcSource*
  std::string file;    // the file the values were read from (raster, sidecar or JSON)
};

// The first invalid field of an RPC: a non-finite value, or a scale that is not > 0 (RPC00B
// scales are positive). Names are GDAL's ("LINE_SCALE", "LINE_NUM_COEFF_3", 1-based) and the
// research JSON's ("rpc.row_scale", "rpc.row_num[2]", 0-based).
struct RpcFieldProblem {
  std::string gdal_field;
  std::string json_field;
  double value = 0;
  std::string expected;  // e.g. "a finite, positive scale"
};
std::optional<RpcFieldProblem> FindRpcProblem(const camera::RpcCoefficients& rpc);

// Throws InputError "io: invalid RPC; expected <...> (<FIELD>=<value>) [<file>]" when
// FindRpcProblem finds one; `json_names` selects the JSON field names.
void RequireValidRpc(const camera::RpcCoefficients& rpc,
                     const std::string& file,
                     bool json_names = false);

// The RPC GDAL finds for a raster (domain "RPC"), with its source, validated; std::nullopt when
// GDAL finds none. Throws InputError when the raster cannot be opened or the RPC is invalid.
std::optional<RpcReading> ReadRasterRpc(const std::string& raster_path);

// An RPC file on its own: DigitalGlobe .RPB, _RPC.TXT (both through GDAL's readers) or a
// research-layout JSON (`rpc` object). Throws InputError naming the file when GDAL does not
// understand it (e.g. an XML or an unrelated text file) or the values are invalid.
RpcReading ReadRpcFile(const std::string& path);

// Throws InputError "io: '<raster>' has no RPC (GDAL domain "RPC"); put an .RPB or _RPC.TXT
// beside it", naming any sidecar candidate (base.RPB, base_RPC.TXT, base.XML, ...) that exists
// but that GDAL did not read.
[[noreturn]] void ThrowNoRpc(const std::string& raster_path);

}  // namespace eogs::io
