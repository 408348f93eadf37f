#!/usr/bin/env bash
# The real sidewalk clip end to end (issue 13 item 5; docs/BENCHMARKS.md, "The real sidewalk
# clip"): `hdtrack track --camera auto --background auto` on ../shared/data/video/sidewalk/
# walk-side.mp4 (no calibration, no empty first frames), writing the overlay video, track.csv,
# track.bvh and a contact sheet of 8 overlay frames, then the figures against the hand
# annotations in tests/data/sidewalk_annotations.csv (tests/data/README.md): the 2D error in %
# of the figure height per joint group, the legs the right way round, the annotated joints
# inside the segmentation mask and the frames where the whole person is segmented.
#   bash scripts/real_footage.sh [OUT_DIR]        (after a release build)
# Environment: MODEL (a model.hdm; default: trained here on ../shared/data/mocap, about 2 min),
# TRACK_ARGS (more track options), HDTRACK_DATA (the shared data folder).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${HDTRACK:-build/release/app/hdtrack}
annotate=${HDTRACK_ANNOTATE:-build/release/tests/hdtrack_annotate}
data=${HDTRACK_DATA:-../shared/data}
clip=$data/video/sidewalk/walk-side.mp4
annotations=tests/data/sidewalk_annotations.csv
out=${1:-/tmp/hdtrack-real-footage}
person_frames=0:345   # she is in view in frames 0-345 (data README); 346-396 are the empty scene
sheet_frames=20,70,120,165,200,250,300,335
[ -x "$bin" ] && [ -x "$annotate" ] || { echo "build first: cmake --preset release && cmake --build --preset release" >&2; exit 1; }
[ -f "$clip" ] || { echo "$clip not found (the shared data folder; set HDTRACK_DATA)" >&2; exit 1; }
mkdir -p "$out"

model=${MODEL:-$out/model.hdm}
if [ ! -f "$model" ]; then
  echo "== training the model on $data/mocap -> $model"
  "$bin" -q train --mocap "$data/mocap" --out "$model"
fi

echo "== tracking (the camera estimated from the walk first, written to camera.yml to project the track with)"
# shellcheck disable=SC2086
/usr/bin/time -f "track: wall %e s, peak RSS %M KB" "$bin" track --video "$clip" --camera auto --background auto \
  --camera-out "$out/camera.yml" --model "$model" --out "$out/track.csv" --overlay "$out/overlay.mp4" \
  --bvh "$out/track.bvh" ${TRACK_ARGS:-} 2>&1 | tee "$out/track.txt"

echo "== segmentation masks (the same --background auto)"
"$bin" -q segment --video "$clip" --background auto --out "$out/masks"

"$annotate" sheet --video "$out/overlay.mp4" --frames "$sheet_frames" --out "$out/contact_sheet.png" --columns 2 --tile-width 900

echo "== against the hand annotations ($annotations)"
"$annotate" eval --annotations "$annotations" --track "$out/track.csv" --camera "$out/camera.yml" \
  --masks "$out/masks" --frames "$person_frames" --json "$out/figures.json" | tee "$out/figures.txt"
statuses=$(tail -n +2 "$out/track.csv" | awk -F, -v last="${person_frames#*:}" '$1 <= last { n[$3]++ } END { for (s in n) printf "%s %d  ", s, n[s] }')
echo "track statuses over frames ${person_frames}: $statuses"
echo "outputs: $out/overlay.mp4 $out/track.csv $out/track.bvh $out/contact_sheet.png $out/camera.yml $out/figures.json"
