#!/usr/bin/env bash
# The camera from a walk (`hdtrack calibrate --from-video`) against the truth on synth clips
# filmed with known cameras (docs/BENCHMARKS.md, "Camera from a walk"), and tracking with the
# estimated camera against tracking with the true one.
#   bash scripts/walk_calibration.sh [OUT_DIR]        (after a release build)
# Each case: synth films a held-out walk (Bandai Namco dataset-1, normal_001) at 640x480 with
# --noise 2 and no empty frame; calibrate --from-video gets the video and the stature only
# (plus --hfov where the view is side-on, the focal length then being unobservable), with
# --background auto. With TRACK=1 (default) the first cases are also tracked (model trained on
# dataset-2) with the true camera and with the estimate placed at the true camera's floor
# position and yaw (--align-to: a walk cannot tell where the world's origin and axes are).
# Environment: FRAMES (90), TRACK (1), TRACK_CASES (3), PARTICLES (250).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=$(realpath "${HDTRACK:-build/release/app/hdtrack}")
data=${HDTRACK_DATA:-../shared/data}
out=${1:-/tmp/hdtrack-walk-calibration}
frames=${FRAMES:-90}
track=${TRACK:-1}
track_cases=${TRACK_CASES:-3}
particles=${PARTICLES:-250}
walk=$data/mocap/bandai-namco/dataset-1/dataset-1_walk_normal_001.bvh
stature=1750
[ -x "$bin" ] || { echo "build first: cmake --preset release && cmake --build --preset release" >&2; exit 1; }
[ -f "$walk" ] || { echo "missing $walk (shared data)" >&2; exit 1; }
mkdir -p "$out"
rm -f "$out/tracking.txt"

# name view height pitch roll hfov calibrate-options
cases=(
  "low-level oblique:45 800 0 0 60 -"
  "hip-10deg oblique:45 1000 10 0 50 -"
  "high-25deg oblique:45 2500 25 0 70 -"
  "eye-roll oblique:60 1600 8 2 65 -"
  "front-15deg front 2000 15 -1.5 55 -"
  "side-level side 1000 0 0 55 --hfov=55"
  "side-12deg side 1800 12 1 60 --hfov=60"
)

model=$out/model-dataset-2.hdm
if [ "$track" = 1 ] && [ ! -f "$model" ]; then
  echo "== training on $data/mocap/bandai-namco/dataset-2"
  "$bin" -q train --mocap "$data/mocap/bandai-namco/dataset-2" --out "$model"
fi

summarise() {  # eval output -> "absolute pelvis-aligned"
  awk '/^absolute/ {a = $2} /^pelvis-aligned/ {p = $2} END {printf "%s %s\n", a, p}'
}

printf "%-12s %-10s | %6s %6s %5s %6s | %6s %6s %5s %6s %-4s | %6s %6s %5s %6s\n" case view \
  "h mm" "pitch" roll hfov "h mm" "pitch" roll hfov "est" "dh %" "dpitch" droll "df %" | tee "$out/table.txt"
n=0
for c in "${cases[@]}"; do
  read -r name view height pitch roll hfov extra <<< "$c"
  [ "$extra" = - ] && extra=""
  dir=$out/$name
  mkdir -p "$dir"
  "$bin" -q synth --mocap "$walk" --view "$view" --size 640x480 --frames "$frames" --noise 2 --stature-mm "$stature" \
    --camera-height "$height" --pitch "$pitch" --roll "$roll" --hfov "$hfov" --out "$dir/video.mp4" \
    --truth "$dir/truth.csv" --camera-out "$dir/true.yml" --background-out "$dir/background.png"
  "$bin" calibrate --from-video "$dir/video.mp4" --stature-mm "$stature" $extra --background auto \
    --out "$dir/walk.yml" --report "$dir/walk.json" > "$dir/calibrate.txt" 2>&1
  focal_px=$(awk '/^fx:/ {print $2}' "$dir/true.yml")
  python3 - "$dir/walk.json" "$name" "$view" "$height" "$pitch" "$roll" "$hfov" "$focal_px" <<'EOF' | tee -a "$out/table.txt"
import json, sys
r = json.load(open(sys.argv[1]))
name, view = sys.argv[2], sys.argv[3]
h, pitch, roll, hfov, f = map(float, sys.argv[4:9])
print("%-12s %-10s | %6.0f %6.1f %5.1f %6.1f | %6.0f %6.2f %5.2f %6.1f %-4s | %6.1f %6.2f %5.2f %6s" % (
    name, view, h, pitch, roll, hfov, r["height_mm"], r["pitch_deg"], r["roll_deg"], r["hfov_deg"],
    "yes" if r["focal_estimated"] else "no", 100 * (r["height_mm"] - h) / h, r["pitch_deg"] - pitch,
    r["roll_deg"] - roll, "%.1f" % (100 * (r["focal_px"] - f) / f) if r["focal_estimated"] else "-"))
EOF
  n=$((n + 1))
  if [ "$track" = 1 ] && [ "$n" -le "$track_cases" ]; then
    "$bin" -q calibrate --from-video "$dir/video.mp4" --stature-mm "$stature" $extra --background auto \
      --align-to "$dir/true.yml" --out "$dir/aligned.yml" > /dev/null
    for cam in true aligned; do
      "$bin" -q track --video "$dir/video.mp4" --camera "$dir/$cam.yml" --model "$model" --background auto \
        --stature-mm "$stature" --particles "$particles" --out "$dir/track-$cam.csv"
      echo "$name $cam $("$bin" eval --truth "$dir/truth.csv" --estimate "$dir/track-$cam.csv" | summarise)" |
        tee -a "$out/tracking.txt"
    done
  fi
done
if [ -f "$out/tracking.txt" ]; then
  echo
  echo "tracking (MPJPE mm, absolute and pelvis-aligned): case, camera, absolute, pelvis-aligned"
  cat "$out/tracking.txt"
fi
