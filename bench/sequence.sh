#!/usr/bin/env bash
# A local 24-frame sequence, end to end, as the pipeline runs it: generates the animated
# sample (vdbmarch_make_sample --frame 1..24 as cloud.1001..1024.vdb), renders it in one
# process with previews and a JSON log, prints the wall time and per-frame figures, and
# makes the contact sheet of docs/pipeline.md (docs/images/sequence_contact_sheet.png).
#   bench/sequence.sh                  # build in build/ (VDBMARCH_BUILD=DIR for another)
#   VDBMARCH_SEQUENCE_RES=1280x720 bench/sequence.sh
set -euo pipefail
cd "$(dirname "$0")/.."
build="${VDBMARCH_BUILD:-build}"
res="${VDBMARCH_SEQUENCE_RES:-640x360}"
out=bench/out/sequence
cmake --build "$build" --target vdbmarch vdbmarch_make_sample >/dev/null
rm -rf "$out" && mkdir -p "$out"

start=$(date +%s.%N)
for f in $(seq 1 24); do
  "$build/vdbmarch_make_sample" "$out/cloud.$((1000 + f)).vdb" --frame "$f" >/dev/null
done
made=$(date +%s.%N)
"$build/vdbmarch" render "$out/cloud.####.vdb" -o "$out/cloud.####.exr" --preview "$out/cloud.####.png" \
  --res "$res" --eye 0,0.4,12.5 --lookat 0,0,0 --log-format json --log-file "$out/log.jsonl"
done_=$(date +%s.%N)

python3 - "$out/log.jsonl" "$res" "$start" "$made" "$done_" <<'PY'
import json, sys
sys.argv[3:6] = [float(sys.argv[4]) - float(sys.argv[3]), float(sys.argv[5]) - float(sys.argv[4])]
events = [json.loads(l) for l in open(sys.argv[1])]
ends = [e for e in events if e["event"] == "frame_end" and e["status"] == "rendered"]
summary = events[-1]
secs = [e["seconds"] for e in ends]
print(f"24-frame sequence at {sys.argv[2]}: generated in {sys.argv[3]:.1f} s, rendered in "
      f"{sys.argv[4]:.1f} s wall ({summary['seconds']:.1f} s in vdbmarch), exit {summary['exit_code']}")
print(f"per frame: min {min(secs):.2f} s, median {sorted(secs)[len(secs)//2]:.2f} s, max {max(secs):.2f} s; "
      f"{sum(e['camera_rays'] for e in ends)} camera rays, {sum(e['samples'] for e in ends)} camera samples, "
      f"{sum(e['shadow_samples'] for e in ends)} shadow samples")
PY

# Six frames a row, every frame labelled with its number.
frames=()
for f in $(seq 1001 1024); do frames+=("$out/cloud.$f.png"); done
oiiotool "${frames[@]}" --mosaic:pad=4 6x4 --resize 50% -o docs/images/sequence_contact_sheet.png
echo "wrote docs/images/sequence_contact_sheet.png"
