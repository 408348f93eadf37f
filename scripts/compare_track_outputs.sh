#!/usr/bin/env bash
# Compares `hdtrack track` outputs of two binaries on the same synthetic clip and seed
# (a refactoring must leave them byte-identical): silhouettes with a given camera and
# background, with --camera auto --background auto, and 2D landmarks with the camera
# and in a parallel side view. Every output is compared with cmp: track.csv, track.json,
# the BVH, the TRC, the angles CSV and plot, and the overlay video.
#   bash scripts/compare_track_outputs.sh REFERENCE_HDTRACK NEW_HDTRACK [WORKDIR]
set -euo pipefail
cd "$(dirname "$0")/.."
reference="$1" new="$2" work="${3:-$(mktemp -d)}"
mkdir -p "$work"
fail=0

if [ ! -f "$work/data/clip.mp4" ]; then
  mkdir -p "$work/data"
  "$reference" --quiet train --mocap samples/walkers --out "$work/data/model.hdm"
  "$reference" --quiet synth --mocap samples/walk.bvh --view oblique:45 --frames 90 --out "$work/data/clip.mp4" \
    --truth "$work/data/truth.csv" --landmarks2d "$work/data/landmarks.csv" --camera-out "$work/data/camera.yml" \
    --background-out "$work/data/background.png"
  "$reference" --quiet synth --mocap samples/walk.bvh --frames 90 --out "$work/data/side.mp4" \
    --truth "$work/data/side_truth.csv" --landmarks2d "$work/data/side_landmarks.csv" --landmarks-parallel side
fi

d="$work/data"
outputs() {  # the output options, into folder $1
  echo "--out $1/track.csv --bvh $1/track.bvh --trc $1/track.trc --angles $1/angles.csv --angles-plot $1/angles.png --overlay $1/overlay.mp4"
}
declare -A cases=(
  [silhouettes]="--video $d/clip.mp4 --camera $d/camera.yml --background $d/background.png --particles 120"
  [auto]="--video $d/clip.mp4 --camera auto --background auto --particles 120"
  [landmarks]="--landmarks $d/landmarks.csv --camera $d/camera.yml --stature-mm 1700 --video $d/clip.mp4"
  [parallel]="--landmarks $d/side_landmarks.csv --parallel side --px-per-mm 0.1 --origin-px 100,400"
)
for name in silhouettes auto landmarks parallel; do
  for which in reference new; do
    binary="$reference"; [ "$which" = new ] && binary="$new"
    rm -rf "$work/$name/$which" && mkdir -p "$work/$name/$which"
    # shellcheck disable=SC2046
    "$binary" --quiet track --model "$d/model.hdm" --seed 7 ${cases[$name]} $(outputs "$work/$name/$which")
  done
  for file in track.csv track.json track.bvh track.trc angles.csv angles.png overlay.mp4; do
    a="$work/$name/reference/$file" b="$work/$name/new/$file"
    if [ ! -e "$a" ] && [ ! -e "$b" ]; then echo "$name $file: written by neither"; continue; fi
    if cmp -s "$a" "$b"; then echo "$name $file: identical"; else echo "$name $file: DIFFERS"; fail=1; fi
  done
done
[ "$fail" = 0 ] && echo "compare_track_outputs: all outputs identical" || { echo "compare_track_outputs: FAIL"; exit 1; }
