// dsm-internal: the scene manifest a trained run was made from, which every product needs (nadir
// camera, views, frame, UTM zone).
#pragma once

#include "io/scene_manifest.h"
#include "train/trained_run.h"
#include "util/error.h"

#include <filesystem>
#include <string>

namespace eogs::dsm {

// Throws InputError naming the run's train_report.json (which records the manifest's path) when
// the manifest is not recorded or no longer exists. `command` prefixes the message.
inline const io::SceneManifest& RunManifest(const train::TrainedRun& run,
                                            const std::string& command) {
  if (run.manifest) return *run.manifest;
  const std::string report_path =
      (std::filesystem::path(run.run_dir) / "train_report.json").string();
  throw InputError(
      command + ": the run's scene manifest " +
      (run.scene_manifest_path.empty() ? std::string("is not recorded")
                                       : "'" + run.scene_manifest_path + "' does not exist") +
      "; expected the scene.json the run was trained on (scene_manifest) [" + report_path + "]");
}

}  // namespace eogs::dsm
