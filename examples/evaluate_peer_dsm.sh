#!/usr/bin/env bash
# Evaluation only: scores the s2p peer DSM of JAX_068 (../shared/data/jax_068/peers, 6 views,
# bundle-adjusted RPCs) against the JAX_068 LiDAR with the DFC2019/EOGS protocol, as
# `eogs eval` does for any DSM. Expected (data README): MAE 1.52 m with the tree mask over 79 %
# of the truth grid, 1.55 m without it. Writes into $1 (default: eval_peer_out/).
# Usage: examples/evaluate_peer_dsm.sh [OUT_DIR]   (EOGS=path/to/eogs to choose the binary)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
eogs="${EOGS:-$root/build/apps/eogs}"
jax="${JAX_068:-$root/../shared/data/jax_068}"
out="${1:-eval_peer_out}"
mkdir -p "$out"

# The truth has no georeferencing of its own: JAX_068_DSM.txt beside it gives the grid, and
# --truth-srs its CRS. Water (class 9 of the CLS raster) is excluded; the tree mask gives the
# headline score. The error map and the registered DSM are Float32 COGs on the truth grid.
"$eogs" eval "$jax/peers/s2p_6views_ba_dsm.tif" "$jax/truth/JAX_068_DSM.tif" \
  --truth-srs EPSG:32617 \
  --cls "$jax/truth/JAX_068_CLS.tif" \
  --mask "$jax/truth/JAX_068_tree_mask.png" \
  -o "$out/s2p_eval.json" \
  --error-map "$out/s2p_error_map.tif" \
  --registered "$out/s2p_registered.tif" \
  --overwrite --progress

# The products as GIS tools see them: UTM CRS, NaN nodata, units, statistics, overviews.
gdalinfo -stats "$out/s2p_error_map.tif" | grep -E 'ID\["EPSG",32617\]\]$|NoData|Unit Type|STATISTICS_MEAN|Overviews'
