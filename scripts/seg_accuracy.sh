#!/usr/bin/env bash
# Background-subtraction accuracy on synthetic walks (docs/BENCHMARKS.md, "Background
# subtraction"): `hdtrack synth` renders a walk with a cast shadow and sensor noise over a
# real photograph; `hdtrack segment` is scored against the truth masks (beside OpenCV's MOG2)
# and its origin cues against the truth pelvis.
# Then the procedural scenes that test the shadow texture test (`synth --clothes dark
# --floor dark|light`, with and without `--shadow`), each segmented with the texture test
# and without it (`--no-shadow-texture`), MOG2 beside them in the same run.
#   bash scripts/seg_accuracy.sh [OUT_DIR]        (after a release build)
# Environment: PARTS ("photo scenes"), NOISE (4 for the photo part), SCENE_NOISE (2), FRAMES (150),
# WALKS (BVH files), VIEWS ("side oblique:30"), SEGMENT_ARGS (more `segment` options for the scenes,
# e.g. "--shadow-max-gain 1").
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
scene_noise=${SCENE_NOISE:-2}
parts=${PARTS:-photo scenes}
mkdir -p "$out"

if [ -n "${WALKS:-}" ]; then read -r -a walks <<< "$WALKS"; else
  walks=("$data/mocap/bandai-namco/dataset-2/dataset-2_walk_normal_001.bvh" "$data/mocap/cmu/07_01.bvh"); fi
read -r -a views <<< "${VIEWS:-side oblique:30}"
if [[ " $parts " == *" photo "* ]]; then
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
fi

# Procedural scenes: clothes / floor / shadow, name:synth options.
scenes=("dark-dark-shadow:--clothes dark --floor dark --shadow"
        "dark-dark:--clothes dark --floor dark"
        "dark-light-shadow:--clothes dark --floor light --shadow"
        "everyday-dark-shadow:--clothes everyday --floor dark --shadow"
        "everyday-default-shadow:--clothes everyday --shadow")
if [[ " $parts " == *" scenes "* ]]; then
for walk in "${walks[@]}"; do
  [ -f "$walk" ] || { echo "skip: $walk not found" >&2; continue; }
  for view in "${views[@]}"; do
    for scene in "${scenes[@]}"; do
      label=${scene%%:*}
      read -r -a synth_args <<< "${scene#*:}"
      name=$(basename "$walk" .bvh)_${view/:/}_$label
      dir=$out/scenes/$name
      mkdir -p "$dir"
      "$bin" -q synth --mocap "$walk" --view "$view" --size 640x480 --stature-mm $stature --frames "$frames" \
        --noise "$scene_noise" "${synth_args[@]}" --out "$dir/video.mp4" --truth "$dir/truth.csv" \
        --masks "$dir/truth_masks" --background-out "$dir/background.png"
      echo "== $name (noise $scene_noise): texture test"
      # shellcheck disable=SC2086
      "$bin" -q segment --video "$dir/video.mp4" --background "$dir/background.png" --out "$dir/masks" \
        --truth-masks "$dir/truth_masks" ${SEGMENT_ARGS:-}
      echo "== $name (noise $scene_noise): colour test alone (--no-shadow-texture)"
      "$bin" -q segment --video "$dir/video.mp4" --background "$dir/background.png" --out "$dir/masks_colour" \
        --truth-masks "$dir/truth_masks" --no-shadow-texture
    done
  done
done
fi
