#include "output_options.h"

#include "util/error.h"

#include <filesystem>

namespace eogs::app {

namespace fs = std::filesystem;

void RasterOutputOptions::AddTo(CLI::App& app,
                                const std::string& what,
                                const std::string& default_format) {
  format = default_format;
  app.add_option("--of", format, "Raster format of " + what + ": COG or GTiff (as GDAL's -of)")
      ->transform(CLI::IsMember({"COG", "GTiff"}, CLI::ignore_case))
      ->capture_default_str();
  AddCreationOptionsTo(app, what);
}

void RasterOutputOptions::AddCreationOptionsTo(CLI::App& app, const std::string& what) {
  app.add_option("--co",
                 creation_options,
                 "GDAL creation option KEY=VALUE of " + what +
                     ", repeatable (as GDAL's -co; overrides eogs's DEFLATE, predictor and tiling)")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);
}

io::WriteGeoRasterOptions RasterOutputOptions::WriteOptions() const {
  return io::MakeWriteGeoRasterOptions(format, creation_options, "-of");
}

void AddOverwriteFlag(CLI::App& app, bool* overwrite) {
  app.add_flag("--overwrite", *overwrite, "Replace existing outputs (refused otherwise)");
}

void CheckOutputPath(const std::string& command,
                     const std::string& option,
                     const std::string& path,
                     bool overwrite) {
  if (path.empty()) return;
  const fs::path folder = fs::path(path).parent_path();
  if (!folder.empty() && !fs::is_directory(folder)) {
    throw ConfigError(command + ": the folder '" + folder.string() + "' of " + option +
                      " does not exist; expected an existing folder (" + option + "=" + path + ")");
  }
  if (fs::is_directory(path)) {
    throw ConfigError(command + ": " + option + " is a folder; expected a file name (" + option +
                      "=" + path + ")");
  }
  if (!overwrite && fs::exists(path)) {
    throw ConfigError(command + ": output exists; use --overwrite to replace it (" + option + "=" +
                      path + ") [" + path + "]");
  }
}

void CheckOutputFolder(const std::string& command,
                       const std::string& option,
                       const std::string& folder,
                       bool overwrite) {
  if (fs::exists(folder) && !fs::is_directory(folder)) {
    throw ConfigError(command + ": " + option + " exists and is not a folder; expected a folder (" +
                      option + "=" + folder + ") [" + folder + "]");
  }
  if (!overwrite && fs::is_directory(folder) && !fs::is_empty(folder)) {
    throw ConfigError(command +
                      ": output folder exists and is not empty; use --overwrite to "
                      "replace its files (" +
                      option + "=" + folder + ") [" + folder + "]");
  }
}

}  // namespace eogs::app
