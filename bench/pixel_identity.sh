#!/usr/bin/env bash
# Renders one set of cases with two vdbmarch binaries and requires bit-identical pixels
# (idiff -fail 0 -warn 0): the check behind "pixels are kept bit for bit" in refactors.
#   bench/pixel_identity.sh BASELINE_BIN NEW_BIN [OUT_DIR [MAX_RMS]]
# With MAX_RMS (e.g. 1e-5), a case whose pixels (or deep samples) differ passes when their
# relative RMS difference (bench/relative_rms.py) is at most that: the check for a kernel
# that only rounds differently.
# The cases: the project's sample and the shared real files, at defaults, with the light
# cache off, each traversal, the lattice estimator, nearest interpolation, several lights
# and a background, half output, 2 threads against all cores; emission, temperature,
# physical blackbody, colour grids, point lights, layers and deep files on real caches. The new binary gets the
# camera the baseline resolved (read from its EXR header): the default framing is the
# contract's to change (model.md §4 rev 3) and Camera_test's to check; this script checks
# that the same camera gives the same pixels. A case whose file is written nvdb:PATH renders
# PATH with the baseline and, with the new binary, the .nvdb nanovdb_convert makes of it
# (model.md §11: a float .nvdb renders as its .vdb; its density is a NanoField).
set -euo pipefail
base=$1 new=$2 out=${3:-bench/out/identity} max_rms=${4:-}
here=$(cd "$(dirname "$0")/.." && pwd)
shared=$here/../shared/data/vdb
pyro=$here/tests/data/pyro
mkdir -p "$out"
sample=$out/sample.vdb
[ -f "$sample" ] || "$(dirname "$new")/vdbmarch_make_sample" "$sample" >/dev/null
plume=$out/plume.vdb
[ -f "$plume" ] || "$(dirname "$new")/vdbmarch_make_sample" "$plume" --fire >/dev/null
flame=$out/flame-alone.vdb
[ -f "$flame" ] || "$(dirname "$new")/vdbmarch_make_sample" "$flame" --fire --no-smoke >/dev/null
# OpenVDB's own fog sphere (a level set made fog): its flat interior is uniform bricks.
fog=$out/fog-sphere-120.vdb
[ -f "$fog" ] || vdb_tool -sphere dim=120 -ls2fog -write "$fog" >/dev/null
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
  # model.md §8–9 and the point light (issue #24 item 2): emission with and without a
  # temperature, physical blackbody, the colour grid, point lights inside and outside the
  # medium, layers, and the deep file beside the beauty.
  "embergen-fire|$pyro/embergen_fire_a_30.vdb|$res --grid flames --sigma-s 6 --sigma-a 2 --emission-grid temperature --emission-scale 0.3 --temperature-grid temperature --temperature-scale 2500"
  "embergen-flames-physical-hdda|$pyro/embergen_fire_a_30.vdb|$res --grid flames --sigma-s 6 --sigma-a 2 --emission-grid flames --emission-scale 3 --temperature-grid temperature --temperature-scale 2500 --blackbody-mode physical --traversal hdda"
  "openusd-heat-layers|$pyro/openusd_densityAndHeat.vdb|$res --up 0,0,1 --sigma-s 4 --sigma-a 1 --emission-grid heat --emission-scale 4 --temperature-grid heat --temperature-scale 2000 --temperature-offset -0.2 --layers all"
  "openusd-emission-colour-dda|$pyro/openusd_densityAndHeat.vdb|$res --up 0,0,1 --sigma-s 4 --sigma-a 1,2,3 --emission-grid heat --emission-color 1,0.4,0.1 --traversal dda --light-cache off"
  "blender-colour-grid|$shared/blender_mantaflow_smoke_lib8_24grids_0001.vdb|$res --color-grid color_r,color_g,color_b --emission-grid emission --emission-scale 10 --temperature-grid temperature --temperature-scale 1500 --temperature-offset -0.7"
  "plume-fire-layers|$plume|$res --emission-grid flame --emission-scale 6 --temperature-grid temperature --layers scatter,light0,emission,transmittance,Z"
  "smoke1-point-lights|$shared/openvdb_sample_smoke1_houdini_lib1.1.vdb|$res --point-light 0,0,0,40 --point-light 30,60,10,400,200,100 --light 0,1,0,0.5"
  "smoke1-point-lattice-hdda|$shared/openvdb_sample_smoke1_houdini_lib1.1.vdb|$res --point-light 0,0,0,40 --shadow-estimator lattice --traversal hdda --layers all"
  "sample-layers-lights|$sample|$res --light 0,1,0,1,0.5,0.25 --light -1,0.2,0.3,2 --layers all"
  "sample-deep|$sample|$res --deep DEEP"
  # Layers and deep together, chromatic σt with and without grid terms (the kernel's sinks).
  "sample-chromatic-layers-deep|$sample|$res --sigma-a 0.1,0.3,0.6 --light 0,1,0,1 --light -1,0.2,0.3,2 --layers all --deep DEEP"
  "plume-chromatic-terms-layers-deep-dda|$plume|$res --emission-grid flame --emission-scale 6 --temperature-grid temperature --sigma-a 0.5,1,2 --layers all --deep DEEP --traversal dda --light-cache off"
  # Fire without smoke (model.md §8): an empty density, the emission's support alone.
  "flame-alone|$flame|$res --emission-grid flame --emission-scale 6 --temperature-grid temperature"
  "flame-alone-hdda-layers|$flame|$res --emission-grid flame --emission-scale 6 --traversal hdda --layers all"
  "flame-alone-dda-deep|$flame|$res --emission-grid flame --emission-scale 6 --traversal dda --deep DEEP"
  # NanoVDB (issue #24 item 3): the density a NanoField, the other grids decoded.
  "sample-nvdb|nvdb:$sample|$res"
  "sample-nvdb-hdda-deep|nvdb:$sample|$res --traversal hdda --deep DEEP --light-cache on"
  "smoke1-nvdb-point-layers-hdda|nvdb:$shared/openvdb_sample_smoke1_houdini_lib1.1.vdb|$res --point-light 0,0,0,40 --traversal hdda --layers all"
  "smoke1-nvdb-lattice-dda|nvdb:$shared/openvdb_sample_smoke1_houdini_lib1.1.vdb|$res --shadow-estimator lattice --traversal dda"
  "blender-nvdb-cache-on|nvdb:$shared/blender_mantaflow_smoke_lib8_24grids_0001.vdb|$res --light-cache on --traversal hdda"
  "plume-nvdb-fire-layers|nvdb:$plume|$res --emission-grid flame --emission-scale 6 --temperature-grid temperature --layers all --traversal hdda"
  "fog-sphere|$fog|$res --sigma-s 0.9 --sigma-a 0.1"
  "fog-sphere-cache-off-hdda|$fog|$res --sigma-s 0.9 --sigma-a 0.1 --light-cache off --traversal hdda"
  "fog-sphere-dda-deep|$fog|$res --sigma-s 0.9 --sigma-a 0.1 --light-cache off --traversal dda --deep DEEP"
  "fog-sphere-layers-lights|$fog|$res --light 0,1,0,1,0.5,0.25 --light -1,0.2,0.3,2 --layers all --light-cache on"
  "embergen-deep-fine|$pyro/embergen_fire_a_30.vdb|$res --grid flames --sigma-s 6 --sigma-a 2 --emission-grid flames --emission-scale 3 --temperature-grid temperature --deep DEEP --deep-opacity 0.005"
)
# Two deep files hold the same samples: byte for byte but for the header's capDate (the
# only field that changes between identical runs, docs/cli.md), whose value has one length.
same_deep() {
  [ -f "$1" ] && [ -f "$2" ] || return 1
  [ "$(stat -c %s "$1")" = "$(stat -c %s "$2")" ] || return 1
  local differing
  differing=$(cmp -l "$1" "$2" | awk '{print $1}') || true
  [ -z "$differing" ] && return 0
  local first last
  first=$(echo "$differing" | head -1) last=$(echo "$differing" | tail -1)
  # Every differing byte inside capDate's value: within 19 bytes of each other, in the header.
  [ $((last - first)) -lt 19 ] && grep -qa capDate <(head -c "$last" "$1")
}

# The same deep samples in two files whose headers differ (another input's path): every
# pixel's samples as oiiotool dumps them, but for the first line, which names the file.
same_deep_samples() {
  [ -f "$1" ] && [ -f "$2" ] || return 1
  cmp -s <(oiiotool --dumpdata "$1" | tail -n +2) <(oiiotool --dumpdata "$2" | tail -n +2)
}

# Whether NEW is within max_rms of REFERENCE; sets rms to the figure.
within() {
  rms=$(python3 "$here/bench/relative_rms.py" "$1" "$2") || return 1
  python3 -c "import sys; sys.exit(0 if float('$rms') <= float('$max_rms') else 1)"
}

fail=0
for c in "${cases[@]}"; do
  rms=""
  IFS='|' read -r name vdb flags <<<"$c"
  input=$vdb
  if [[ $vdb == nvdb:* ]]; then
    vdb=${vdb#nvdb:} input=$out/$name.nvdb
    [ -f "$input" ] || nanovdb_convert -f "$vdb" "$input" >/dev/null
  fi
  [ -f "$vdb" ] || { echo "skip $name: no $vdb"; continue; }
  # shellcheck disable=SC2086
  "$base" render "$vdb" -o "$out/$name.base.exr" ${flags//DEEP/$out/$name.base.deep.exr} >/dev/null 2>"$out/$name.base.log" || echo "baseline $name: exit $?"
  camera=""
  [ -f "$out/$name.base.exr" ] && camera=$(oiiotool --info -v "$out/$name.base.exr" | python3 -c '
import json, sys
text = sys.stdin.read()
start = text.index("vdbmarch:scene: \"") + len("vdbmarch:scene: \"")
scene = json.loads(text[start:text.rindex("}") + 1].replace("\\\"", "\""))
c = scene["camera"]
print("--eye %r,%r,%r --lookat %r,%r,%r" % (*c["eye"], *c["lookat"]))')
  # shellcheck disable=SC2086
  "$new" render "$input" -o "$out/$name.new.exr" ${flags//DEEP/$out/$name.new.deep.exr} $camera >/dev/null 2>"$out/$name.new.log" || echo "new $name: exit $?"
  deep_check=same_deep
  [ "$input" = "$vdb" ] || deep_check=same_deep_samples
  if [[ $flags == *DEEP* ]] && ! $deep_check "$out/$name.base.deep.exr" "$out/$name.new.deep.exr"; then
    if [ -n "$max_rms" ] && within "$out/$name.new.deep.exr" "$out/$name.base.deep.exr"; then
      echo "within      $name (deep, relative RMS $rms)"
    else
      echo "DIFFERENT   $name (deep${rms:+, relative RMS $rms})"; fail=1; continue
    fi
  fi
  if [ ! -f "$out/$name.base.exr" ] && [ ! -f "$out/$name.new.exr" ]; then
    if cmp -s "$out/$name.base.log" "$out/$name.new.log"; then echo "same error  $name"; else echo "DIFFERENT ERROR $name"; fail=1; fi
  elif idiff -fail 0 -warn 0 "$out/$name.base.exr" "$out/$name.new.exr" >/dev/null 2>&1; then
    echo "identical   $name"
  elif [ -n "$max_rms" ] && within "$out/$name.new.exr" "$out/$name.base.exr"; then
    echo "within      $name (relative RMS $rms)"
  else
    echo "DIFFERENT   $name${rms:+ (relative RMS $rms)}"; fail=1
  fi
done
exit $fail
