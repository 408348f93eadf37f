#!/usr/bin/env bash
# The tracker's speed as a ratio to OpenCV's MOG2 on the same frames, in the same run
# (docs/BENCHMARKS.md, "Speed against MOG2"): a fixed synth clip (a held-out walk at 45
# degrees, 640x480, 90 frames; 1280x720 too with SIZES), then ROUNDS rounds of MOG2, track,
# MOG2, interleaved; prints the medians, their ratio and the machine (lscpu's model name).
#   bash scripts/speed_ratio.sh [OUT_DIR]        (after a release build)
# Environment: SIZES ("640x480"), ROUNDS (3), THREADS (track --threads; default: track's),
# TRACK_ARGS (more `track` options, e.g. "--overlay OUT.mp4"), MODEL (a trained model; default:
# trained here on Bandai Namco dataset-2).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=$(realpath "${HDTRACK:-build/release/app/hdtrack}")
mog2=$(realpath "${HDTRACK_MOG2:-build/release/tests/hdtrack_mog2_rate}")
data=${HDTRACK_DATA:-../shared/data}
out=${1:-/tmp/hdtrack-speed}
sizes=${SIZES:-640x480}
rounds=${ROUNDS:-3}
read -r -a track_args <<< "${TRACK_ARGS:-}"
[ -n "${THREADS:-}" ] && track_args+=(--threads "$THREADS")
mkdir -p "$out"
walk=$data/mocap/bandai-namco/dataset-1/dataset-1_walk_happy_001.bvh
[ -f "$walk" ] || { echo "skip: $walk not found" >&2; exit 0; }
model=${MODEL:-$out/model.hdm}
[ -f "$model" ] || "$bin" -q train --mocap "$data/mocap/bandai-namco/dataset-2" --out "$model" > /dev/null

median() { sort -g | awk '{v[NR] = $1} END {print v[int((NR + 1) / 2)]}'; }
cpu=$(lscpu | sed -n 's/^Model name: *//p' | head -1)
for size in $sizes; do
  dir=$out/$size
  mkdir -p "$dir"
  "$bin" -q synth --mocap "$walk" --view oblique:45 --size "$size" --skip-frames 30 --frames 90 --noise 2 \
    --out "$dir/video.mp4" --truth "$dir/truth.csv" --camera-out "$dir/camera.yml" --background-out "$dir/background.png"
  : > "$dir/mog2.txt"; : > "$dir/track.txt"
  for round in $(seq "$rounds"); do
    "$mog2" "$dir/video.mp4" 1 | sed -n 's/.*: \([0-9.]*\) frames\/s/\1/p' >> "$dir/mog2.txt"
    "$bin" track --video "$dir/video.mp4" --camera "$dir/camera.yml" --model "$model" --background "$dir/background.png" \
      --out "$dir/track.csv" "${track_args[@]}" 2>&1 | sed -n 's/.* frames in [0-9.]* s (\([0-9.]*\) fps).*/\1/p' >> "$dir/track.txt"
    "$mog2" "$dir/video.mp4" 1 | sed -n 's/.*: \([0-9.]*\) frames\/s/\1/p' >> "$dir/mog2.txt"
  done
  m=$(median < "$dir/mog2.txt"); t=$(median < "$dir/track.txt")
  printf '%s  %s: track %s frames/s, MOG2 %s frames/s (one thread), ratio %s  [track runs: %s; MOG2 runs: %s]\n' \
    "$cpu" "$size" "$t" "$m" "$(awk -v t="$t" -v m="$m" 'BEGIN {printf "%.3f", t / m}')" \
    "$(paste -sd' ' "$dir/track.txt")" "$(paste -sd' ' "$dir/mog2.txt")"
done
