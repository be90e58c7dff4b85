#!/usr/bin/env bash
# Installs the dependencies, builds, and runs the main job (eogs run) on the embedded default, a
# synthetic WorldView-3-like scene made by eogs synth; with ../shared/data present, also eogs
# prepare on JAX_068 (raw RPCs) and a peer DSM scored against its LiDAR (eogs eval). Outputs go
# to quickstart_out/ (or $1).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/install_deps.sh"
"$root/scripts/build.sh" eogs  # the tool only; ./scripts/test.sh builds the tests
eogs="${EOGS_BUILD_DIR:-$root/build}/apps/eogs"
out="${1:-$root/quickstart_out}"
mkdir -p "$out"

# The embedded default: a synthetic WorldView-3-like scene (128 m at 1 m GSD, 8 dates, 11-bit PAN
# NITFs with RPC00B and IMD sidecars, exact truth), then the main job on it: prepare, EOGS++
# training (1500 iterations: minutes on 2 cores), TSDF and nadir DSMs, mesh (PLY + glb),
# orthophoto and the accuracy report against the generated truth. --overwrite/--force: running
# the quickstart again replaces its outputs.
scene="$out/synthetic_scene"
"$eogs" synth -o "$scene" --size-m 128 --gsd 1 --views 8 --seed 3 --progress --overwrite
"$eogs" info "$scene"/images/*.ntf > "$out/synthetic_info.txt"
"$eogs" run "$scene"/images/*.ntf -o "$out/synthetic_run" --preset eogspp --iterations 1500 \
  --truth "$scene/truth/SYN_DSM.tif" --cls "$scene/truth/SYN_CLS.tif" \
  --mask "$scene/truth/SYN_tree_mask.png" --progress --force
echo "wrote $out/synthetic_run: dsm.tif, dsm_nadir.tif, mesh.ply, mesh.glb, ortho.tif," \
  "eval/ and run_report.json"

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
