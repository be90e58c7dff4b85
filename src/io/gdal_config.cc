#include "io/gdal_config.h"

#include "util/error.h"

#include <cpl_conv.h>

namespace eogs::io {

void SetGdalConfigOption(const std::string& key, const std::string& value) {
  if (key.empty() || key.find_first_of(" =") != std::string::npos) {
    throw ConfigError("io: GDAL configuration option name '" + key +
                      "' is empty or has a space or '='; expected KEY VALUE as in "
                      "gdalinfo --config GDAL_CACHEMAX 512 (--config=" +
                      key + ")");
  }
  CPLSetConfigOption(key.c_str(), value.c_str());
}

}  // namespace eogs::io
