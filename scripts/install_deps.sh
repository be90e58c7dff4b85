#!/usr/bin/env bash
# The single list of Debian 12 packages eogs needs to build, run and test.
# Idempotent: already-installed packages are skipped by apt. Run as root or with sudo.
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake ninja-build pkg-config clang-format
  # core libraries (DESIGN.md §4)
  libgdal-dev gdal-bin libproj-dev proj-bin libgeographiclib-dev libeigen3-dev
  libopencv-dev libcgal-dev libtbb-dev libcli11-dev nlohmann-json3-dev libtinygltf-dev
  # tests
  libgtest-dev libgmock-dev python3 python3-jsonschema python3-gdal python3-numpy
  # QGIS Processing scripts, tested headless in real QGIS (qgis-scripts/, tests/qgis/)
  qgis python3-qgis
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  sudo_cmd=""
  if [[ $(id -u) -ne 0 ]]; then sudo_cmd="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $sudo_cmd apt-get update -qq
  $sudo_cmd apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# Node tools for the tests (glTF validation): the Khronos validator, project-local, with the
# machine's node/npm (nodejs ships npm; Debian's separate npm package is used when it does not).
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if ! command -v npm >/dev/null 2>&1; then
  sudo_cmd=""
  if [[ $(id -u) -ne 0 ]]; then sudo_cmd="sudo"; fi
  $sudo_cmd apt-get install -y -qq --no-install-recommends nodejs npm
fi
if [[ ! -d "$root/build/node_tools/node_modules/gltf-validator" ]]; then
  npm install --silent --no-audit --no-fund --prefix "$root/build/node_tools" gltf-validator
fi
