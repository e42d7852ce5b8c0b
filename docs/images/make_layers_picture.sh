#!/bin/sh
# docs/compositing.md's picture: the fire plume rendered once with --layers all, each layer
# shown through the bundled OCIO config's ACES 1.0 SDR-video view, laid out in a row.
#   sh docs/images/make_layers_picture.sh [BUILD]     (default BUILD: build)
set -eu
build=${1:-build}
here=$(cd "$(dirname "$0")" && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$build/vdbmarch_make_sample" "$tmp/plume.vdb" --fire
"$build/vdbmarch" render "$tmp/plume.vdb" --res 240x270 --sigma-s 6 --sigma-a 2 \
    --emission-grid flame --emission-scale 6 --temperature-grid temperature \
    --light 0.3,0.8,0.52,8 --light -0.8,0.1,-0.6,4,4.8,6 --background 0.02,0.03,0.06 \
    --layers all -o "$tmp/o.exr"
config="$build/share/vdbmarch/ocio/config.ocio"
view() {  # view LAYER-CHANNELS OUT
    oiiotool --colorconfig "$config" "$tmp/o.exr" --ch "$1" --chnames R,G,B \
        --ociodisplay:from="Linear Rec.709 (sRGB)" sRGB "ACES 1.0 SDR-video" -d uint8 -o "$2"
}
view R,G,B "$tmp/0.png"
n=1
for layer in light0 light1 emission background; do
    view "$layer.R,$layer.G,$layer.B" "$tmp/$n.png"
    n=$((n + 1))
done
# Transmittance is a fraction, not light: shown as it is, in grey (its green channel).
oiiotool "$tmp/o.exr" --ch transmittance.G,transmittance.G,transmittance.G --chnames R,G,B -d uint8 -o "$tmp/5.png"
oiiotool "$tmp/0.png" "$tmp/1.png" "$tmp/2.png" "$tmp/3.png" "$tmp/4.png" "$tmp/5.png" \
    --mosaic:pad=4 6x1 -o "$here/layers_plume_fire.png"
