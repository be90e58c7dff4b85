#!/usr/bin/env bash
# Installs the dependencies, builds, and runs the main job on the embedded default: a synthetic
# WorldView-3-like scene (eogs synth) read back by eogs info and turned into a scene manifest by
# eogs prepare; with ../shared/data present, also eogs prepare on JAX_068 and a peer DSM scored
# against its LiDAR (eogs eval). Outputs go to quickstart_out/ (or $1).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/install_deps.sh"
"$root/scripts/build.sh"
eogs="${EOGS_BUILD_DIR:-$root/build}/apps/eogs"
out="${1:-$root/quickstart_out}"
mkdir -p "$out"

# --overwrite: running the quickstart again replaces its outputs.
"$eogs" synth -o "$out/synthetic_scene" --progress --overwrite
"$eogs" info "$out"/synthetic_scene/images/*.ntf > "$out/synthetic_info.txt"
"$eogs" info --json --overwrite -o "$out/synthetic_info.json" "$out"/synthetic_scene/images/*.ntf
"$eogs" prepare "$out"/synthetic_scene/images/*.ntf -o "$out/synthetic_scene.json" --overwrite
echo "wrote $out/synthetic_scene, $out/synthetic_info.{txt,json} and $out/synthetic_scene.json"

jax="$root/../shared/data/jax_068"
if [[ -d "$jax" ]]; then
  "$eogs" info --json --overwrite -o "$out/jax_068_info.json" "$jax"/images/*.tif
  "$eogs" prepare "$jax"/images/*.tif -o "$out/jax_068_scene.json" --overwrite
  "$eogs" eval "$jax/peers/s2p_6views_ba_dsm.tif" "$jax/truth/JAX_068_DSM.tif" \
    --truth-srs EPSG:32617 --cls "$jax/truth/JAX_068_CLS.tif" \
    --mask "$jax/truth/JAX_068_tree_mask.png" -o "$out/s2p_eval.json" --overwrite
else
  echo "(../shared/data/jax_068 not found: skipping the real-data part)"
fi
