#!/usr/bin/env bash
# Renders one set of cases with two vdbmarch binaries and requires bit-identical pixels
# (idiff -fail 0 -warn 0): the check behind "pixels are kept bit for bit" in refactors.
#   bench/pixel_identity.sh BASELINE_BIN NEW_BIN [OUT_DIR]
# The cases: the project's sample and the shared real files, at defaults, with the light
# cache off, each traversal, the lattice estimator, nearest interpolation, several lights
# and a background, half output, 2 threads against all cores. The new binary gets the
# camera the baseline resolved (read from its EXR header): the default framing is the
# contract's to change (model.md §4 rev 3) and Camera_test's to check; this script checks
# that the same camera gives the same pixels.
set -euo pipefail
base=$1 new=$2 out=${3:-bench/out/identity}
here=$(cd "$(dirname "$0")/.." && pwd)
shared=$here/../shared/data/vdb
mkdir -p "$out"
sample=$out/sample.vdb
[ -f "$sample" ] || "$(dirname "$new")/vdbmarch_make_sample" "$sample" >/dev/null
res="--res 320x180"
cases=(
  "sample-defaults|$sample|$res"
  "sample-cache-off|$sample|$res --light-cache off"
  "sample-hdda|$sample|$res --traversal hdda"
  "sample-dda|$sample|$res --traversal dda --light-cache off"
  "sample-lattice|$sample|$res --shadow-estimator lattice --spp 2"
  "sample-nearest|$sample|$res --interpolation nearest"
  "sample-lights-bg|$sample|$res --light 0,1,0,1,0.5,0.25 --light -1,0.2,0.3,2 --background 0.05,0.1,0.2 --g 0.4 --sigma-a 0.1,0.2,0.3"
  "sample-half-2threads|$sample|$res --half --threads 2"
  "sample-cache-on|$sample|$res --light-cache on --light 0,1,0,1"
  "smoke1-cache-on-nearest|$shared/openvdb_sample_smoke1_houdini_lib1.1.vdb|$res --light-cache on --interpolation nearest"
  "smoke1-lattice-hdda|$shared/openvdb_sample_smoke1_houdini_lib1.1.vdb|$res --traversal hdda --shadow-estimator lattice --light-cache off"
  "smoke1|$shared/openvdb_sample_smoke1_houdini_lib1.1.vdb|$res"
  "smoke1-dda-lattice|$shared/openvdb_sample_smoke1_houdini_lib1.1.vdb|$res --traversal dda --shadow-estimator lattice"
  "sphere223|$shared/houdini15_fog_sphere_filever223.vdb|$res --traversal hdda"
  "double-dense|$shared/openvdb7_double_precision_dense_smoke.vdb|$res"
  "blender|$shared/blender_mantaflow_smoke_lib8_24grids_0001.vdb|$res --light-cache off"
  "cd-background|$shared/houdini16.5_Cd_vec3s_nonzero_background.vdb|$res --grid density"
)
fail=0
for c in "${cases[@]}"; do
  IFS='|' read -r name vdb flags <<<"$c"
  [ -f "$vdb" ] || { echo "skip $name: no $vdb"; continue; }
  # shellcheck disable=SC2086
  "$base" render "$vdb" -o "$out/$name.base.exr" $flags >/dev/null 2>"$out/$name.base.log" || echo "baseline $name: exit $?"
  camera=""
  [ -f "$out/$name.base.exr" ] && camera=$(oiiotool --info -v "$out/$name.base.exr" | python3 -c '
import json, sys
text = sys.stdin.read()
start = text.index("vdbmarch:scene: \"") + len("vdbmarch:scene: \"")
scene = json.loads(text[start:text.rindex("}") + 1].replace("\\\"", "\""))
c = scene["camera"]
print("--eye %r,%r,%r --lookat %r,%r,%r" % (*c["eye"], *c["lookat"]))')
  # shellcheck disable=SC2086
  "$new" render "$vdb" -o "$out/$name.new.exr" $flags $camera >/dev/null 2>"$out/$name.new.log" || echo "new $name: exit $?"
  if [ ! -f "$out/$name.base.exr" ] && [ ! -f "$out/$name.new.exr" ]; then
    if cmp -s "$out/$name.base.log" "$out/$name.new.log"; then echo "same error  $name"; else echo "DIFFERENT ERROR $name"; fail=1; fi
  elif idiff -fail 0 -warn 0 "$out/$name.base.exr" "$out/$name.new.exr" >/dev/null 2>&1; then
    echo "identical   $name"
  else
    echo "DIFFERENT   $name"; fail=1
  fi
done
exit $fail
