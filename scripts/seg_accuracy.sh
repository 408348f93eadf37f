#!/usr/bin/env bash
# Background-subtraction accuracy on synthetic walks (docs/BENCHMARKS.md, "Background
# subtraction"): `hdtrack synth` renders a walk with a cast shadow and sensor noise over a
# real photograph; `hdtrack segment` is scored against the truth masks (beside OpenCV's MOG2)
# and its origin cues against the truth pelvis.
#   bash scripts/seg_accuracy.sh [OUT_DIR]        (after a release build)
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${HDTRACK:-build/release/app/hdtrack}
data=${HDTRACK_DATA:-../shared/data}
photo=/usr/share/doc/opencv-doc/examples/data/building.jpg
out=${1:-/tmp/hdtrack-seg-accuracy}
noise=${NOISE:-4}
frames=${FRAMES:-150}
stature=1750
[ -x "$bin" ] || { echo "build first: cmake --preset release && cmake --build --preset release" >&2; exit 1; }
[ -f "$photo" ] || { echo "$photo missing: bash scripts/setup.sh installs opencv-doc" >&2; exit 1; }
mkdir -p "$out"

walks=("$data/mocap/bandai-namco/dataset-2/dataset-2_walk_normal_001.bvh" "$data/mocap/cmu/07_01.bvh")
views=(side oblique:30)
for walk in "${walks[@]}"; do
  [ -f "$walk" ] || { echo "skip: $walk not found" >&2; continue; }
  for view in "${views[@]}"; do
    name=$(basename "$walk" .bvh)_${view/:/}
    dir=$out/$name
    mkdir -p "$dir"
    "$bin" -q synth --mocap "$walk" --view "$view" --size 640x480 --stature-mm $stature --frames "$frames" \
      --background "$photo" --noise "$noise" --shadow --out "$dir/video.mp4" --truth "$dir/truth.csv" \
      --masks "$dir/truth_masks" --camera-out "$dir/camera.yml" --background-out "$dir/background.png"
    # The same scene again (same seed) for the empty scene as a video with its own noise.
    "$bin" -q synth --mocap "$walk" --view "$view" --size 640x480 --stature-mm $stature --frames "$frames" \
      --background "$photo" --noise "$noise" --shadow --out "$dir/again.mp4" --truth "$dir/again.csv" \
      --background-out "$dir/background.mp4"
    echo "== $name (noise $noise, shadow): background image"
    "$bin" -q segment --video "$dir/video.mp4" --background "$dir/background.png" --out "$dir/masks" \
      --truth-masks "$dir/truth_masks" --camera "$dir/camera.yml" --stature-mm $stature --truth "$dir/truth.csv"
    echo "== $name (noise $noise, shadow): background video (the empty scene, as long as the walk)"
    "$bin" -q segment --video "$dir/video.mp4" --background "$dir/background.mp4" --out "$dir/masks_video" \
      --truth-masks "$dir/truth_masks"
  done
done
