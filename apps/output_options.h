// GDAL-style options shared by the commands that write files: `-of FORMAT` and repeatable
// `-co KEY=VALUE` for raster outputs, `--overwrite`, and the checks run before any work (the
// output's folder exists; an existing output is replaced only with --overwrite), so that a bad
// path costs nothing and leaves nothing behind.
#pragma once

#include "io/raster_io.h"

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace eogs::app {

// `-of` / `-co` of one command's raster outputs.
struct RasterOutputOptions {
  std::string format = "COG";                 // -of: COG or GTiff
  std::vector<std::string> creation_options;  // -co KEY=VALUE, repeatable

  // Declares -of (default `default_format`) and -co on `app`; `what` names the rasters in the
  // help ("the DSM", "the error map and the registered DSM"). CLI11 knows them as --of and
  // --co; main.cc turns GDAL's single-dash -of / -co into those before parsing.
  void AddTo(CLI::App& app, const std::string& what, const std::string& default_format = "COG");
  // Declares only -co (for a command with its own -of).
  void AddCreationOptionsTo(CLI::App& app, const std::string& what);
  // The io options; throws ConfigError for an unknown format or creation option.
  io::WriteGeoRasterOptions WriteOptions() const;
};

// Declares `--overwrite` on `app`.
void AddOverwriteFlag(CLI::App& app, bool* overwrite);

// Throws ConfigError (exit 2) when the folder of output `path` (given with `option`) does not
// exist, or when `path` exists and `overwrite` is false:
// "<command>: output exists; use --overwrite to replace it (<option>=<path>) [<path>]".
// An empty `path` (output not requested) passes.
void CheckOutputPath(const std::string& command,
                     const std::string& option,
                     const std::string& path,
                     bool overwrite);

// For an output folder (created with its parents by the command): an existing non-empty folder
// needs `overwrite`; an existing file there is refused.
void CheckOutputFolder(const std::string& command,
                       const std::string& option,
                       const std::string& folder,
                       bool overwrite);

}  // namespace eogs::app
