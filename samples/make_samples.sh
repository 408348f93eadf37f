#!/usr/bin/env bash
# Regenerates the sample assets in samples/ with the hdtrack binary (deterministic seeds):
#   walkers/walker_*.bvh  procedural training walkers (hdtrack demo writes them; z up, cm)
#   walk.bvh              a held-out walker the model never sees
#   clip.mp4              a 2 s synthetic side-view clip of walk.bvh scaled to 1750 mm,
#   truth.csv             its truth (SPEC section 4 columns),
#   camera.yml            the camera that filmed it (hdtrack calibrate's format),
#   background.png        the empty scene (for --background),
#   boards/               8 images of a 9x6 checkerboard (25 mm squares) filmed by a known camera
#                         (boards/camera.yml: a 60-degree lens with a little barrel distortion,
#                         placed as in the first image), for `hdtrack calibrate --images`.
# Usage: bash samples/make_samples.sh [path/to/hdtrack]   (default: build/release/app/hdtrack)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
hdtrack="${1:-$here/../build/release/app/hdtrack}"
[ -x "$hdtrack" ] || { echo "make_samples: no hdtrack binary at $hdtrack (build first, or pass its path)" >&2; exit 1; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

# The demo writes the walkers first; a short, cheap run of its other steps.
"$hdtrack" --quiet demo --out "$work/demo" --walkers 8 --frames 60 --particles 30 --seed 1 > "$work/demo.log"
rm -rf "$here/walkers"
mkdir -p "$here/walkers"
cp "$work"/demo/training-walks/walker_*.bvh "$here/walkers/"
cp "$work/demo/held-out-walk.bvh" "$here/walk.bvh"

"$hdtrack" --quiet synth --mocap "$here/walk.bvh" --stature-mm 1750 --view side --size 640x480 --noise 2 --seed 1 \
  --out "$here/clip.mp4" --truth "$here/truth.csv" --camera-out "$here/camera.yml" \
  --background-out "$here/background.png"
rm -rf "$here/boards"
"$hdtrack" --quiet synth --board 9x6 --square 25 --images 8 --noise 1 --seed 1 --out "$here/boards" \
  --camera-out "$here/boards/camera.yml"
echo "make_samples: wrote to $here:"
(cd "$here" && du -ch walkers walk.bvh clip.mp4 truth.csv camera.yml background.png boards | sed 's/^/  /')
