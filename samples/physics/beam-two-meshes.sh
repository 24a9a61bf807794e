#!/bin/sh
# The beam sample (a leather bar 0.4 m x 3 cm, clamped over its left end, at 1000 px/m) at
# rest under its weight, meshed at 8 px and at 4 px: the same material bends the same. Writes
# OUT/frame_0000.png (mesh 8), OUT/frame_0001.png (mesh 4) and OUT/sheet.png (side by side).
#   sh samples/physics/beam-two-meshes.sh [OUT]      (WARPMORPH=path/to/warpmorph to choose the binary)
set -eu
W=${WARPMORPH:-warpmorph}
out=${1:-beam-meshes}
here=$(dirname "$0")
mkdir -p "$out"
k=0
for size in 8 4; do
  "$W" simulate "$here/beam.svg" --pin 40,60,52,90 --material leather --px-per-metre 1000 \
    --mesh-size "$size" --static --background '#f4efe1' -o "$out/frame_000$k.png"
  k=$((k + 1))
done
"$W" encode "$out" --sheet "$out/sheet.png" --sheet-cols 2 --sheet-count 2
