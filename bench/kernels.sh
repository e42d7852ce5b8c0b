#!/usr/bin/env bash
# Builds the Google Benchmark kernels (Release) and runs them: the engine's trilinear
# samples/s per core on the HDDA (sparse) and the dense path; see bench/kernels/README.md.
#   bench/kernels.sh                      # build in build/ (VDBMARCH_BUILD=DIR for another)
#   bench/kernels.sh --benchmark_filter=Camera   # extra flags go to the benchmark binary
# Writes bench/out/kernels.json and prints a markdown table (median of the repetitions).
# VDBMARCH_BENCH_MIN_TIME (seconds per repetition, default 0.5) and
# VDBMARCH_BENCH_REPETITIONS (default 3) size the run: about a minute with the defaults.
set -euo pipefail
cd "$(dirname "$0")/.."
build="${VDBMARCH_BUILD:-build}"
min_time="${VDBMARCH_BENCH_MIN_TIME:-0.5}"
reps="${VDBMARCH_BENCH_REPETITIONS:-3}"

cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DVDBMARCH_BENCH=ON >/dev/null
cmake --build "$build" --target vdbmarch_bench_kernels

mkdir -p bench/out
out=bench/out/kernels.json
# Benchmark 1.7 takes --benchmark_min_time in plain seconds (no "s" suffix).
"$build/bench/kernels/vdbmarch_bench_kernels" --benchmark_format=json --benchmark_min_time="$min_time" \
  --benchmark_repetitions="$reps" --benchmark_report_aggregates_only=true "$@" >"$out.tmp"
mv "$out.tmp" "$out"

python3 - "$out" <<'PY'
import json, sys

data = json.load(open(sys.argv[1]))
ctx = data["context"]
load = ", ".join(f"{x:.2f}" for x in ctx.get("load_avg", []))
print(f"\n{ctx.get('date', '')}, {ctx.get('num_cpus')} CPUs at {ctx.get('mhz_per_cpu')} MHz, load average {load}; "
      f"median of {sys.argv[1]}\n")
units = {"CameraSamples": "samples", "DensityOnly": "samples", "ExactShadow": "cells", "SpansOnly": "rays"}
print("| kernel | medium | M samples/s per core | items | cv |")
print("|---|---|---|---|---|")
rows = {}
for b in data["benchmarks"]:
    if b.get("run_type") == "aggregate" and b.get("aggregate_name") not in ("median", "cv"):
        continue
    kernel, medium = b["run_name"].split("/", 1)
    rows.setdefault((kernel, medium), {})[b.get("aggregate_name", "median")] = b
for (kernel, medium), agg in rows.items():
    med = agg["median"]
    cv = agg.get("cv", {}).get("items_per_second")
    unit = next((u for k, u in units.items() if k in kernel), "items")
    path = "HDDA" if kernel.startswith("BM_Sparse") else "dense DDA"
    cv_text = f"{100 * cv:.1f} %" if cv is not None else ""
    print(f"| {kernel[3:]} ({path}) | {medium} | {med['items_per_second'] / 1e6:.2f} | {unit} | {cv_text} |")
# Issue 6's targets are for the camera path (kernel 1).
notes = []
for kernel, target in (("BM_SparseCameraSamples", 40), ("BM_DenseCameraSamples", 60)):
    got = ", ".join(f"{m} {agg['median']['items_per_second'] / 1e6:.1f}" for (k, m), agg in rows.items() if k == kernel)
    if got:
        notes.append(f"{kernel[3:]}: {got} M samples/s per core (issue 6 target >= {target})")
if notes:
    print("\n" + "\n".join(notes))
PY
