#!/usr/bin/env bash
# JAX_068 end to end with the step commands: prepare -> train -> dsm -> eval, on the 19
# WorldView-3 views of ../shared/data/jax_068 with the bundle-adjusted RPCs and the official
# train/test split (8 train, 2 test; the other 9 views are marked unused), EOGS preset, RGB.
# Training is the long step (5000 iterations: about 20 minutes on 2 idle cores of a 2026
# server, AMD EPYC with AVX-512; `eogs bench raster` says how
# fast this machine is); `eogs train` checkpoints and resumes with --resume.
# Usage: examples/jax_068.sh [OUT_DIR]   (EOGS=path/to/eogs to choose the binary)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
eogs="${EOGS:-$root/build/apps/eogs}"
jax="${JAX_068:-$root/../shared/data/jax_068}"
out="${1:-jax_068_out}"
mkdir -p "$out"

# 1. The scene: UTM frame, height range from tie points, affine cameras, split.
"$eogs" prepare "$jax"/images/*.tif --rpc-json-dir "$jax/rpc_ba" --split-dir "$jax" \
  -o "$out/scene.json" --overwrite --progress

# 2. Training (EOGS preset; checkpoints every 500 iterations so that an interrupted run
#    resumes with: eogs train "$out/scene.json" -o "$out/run" --resume "$out/run", which
#    keeps the run's options).
"$eogs" train "$out/scene.json" -o "$out/run" --preset eogs --mode rgb --seed 1337 \
  --checkpoint-every 500 --progress

# 3. The DSM: nadir render, 0.5 m cells, Float32 COG in EPSG:32617 with a provenance sidecar.
"$eogs" dsm "$out/run" -o "$out/dsm.tif" --cell-size 0.5 --overwrite --progress

# 4. Accuracy against the LiDAR (DFC2019/EOGS protocol, tree mask for the headline).
"$eogs" eval "$out/dsm.tif" "$jax/truth/JAX_068_DSM.tif" \
  --truth-srs EPSG:32617 \
  --cls "$jax/truth/JAX_068_CLS.tif" \
  --mask "$jax/truth/JAX_068_tree_mask.png" \
  -o "$out/eval.json" --error-map "$out/error_map.tif" --overwrite --progress
