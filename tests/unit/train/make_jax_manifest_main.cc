// Benchmark tool: writes the JAX_068 scene manifest (LiDAR height range, flagged
// "truth_benchmark") until `eogs prepare` exists.
//   eogs_train_make_jax_manifest JAX_DIR OUT.json [rpc_ba|rpc_raw]
#include "jax_manifest.h"

#include <cstdio>
#include <exception>

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s JAX_DIR OUT.json [rpc_ba|rpc_raw]\n", argv[0]);
    return 2;
  }
  try {
    const auto manifest =
        eogs::train::testing::MakeJaxManifest(argv[1], argc > 3 ? argv[3] : "rpc_ba");
    eogs::io::WriteSceneManifest(manifest, argv[2]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
