#!/usr/bin/env bash
# Tracking accuracy on walks of styles the model never saw, by the one Bandai Namco body it was trained on (docs/BENCHMARKS.md, "Tracking accuracy
# and speed"). The model is trained on Bandai Namco dataset-2; it is tested on dataset-1
# walks (other takes; styles it saw and styles it never saw) and on the CMU walk (another
# subject, another capture system).
#   a. 2D-landmark mode (paper section 4.1): exact landmarks in a parallel side view,
#      the error measured with the figure 160 px tall;
#   b. silhouette mode: `hdtrack synth` videos at 640x480 (--noise 2) from the side and
#      at 45 degrees, tracked with --levels all and --levels root. Each walk gives
#      segments of FRAMES frames starting at each of STARTS: 2 s keeps the figure about
#      280 px tall with every frame in view (a longer walk makes synth pull the camera
#      back, or use a telephoto lens at 45 degrees).
#   bash scripts/style_accuracy.sh [OUT_DIR]        (after a release build)
#   The figure wears `synth --clothes parts` (every body part its own colour) and
#   `--clothes symmetric` (left and right limbs alike, as most clothes are): the
#   colour-layout term of the silhouette cost can use the occlusion of one leg by the
#   other only when they differ.
# Environment: FRAMES (60), STARTS ("30 120"), PARTICLES (250), NOISE (2), SEEDS ("1"), WALKS (file list),
# VIEWS ("side oblique:45"), MODES ("landmarks silhouettes"), CLOTHES ("parts symmetric"), LEVELS ("all root"),
# TRACK_ARGS (more `track` options, e.g. "--colour-weight 0"), TRAIN_ARGS (more `train` options,
# e.g. "--mirror"), MOCAP_ARGS (BVH import options for `train` and `synth`, e.g. "--mapping my.map";
# every walk must suit them). The model is trained once per OUT_DIR: use a new OUT_DIR when
# TRAIN_ARGS or MOCAP_ARGS change.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=$(realpath "${HDTRACK:-build/release/app/hdtrack}")
data=${HDTRACK_DATA:-../shared/data}
out=${1:-/tmp/hdtrack-track-accuracy}
frames=${FRAMES:-60}
starts=${STARTS:-30 120}
particles=${PARTICLES:-250}
noise=${NOISE:-2}
seeds=${SEEDS:-1}
views=${VIEWS:-side oblique:45}
modes=${MODES:-landmarks silhouettes}
clothes_list=${CLOTHES:-parts symmetric}
levels_list=${LEVELS:-all root}
read -r -a track_args <<< "${TRACK_ARGS:-}"
read -r -a mocap_args <<< "${MOCAP_ARGS:-}"
read -r -a train_args <<< "${TRAIN_ARGS:-}"
[ -x "$bin" ] || { echo "build first: cmake --preset release && cmake --build --preset release" >&2; exit 1; }
d1=$data/mocap/bandai-namco/dataset-1
default_walks=""
for style in normal active feminine masculinity angry old proud tired; do
  default_walks+=" $d1/dataset-1_walk_${style}_001.bvh"
done
default_walks+=" $data/mocap/cmu/07_01.bvh"
walks=${WALKS:-$default_walks}
mkdir -p "$out"

model=$out/model-dataset-2.hdm
if [ ! -f "$model" ]; then
  echo "== training on $data/mocap/bandai-namco/dataset-2"
  "$bin" -q train --mocap "$data/mocap/bandai-namco/dataset-2" --out "$model" "${mocap_args[@]}" "${train_args[@]}"
fi

# eval's text output -> "tracked% absolute pelvis-aligned px percent"
summarise() {
  awk '/^tracked/ {for (i = 1; i <= NF; ++i) if ($i == "=") t = $(i + 1)}
       /^absolute/ {a = $2} /^pelvis-aligned/ {p = $2}
       /^2D error/ {px = $4; for (i = 1; i <= NF; ++i) if ($i == "%") pc = $(i - 1)}
       END {printf "%s %s %s %s %s\n", t, a, p, px, pc}'
}

results=$out/results.txt
: > "$results"
for walk in $walks; do
  [ -f "$walk" ] || { echo "skip: $walk not found" >&2; continue; }
  name=$(basename "$walk" .bvh)
  if [[ " $modes " == *" landmarks "* ]]; then
    dir=$out/$name/landmarks-side
    mkdir -p "$dir"
    "$bin" -q synth --mocap "$walk" --size 160x120 --frames "$frames" --out "$dir/video.mp4" \
      --truth "$dir/truth.csv" --landmarks2d "$dir/lm.csv" --landmarks-parallel side --px-per-mm 0.1 --origin-px 100,400 \
      "${mocap_args[@]}"
    for seed in $seeds; do
      "$bin" -q track --model "$model" --landmarks "$dir/lm.csv" --parallel side --px-per-mm 0.1 --origin-px 100,400 \
        --particles "$particles" --seed "$seed" --out "$dir/track-$seed.csv"
      line=$("$bin" eval --truth "$dir/truth.csv" --estimate "$dir/track-$seed.csv" --parallel side --figure-px 160 |
        summarise)
      echo "$name landmarks-side all $seed $line" | tee -a "$results"
    done
  fi
  if [[ " $modes " == *" silhouettes "* ]]; then
    for clothes in $clothes_list; do
    for view in $views; do
      for start in $starts; do
        dir=$out/$name/$clothes-${view/:/}-$start
        mkdir -p "$dir"
        "$bin" -q synth --mocap "$walk" --view "$view" --size 640x480 --skip-frames "$start" --frames "$frames" \
          --noise "$noise" --clothes "$clothes" --out "$dir/video.mp4" --truth "$dir/truth.csv" --camera-out "$dir/camera.yml" \
          --background-out "$dir/background.png" "${mocap_args[@]}" 2> "$dir/synth.log" ||
          { echo "skip $name from frame $start: $(tail -1 "$dir/synth.log")" >&2; rm -rf "$dir"; continue; }
        for levels in $levels_list; do
          for seed in $seeds; do
            "$bin" -q track --video "$dir/video.mp4" --camera "$dir/camera.yml" --model "$model" \
              --background "$dir/background.png" --particles "$particles" --levels "$levels" --seed "$seed" \
              --out "$dir/track-$levels-$seed.csv" "${track_args[@]}"
            line=$("$bin" eval --truth "$dir/truth.csv" --estimate "$dir/track-$levels-$seed.csv" \
              --camera "$dir/camera.yml" | summarise)
            echo "$name-$start $clothes-${view/:/} $levels $seed $line" | tee -a "$results"
          done
        done
      done
    done
    done
  fi
done

echo
echo "columns: walk, observation, levels, seed, tracked %, MPJPE absolute mm, pelvis-aligned mm, 2D px, % of figure height"
awk '{key = $2 " " $3; n[key]++; t[key] += $5; a[key] += $6; p[key] += $7; px[key] += $8; pc[key] += $9}
     BEGIN {printf "\n%-22s %5s %9s %10s %14s %7s %9s\n", "mean over walks", "runs", "tracked%", "absolute", "pelvis-aligned", "2D px", "% height"}
     END {for (k in n) printf "%-22s %5d %9.1f %10.1f %14.1f %7.2f %9.2f\n", k, n[k], t[k]/n[k], a[k]/n[k], p[k]/n[k], px[k]/n[k], pc[k]/n[k]}' \
  "$results"
