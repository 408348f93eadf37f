#!/usr/bin/env bash
# The scene figures of docs/BENCHMARKS.md (issue 16 item 5): renders one held-out walk in
# each scene `hdtrack synth` can make (an occluder, a lighting step and drift, a second person
# walking through, standing still), tracks it, evaluates it frame by frame and prints per
# scene the statuses, the pelvis-aligned error and the frames to recover.
#
# Usage: bash scripts/scenes_bench.sh MODEL.hdm OUTDIR [HDTRACK] [SCENE...]
#   MODEL: e.g. hdtrack train --mocap ../shared/data/mocap/bandai-namco/dataset-2 --out model.hdm
#   WALK (environment): the walk, default ../shared/data/mocap/bandai-namco/dataset-1/dataset-1_walk_normal_001.bvh
#
# "Fully visible again": the frame after each run of frames where the first person is partly
# hidden (synth logs them), after a lighting step its frame, after a pause the first frame
# walking again. Frames to recover: from that frame to the first whose estimate is `ok` and
# under 80 mm pelvis-aligned MPJPE and stays under 80 mm for the next 4 frames too.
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
)
names=("$@"); [ ${#names[@]} -gt 0 ] || names=(plain pillar table light-step light-drift second-behind second-front pause)
for name in "${names[@]}"; do
  d="$out/$name"; mkdir -p "$d"
  # shellcheck disable=SC2086
  "$hdtrack" synth --mocap "$walk" --view side --size 640x480 --noise 2 --seed 1 ${scene[$name]} \
    --out "$d/video.mp4" --truth "$d/truth.csv" --camera-out "$d/camera.yml" --background-out "$d/background.png" \
    > "$d/synth.log" 2>&1
  "$hdtrack" --quiet track --threads 1 --video "$d/video.mp4" --camera "$d/camera.yml" --background "$d/background.png" \
    --model "$model" --out "$d/track.csv" > "$d/track.log" 2>&1
  "$hdtrack" eval --truth "$d/truth.csv" --estimate "$d/track.csv" --per-frame > "$d/eval.txt"
  python3 - "$name" "$d" "${scene[$name]}" <<'PY'
import re, sys
name, d, extra = sys.argv[1], sys.argv[2], sys.argv[3]
rows = []
for line in open(d + "/eval.txt"):
    f = line.split()
    if len(f) >= 5 and f[0].isdigit() and f[1] in ("ok", "lost", "no_person", "-"):
        rows.append((int(f[0]), f[1], float(f[3]) if f[4] != "-" else float("nan")))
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
if m: events.append(int(m.group(1)) + int(m.group(2)) + 1)
status = {}
for _, s, _ in rows: status[s] = status.get(s, 0) + 1
err = {k: (s, e) for k, s, e in rows}
good = lambda k: k in err and err[k][0] == "ok" and err[k][1] < 80
def recover(e):
    for k in range(e, len(rows)):
        if all(good(j) for j in range(k, min(k + 5, len(rows)))): return k - e
    return None
mean = sum(e for _, _, e in rows if e == e) / max(1, sum(1 for _, _, e in rows if e == e))
rec = [(e, recover(e)) for e in events if e < len(rows)]
worst_hidden = max((err[k][1] for a, b in hidden for k in range(a, b + 1) if k in err), default=float("nan"))
print(f"{name}: {len(rows)} frames; statuses {status}; aligned MPJPE mean {mean:.1f} mm; "
      f"hidden {hidden or 'none'} (worst aligned there {worst_hidden:.0f} mm); "
      f"recovery (event frame: frames to < 80 mm) {rec or 'n/a'}")
PY
done
