#!/usr/bin/env bash
# The scene figures of docs/BENCHMARKS.md (issue 16 item 5): renders one held-out walk in
# each scene `hdtrack synth` can make (an occluder, a lighting step and drift, a second person
# walking through, standing still, out of view and back), tracks it, evaluates it frame by frame and prints per
# scene the statuses, the pelvis-aligned error and the frames to recover.
#
# Usage: bash scripts/scenes_bench.sh MODEL.hdm OUTDIR [HDTRACK] [SCENE...]
#   MODEL: e.g. hdtrack train --mocap ../shared/data/mocap/bandai-namco/dataset-2 --out model.hdm
#   VIEW (environment): the camera, default oblique:45 (from the side the legs swap; BENCHMARKS)
#   WALK (environment): the walk, default ../shared/data/mocap/bandai-namco/dataset-1/dataset-1_walk_normal_001.bvh
#
# "Fully visible again": the frame after each run of frames where the first person is partly
# hidden (synth logs them), after a lighting step its frame, after a pause the first frame
# walking again, after --away the first frame back in view. Frames to recover, from that frame to the first of 5 frames in a row whose
# estimates are `ok` and (a) under 80 mm pelvis-aligned MPJPE (issue 16's goal), (b) back to
# the plain scene's error on the same frame of the walk (at most 10 % or 10 mm above it; the
# plain run's own error swings from 30 to 240 mm over each stride, so (a) also waits for the
# stride's good phase). The plain scene runs first.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
model="$1"; out="$2"; hdtrack="${3:-$here/../build/release/app/hdtrack}"; shift $(( $# >= 3 ? 3 : $# ))
walk="${WALK:-$here/../../shared/data/mocap/bandai-namco/dataset-1/dataset-1_walk_normal_001.bvh}"
second="${SECOND:-$here/../../shared/data/mocap/bandai-namco/dataset-1/dataset-1_walk_happy_001.bvh}"
mkdir -p "$out"
declare -A scene=(
  [plain]=""
  [pillar]="--occluder pillar"
  [table]="--occluder table"
  [light-step]="--light-step 90,0.7"
  [light-drift]="--light-drift 0.6"
  [second-behind]="--second-person $second --second-depth 1500"
  [second-front]="--second-person $second --second-depth -1200"
  [pause]="--pause 90,90"
  [away]="--away 90,45"
)
names=("$@"); [ ${#names[@]} -gt 0 ] || names=(plain pillar table light-step light-drift second-behind second-front pause away)
for name in "${names[@]}"; do
  d="$out/$name"; mkdir -p "$d"
  # shellcheck disable=SC2086
  "$hdtrack" synth --mocap "$walk" --view "${VIEW:-oblique:45}" --size 640x480 --noise 2 --seed 1 ${scene[$name]} \
    --out "$d/video.mp4" --truth "$d/truth.csv" --camera-out "$d/camera.yml" --background-out "$d/background.png" \
    --masks "$d/masks" > "$d/synth.log" 2>&1
  "$hdtrack" --quiet segment --video "$d/video.mp4" --background "$d/background.png" --out "$d/seg" \
    --truth-masks "$d/masks" > "$d/segment.txt" 2>&1
  "$hdtrack" --quiet track --threads 1 --video "$d/video.mp4" --camera "$d/camera.yml" --background "$d/background.png" \
    --model "$model" --out "$d/track.csv" > "$d/track.log" 2>&1
  "$hdtrack" eval --truth "$d/truth.csv" --estimate "$d/track.csv" --per-frame > "$d/eval.txt"
  python3 - "$name" "$d" "${scene[$name]}" "$out/plain/eval.txt" <<'PY'
import os, re, sys
name, d, extra, plain_path = sys.argv[1:5]
def read(path):
    rows = []
    for line in open(path):
        f = line.split()
        if len(f) >= 5 and f[0].isdigit() and f[1] in ("ok", "lost", "no_person", "-"):
            rows.append((int(f[0]), f[1], float(f[3]) if f[4] != "-" else float("nan")))
    return rows
rows = read(d + "/eval.txt")
plain = [e for _, _, e in read(plain_path)] if os.path.exists(plain_path) else []
log = open(d + "/synth.log").read()
events, hidden = [], []
m = re.search(r"partly hidden in frames (.*)", log)
if m and m.group(1).strip() != "none":
    for part in m.group(1).split(","):
        a, _, b = part.strip().partition("-")
        hidden.append((int(a), int(b or a)))
        events.append(int(b or a) + 1)
m = re.search(r"--light-step (\d+)", extra)
if m: events.append(int(m.group(1)))
m = re.search(r"--pause (\d+),(\d+)", extra)
at, held = (int(m.group(1)), int(m.group(2))) if m else (0, 0)
if m: events.append(at + held + 1)
m = re.search(r"--away (\d+),(\d+)", extra)
if m: events.append(int(m.group(1)) + int(m.group(2)))  # the first frame back in view
def plain_error(k):  # the plain walk's frame showing the same pose
    j = k if k <= at else (at if k <= at + held else k - held)
    return plain[j] if j < len(plain) else float("nan")
status = {}
for _, s, _ in rows: status[s] = status.get(s, 0) + 1
err = {k: (s, e) for k, s, e in rows}
goal = lambda k: k in err and err[k][0] == "ok" and err[k][1] < 80
back = lambda k: k in err and err[k][0] == "ok" and err[k][1] <= max(1.1 * plain_error(k), plain_error(k) + 10)
def recover(e, good):
    for k in range(e, len(rows)):
        if all(good(j) for j in range(k, min(k + 5, len(rows)))): return k - e
    return None
mean = sum(e for _, _, e in rows if e == e) / max(1, sum(1 for _, _, e in rows if e == e))
rec = [(e, recover(e, goal), recover(e, back) if plain else None) for e in events if e < len(rows)]
worst_hidden = max((err[k][1] for a, b in hidden for k in range(a, b + 1) if k in err), default=float("nan"))
seg = [l.split() for l in open(d + "/segment.txt") if "(cleaned)" in l]
seg = next((f"segmentation {l[0]} precision {l[2]} recall {l[3]} F {l[4]}; " for l in seg), "")
print(f"{name}: {len(rows)} frames; {seg} statuses {status}; aligned MPJPE mean {mean:.1f} mm; "
      f"hidden {hidden or 'none'} (worst aligned there {worst_hidden:.0f} mm); "
      f"recovery (event frame, frames to < 80 mm, frames to the plain run's error) {rec or 'n/a'}")
PY
done
