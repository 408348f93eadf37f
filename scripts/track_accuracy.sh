#!/usr/bin/env bash
# Tracking accuracy on people the model never saw (docs/BENCHMARKS.md, "Accuracy on people
# the model never saw"), leave one subject out:
#   - for each CMU subject in ../shared/data/mocap/cmu (one walk each, each their own body),
#     a model trained on every other walk of ../shared/data/mocap (the other CMU subjects and
#     Bandai Namco) except the held-out Bandai Namco styles, tested on that subject's walk;
#   - the held-out Bandai Namco styles (HELD_STYLES, both takes of dataset-1, styles dataset-2
#     lacks), tested with the first fold's model, which saw neither them nor that subject.
# Each test walk is drawn by `hdtrack synth` at 640x480 (--noise 2) in each of VIEWS, FRAMES
# frames from frame START, in everyday clothes unless CLOTHES says otherwise, and tracked
# with the stature estimated (no --stature-mm), --levels all and root, each SEED.
#   bash scripts/track_accuracy.sh [OUT_DIR]        (after a release build)
# Environment: FRAMES (60), START (10), PARTICLES (250), NOISE (2), SEEDS ("1"), VIEWS
# ("side oblique:45 oblique:20"), CLOTHES ("everyday"), BODIES ("cones"; "cones varied" for
# both: `synth --body varied` draws a person unlike the tracker's cones, the build logged in
# synth.log), SYNTH_SEED (1: synth's --seed, which draws the outfit, the background and the
# varied build; "walk": 1, 2, 3, ... for the walks in turn, a different person each), LEVELS ("all root"),
# SUBJECTS (CMU files, default all), HELD_STYLES ("angry old proud tired"), TRACK_ARGS,
# TRAIN_ARGS (more `train` options), SYNTH_ARGS (more `synth` options). Models are trained once
# per OUT_DIR and fold: use a new OUT_DIR when TRAIN_ARGS change.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=$(realpath "${HDTRACK:-build/release/app/hdtrack}")
data=$(realpath "${HDTRACK_DATA:-../shared/data}")
out=${1:-/tmp/hdtrack-track-accuracy}
frames=${FRAMES:-60}
start=${START:-10}
particles=${PARTICLES:-250}
noise=${NOISE:-2}
seeds=${SEEDS:-1}
views=${VIEWS:-side oblique:45 oblique:20}
clothes_list=${CLOTHES:-everyday}
bodies_list=${BODIES:-cones}
synth_seed=${SYNTH_SEED:-1}
walk_number=0
levels_list=${LEVELS:-all root}
held_styles=${HELD_STYLES:-angry old proud tired}
read -r -a track_args <<< "${TRACK_ARGS:-}"
read -r -a train_args <<< "${TRAIN_ARGS:-}"
read -r -a synth_args <<< "${SYNTH_ARGS:-}"
[ -x "$bin" ] || { echo "build first: cmake --preset release && cmake --build --preset release" >&2; exit 1; }
[ -d "$data/mocap/cmu" ] || { echo "skip: $data/mocap/cmu not found" >&2; exit 0; }
subjects=${SUBJECTS:-$(ls "$data"/mocap/cmu/*.bvh)}
mkdir -p "$out"

is_held_style() {
  local file=$1 style
  for style in $held_styles; do
    [[ "$(basename "$file")" == dataset-1_walk_${style}_* ]] && return 0
  done
  return 1
}
held_bandai=()
training_pool=()
while IFS= read -r file; do
  if is_held_style "$file"; then held_bandai+=("$file"); else training_pool+=("$file"); fi
done < <(find "$data/mocap" -name '*.bvh' | sort)

# Trains (once) the model that leaves `subject` out; prints its path.
fold_model() {
  local subject=$1 name model files=() file
  name=$(basename "$subject" .bvh)
  model=$out/model-without-$name.hdm
  if [ ! -f "$model" ]; then
    for file in "${training_pool[@]}"; do [ "$file" != "$subject" ] && files+=("$file"); done
    echo "== training without $name and the held-out styles (${#files[@]} walks)" >&2
    "$bin" -q train --mocap "${files[@]}" --out "$model" "${train_args[@]}" > "$out/train-without-$name.log"
  fi
  echo "$model"
}

# eval's text output -> "tracked% absolute pelvis-aligned px percent"
summarise() {
  awk '/^tracked/ {for (i = 1; i <= NF; ++i) if ($i == "=") t = $(i + 1)}
       /^absolute/ {a = $2} /^pelvis-aligned/ {p = $2}
       /^2D error/ {px = $4; for (i = 1; i <= NF; ++i) if ($i == "%") pc = $(i - 1)}
       /^legs swapped/ {for (i = 1; i <= NF; ++i) if ($i == "of") {sw = $(i - 1); fr = $(i + 1)}}
       END {printf "%s %s %s %s %s %s %s\n", t, a, p, px, pc, sw, fr}'
}

# Draws `walk` in each view, clothes and body and tracks it with `model`; rows to results.
test_walk() {
  local walk=$1 model=$2 group=$3 name dir view clothes body levels seed line
  name=$(basename "$walk" .bvh)
  walk_number=$((walk_number + 1))
  local seed_of_walk=$synth_seed
  [ "$synth_seed" = walk ] && seed_of_walk=$walk_number
  for body in $bodies_list; do
  for clothes in $clothes_list; do
  for view in $views; do
    dir=$out/$name/$body-$clothes-${view/:/}
    mkdir -p "$dir"
    "$bin" synth --mocap "$walk" --view "$view" --size 640x480 --skip-frames "$start" --frames "$frames" \
      --noise "$noise" --clothes "$clothes" --body "$body" --seed "$seed_of_walk" \
      --out "$dir/video.mp4" --truth "$dir/truth.csv" \
      --camera-out "$dir/camera.yml" --background-out "$dir/background.png" "${synth_args[@]}" 2> "$dir/synth.log" ||
      { echo "skip $name $view: $(tail -1 "$dir/synth.log")" >&2; rm -rf "$dir"; continue; }
    for levels in $levels_list; do
      for seed in $seeds; do
        "$bin" -q track --video "$dir/video.mp4" --camera "$dir/camera.yml" --model "$model" \
          --background "$dir/background.png" --particles "$particles" --levels "$levels" --seed "$seed" \
          --out "$dir/track-$levels-$seed.csv" "${track_args[@]}" 2> "$dir/track-$levels-$seed.log" ||
          { echo "$name $view: track failed: $(tail -1 "$dir/track-$levels-$seed.log")" >&2; continue; }
        line=$("$bin" eval --truth "$dir/truth.csv" --estimate "$dir/track-$levels-$seed.csv" \
          --camera "$dir/camera.yml" | summarise)
        echo "$group $name $body-$clothes-${view/:/} $levels $seed $line" | tee -a "$results"
      done
    done
  done
  done
  done
}

results=$out/results.txt
: > "$results"
first_model=""
for subject in $subjects; do
  model=$(fold_model "$subject")
  [ -n "$first_model" ] || first_model=$model
  test_walk "$subject" "$model" cmu
done
for walk in "${held_bandai[@]}"; do
  [[ "$walk" == *_001.bvh ]] && test_walk "$walk" "$first_model" bandai
done

echo
echo "columns: group, walk, observation, levels, seed, tracked %, MPJPE absolute mm, pelvis-aligned mm, 2D px, % of figure height, frames with the legs swapped, frames estimated"
report() {
  printf "\n%-34s %5s %9s %10s %14s %9s %8s  %s\n" "$1" runs tracked% absolute pelvis-aligned "% height" swapped% "worst clip"
  awk -v field="$2" '
    {key = $field " " $4; n[key]++; t[key] += $6; a[key] += $7; p[key] += $8; pc[key] += $10; sw[key] += $11; fr[key] += $12
     if ($8 > worst[key]) {worst[key] = $8; which[key] = $2}}
    END {for (k in n) printf "%-34s %5d %9.1f %10.1f %14.1f %9.2f %8.1f  %s %.1f\n", k, n[k], t[k]/n[k], a[k]/n[k], p[k]/n[k], pc[k]/n[k], 100*sw[k]/fr[k], which[k], worst[k]}' "$results" | sort
}
for log in "$out"/*/varied-*/synth.log; do
  [ -f "$log" ] && echo "$(basename "$(dirname "$(dirname "$log")")"): $(grep -o 'body: varied.*' "$log")"
done | sort -u
report "by observation and levels" 3
report "by group and levels" 1
awk '{key = $4; n[key]++; p[key] += $8; a[key] += $7} END {for (k in n) printf "overall levels %-5s %4d runs: pelvis-aligned %.1f mm, absolute %.1f mm\n", k, n[k], p[k]/n[k], a[k]/n[k]}' "$results"
