// GDAL configuration options (`--config KEY VALUE` of the GDAL utilities, e.g. GDAL_CACHEMAX,
// GDAL_NUM_THREADS, CPL_DEBUG), set by the caller for the rest of the process.
#pragma once

#include <string>

namespace eogs::io {

// CPLSetConfigOption(key, value). Throws ConfigError naming --config when `key` is empty.
void SetGdalConfigOption(const std::string& key, const std::string& value);

}  // namespace eogs::io
