#!/usr/bin/env bash
# Process start-up of vdbmarch: --version, info on the sample, and a 16x9 render with and
# without a preview, each run 20 times after 3 warm-ups (hyperfine); prints the minimum,
# median and peak RSS of each, then a bare main with and without libopenvdb. Pass a second
# binary (e.g. an older build) to compare.
#   VDBMARCH_BUILD=build bench/startup.sh [OTHER_VDBMARCH]
set -euo pipefail
build=${VDBMARCH_BUILD:-build}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$build/vdbmarch_make_sample" "$out/sample.vdb" >/dev/null
for bin in "$build/vdbmarch" "$@"; do
  echo "== $bin"
  for args in "--version" "info $out/sample.vdb" "render $out/sample.vdb -o $out/o.exr --res 16x9" \
              "render $out/sample.vdb -o $out/p.exr --preview $out/p.png --res 16x9"; do
    hyperfine -N -w 3 -r 20 --export-json "$out/h.json" "$bin $args" >/dev/null 2>&1
    /usr/bin/time -f %M -o "$out/rss" "$bin" $args >/dev/null 2>&1 || true
    rss=$(tail -1 "$out/rss")
    python3 - "$out/h.json" "$args" "$rss" <<'PY'
import json, statistics, sys
t = json.load(open(sys.argv[1]))["results"][0]["times"]
print(f"{sys.argv[2].split(' ')[0]:>9} {' '.join(sys.argv[2].split(' ')[4:]) or '':<22} min {min(t)*1e3:6.1f} ms"
      f"  median {statistics.median(t)*1e3:6.1f} ms  peak RSS {int(sys.argv[3])/1024:6.1f} MiB")
PY
  done
done

# The floor: a main that returns at once, without and with libopenvdb (what loading it
# costs any process that links it; docs/benchmarks.md).
echo 'int main() { return 0; }' > "$out/bare.cpp"
c++ -O2 "$out/bare.cpp" -o "$out/bare"
c++ -O2 "$out/bare.cpp" -o "$out/bare_openvdb" -Wl,--no-as-needed -lopenvdb
for bin in bare bare_openvdb; do
  hyperfine -N -w 3 -r 30 --export-json "$out/h.json" "$out/$bin" >/dev/null 2>&1
  python3 - "$out/h.json" "$bin" <<'PY'
import json, statistics, sys
t = json.load(open(sys.argv[1]))["results"][0]["times"]
print(f"{sys.argv[2]:>14} min {min(t)*1e3:6.1f} ms  median {statistics.median(t)*1e3:6.1f} ms")
PY
done
