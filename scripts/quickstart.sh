#!/usr/bin/env bash
# Installs the dependencies, builds, and runs the main job on the embedded default: a synthetic
# WorldView-3-like scene (eogs synth) read back by eogs info; with ../shared/data present, also a
# peer DSM scored against the JAX_068 LiDAR (eogs eval). Outputs go to quickstart_out/ (or $1).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/install_deps.sh"
"$root/scripts/build.sh"
eogs="${EOGS_BUILD_DIR:-$root/build}/apps/eogs"
out="${1:-$root/quickstart_out}"
mkdir -p "$out"

"$eogs" synth -o "$out/synthetic_scene" --progress
"$eogs" info "$out"/synthetic_scene/images/*.ntf > "$out/synthetic_info.txt"
"$eogs" info --json -o "$out/synthetic_info.json" "$out"/synthetic_scene/images/*.ntf
echo "wrote $out/synthetic_scene and $out/synthetic_info.{txt,json}"

jax="$root/../shared/data/jax_068"
if [[ -d "$jax" ]]; then
  "$eogs" info --json -o "$out/jax_068_info.json" "$jax"/images/*.tif
  "$eogs" eval "$jax/peers/s2p_6views_ba_dsm.tif" "$jax/truth/JAX_068_DSM.tif" \
    --truth-srs EPSG:32617 --cls "$jax/truth/JAX_068_CLS.tif" \
    --mask "$jax/truth/JAX_068_tree_mask.png" -o "$out/s2p_eval.json"
else
  echo "(../shared/data/jax_068 not found: skipping the real-data part)"
fi
