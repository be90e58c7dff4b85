#!/usr/bin/env bash
# Installs the dependencies, builds, and runs the main job on the embedded default data.
# Until the full pipeline exists this is `eogs info` and `eogs prepare` on JAX_068.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/install_deps.sh"
"$root/scripts/build.sh"
eogs="${EOGS_BUILD_DIR:-$root/build}/apps/eogs"
out="${1:-$root/quickstart_out}"
mkdir -p "$out"
"$eogs" version
