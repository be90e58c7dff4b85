#!/usr/bin/env bash
# Configures and builds eogs (Release, warnings as errors) into build/ (or $EOGS_BUILD_DIR).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${EOGS_BUILD_DIR:-$root/build}"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DEOGS_WERROR=ON >/dev/null
cmake --build "$build" -j "$(nproc)"
