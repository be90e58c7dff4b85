#!/usr/bin/env bash
# Configures and builds eogs (Release, warnings as errors) into build/ (or $EOGS_BUILD_DIR).
#   build.sh            every target (the tool, the tests, the benchmarks)
#   build.sh TARGET...  only those targets and what they need (the quickstart builds just eogs)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${EOGS_BUILD_DIR:-$root/build}"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DEOGS_WERROR=ON >/dev/null
targets=()
for t in "$@"; do targets+=(--target "$t"); done
cmake --build "$build" -j "$(nproc)" "${targets[@]}"
