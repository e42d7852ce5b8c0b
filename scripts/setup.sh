#!/usr/bin/env bash
# One command from a fresh Debian 12 machine to a rendered sample:
# installs dependencies, builds (Release), generates data/sample_cloud.vdb and renders it
# to sample.exr (linear) and sample_preview.png (display-referred, via OCIO), and installs
# vdbmarch under $VDBMARCH_PREFIX (default /usr/local), so `vdbmarch` is on PATH.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build
build/vdbmarch_make_sample data/sample_cloud.vdb
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
$SUDO cmake --install build --prefix "${VDBMARCH_PREFIX:-/usr/local}"
build/vdbmarch render data/sample_cloud.vdb -o sample.exr --preview sample_preview.png -v
echo "rendered sample.exr and sample_preview.png; installed $(command -v vdbmarch || echo "${VDBMARCH_PREFIX:-/usr/local}/bin/vdbmarch (add its folder to PATH)")"
