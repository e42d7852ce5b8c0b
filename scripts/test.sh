#!/usr/bin/env bash
# Builds vdbmarch with warnings as errors and runs the whole GoogleTest suite via ctest:
# first the release build (build/), then the ASan+UBSan build (build-asan/).
#   VDBMARCH_SANITIZE=1 scripts/test.sh   # the ASan+UBSan build only
#   VDBMARCH_SANITIZE=0 scripts/test.sh   # the release build only
# The sanitizer build is -O1 with line tables, the product's code under ASan+UBSan, the
# tests' own code under ASan alone and the drivers of the binary (tests/cli) under
# neither (tests/CMakeLists.txt says why); it builds only the test executables and runs
# every in-process test but LightCacheRealFiles and ImageAgreement (whole-image
# consistency comparisons of traversals, threads and real files that take minutes under
# ASan; the release suite runs them, and the traversal, cache and DDA unit tests run the
# same code under ASan); the tests that run the vdbmarch binary (tests/cli,
# tests/cluster, the corpus) run in the release suite only, but for tests/cli/guard (the
# binary's guards against hostile input and farm limits), which runs the ASan binary too. Build and test times are
# printed; on the 2-core reference machine a fresh clone takes 26–30 minutes in all, more when the VM is slow
# (docs/testing.md).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh

run_suite() {  # $1 = release | asan, $2 = the release build's OpenVDB grid archive or ""
  local dir targets=() exclude=()
  if [ "$1" = asan ]; then
    dir=build-asan
    targets=(--target vdbmarch_tests vdbmarch_image_tests vdbmarch_guard_tests)
    exclude=(-E '^(LightCacheRealFiles|ImageAgreement)\.')
    # OpenVDB's grid instantiations are built without sanitizers in both builds (CMakeLists.txt).
    cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVDBMARCH_SANITIZE=ON \
      "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" "-DVDBMARCH_PREBUILT_GRIDS=${2:-}"
    export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
  else
    dir=build
    # The benchmark kernels are not tests (bench/kernels.sh builds them when asked).
    cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DVDBMARCH_WERROR=ON -DVDBMARCH_BENCH=OFF
  fi
  local start=$SECONDS
  cmake --build "$dir" "${targets[@]}"
  echo "scripts/test.sh: $1 build took $((SECONDS - start)) s"
  start=$SECONDS
  ctest --test-dir "$dir" --output-on-failure -j "$(nproc)" "${exclude[@]}"
  echo "scripts/test.sh: $1 suite passed in $((SECONDS - start)) s"
}

case "${VDBMARCH_SANITIZE:-both}" in
  1) run_suite asan "" ;;
  0) run_suite release ;;
  *) run_suite release; run_suite asan "$PWD/build/libvdbmarch_openvdb_grids.a" ;;
esac
