// Test helper (not product code: the height range comes from the truth DSM, the benchmark
// shortcut the papers use, where `eogs prepare` estimates it from tie points): the scene
// manifest of a folder in the research layout (`<dir>/<rpc_folder>/*.json`, images beside or in
// `<dir>/images/`, `train.txt`/`test.txt`), built with the camera library as the train helper's
// JAX manifest (tests/unit/train/jax_manifest.cc), for any band count and bit depth; height
// range flagged "truth_benchmark".
#pragma once

#include "io/scene_manifest.h"

#include <filesystem>
#include <string>

namespace eogs::test {

io::SceneManifest MakeResearchManifest(const std::filesystem::path& dir,
                                       const std::string& rpc_folder,
                                       double min_height_m,
                                       double max_height_m,
                                       int bands,
                                       int bit_depth);

}  // namespace eogs::test
