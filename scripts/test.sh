#!/usr/bin/env bash
# Builds vdbmarch with warnings as errors and runs the whole GoogleTest suite via ctest.
# Set VDBMARCH_SANITIZE=1 for the ASan+UBSan build (in build-asan/).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
if [ "${VDBMARCH_SANITIZE:-0}" = 1 ]; then
  dir=build-asan
  cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVDBMARCH_SANITIZE=ON
  export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
else
  dir=build
  cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DVDBMARCH_WERROR=ON
fi
cmake --build "$dir"
ctest --test-dir "$dir" --output-on-failure -j "$(nproc)"
