#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan + UBSan) in build-fuzz/ and runs them on
# their seed corpora in tests/fuzz/corpus/ (new inputs go to build-fuzz/corpus-*/).
#   scripts/fuzz.sh                 # every target (layout, scene, nvdb), 60 s each
#   scripts/fuzz.sh layout 600      # one target for 10 minutes
# Findings (crash-*, timeout-*, oom-*) are written to build-fuzz/findings/.
set -euo pipefail
cd "$(dirname "$0")/.."
targets=${1:-"layout scene nvdb"}
seconds=${2:-60}
CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DVDBMARCH_FUZZ=ON -DVDBMARCH_TESTS=OFF -DVDBMARCH_WERROR=OFF >/dev/null
for t in $targets; do cmake --build build-fuzz --target "vdbmarch_${t}_fuzz"; done
mkdir -p build-fuzz/findings
export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
for t in $targets; do
  mkdir -p "build-fuzz/corpus-$t"
  dict=(); [ -f "tests/fuzz/$t.dict" ] && dict=(-dict="tests/fuzz/$t.dict")
  "build-fuzz/tests/fuzz/targets/vdbmarch_${t}_fuzz" "build-fuzz/corpus-$t" "tests/fuzz/corpus/$t" \
    "${dict[@]}" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=3072 -max_len=65536 \
    -artifact_prefix=build-fuzz/findings/"$t"- -print_final_stats=1
done
