// Checks shared by the commands that read a trained run folder and write files: the run folder
// and its products exist, the outputs' folder exists and nothing is overwritten unless asked.
#pragma once

#include "util/error.h"

#include <filesystem>
#include <string>
#include <vector>

namespace eogs::app {

// Throws InputError naming RUN_DIR or the missing file of a finished 'eogs train' run.
inline void RequireRunFolder(const std::string& command, const std::string& run_dir) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(run_dir)) {
    throw InputError(command +
                     ": run folder not found; expected the output folder of 'eogs train' "
                     "(RUN_DIR=" +
                     run_dir + ") [" + run_dir + "]");
  }
  for (const char* file : {"train_report.json", "model.ply", "cameras.json"}) {
    const fs::path path = fs::path(run_dir) / file;
    if (!fs::exists(path)) {
      throw InputError(command + ": the run folder has no " + file +
                       "; expected a finished 'eogs train' run (RUN_DIR=" + run_dir + ") [" +
                       path.string() + "]");
    }
  }
}

// Fails before any work when an output exists (without overwrite) or the folder of `output` is
// missing. `paths` are every file the command writes for `output`.
inline void CheckOutputs(const std::string& command,
                         const std::string& output,
                         const std::vector<std::string>& paths,
                         bool overwrite) {
  namespace fs = std::filesystem;
  const fs::path folder = fs::path(output).parent_path();
  if (!folder.empty() && !fs::is_directory(folder)) {
    throw ConfigError(command + ": the folder '" + folder.string() +
                      "' of the output does not exist; expected an existing folder (-o=" + output +
                      ")");
  }
  if (overwrite) return;
  for (const std::string& path : paths) {
    if (fs::exists(path)) {
      throw ConfigError(command + ": output exists; use --overwrite to replace it (-o=" + output +
                        ") [" + path + "]");
    }
  }
}

}  // namespace eogs::app
