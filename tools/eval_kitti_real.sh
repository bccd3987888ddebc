#!/usr/bin/env bash
# Evaluate one kitti-preset model (a checkpoint, or "geometric" for the no-learning floor) on the
# real sources: the kitti-tracking validation block (sweeps 100-124 of drive 0000, used to choose
# the model: not blind) and the three unseen drives (KITTI object 000000-000002, SemanticKITTI
# 00/000000, SqueezeSeg 2011_09_26_0001 frames 10 and 40).
# Usage: tools/eval_kitti_real.sh WEIGHTS|geometric OUTDIR [EVALUATE OPTIONS] (from the repo root).
set -euo pipefail
weights=$1
out=$2
real=${REAL:-../shared/data/real}
python=${PYTHON:-python}
mkdir -p "$out"
if [ "$weights" = geometric ]; then model=(--model geometric); else model=(--weights "$weights"); fi
model+=("${@:3}")  # further evaluate options, e.g. --ground-filter 0
declare -A sources=(
  [tracking_val]=kitti-tracking:$real/kitti_tracking::100-124
  [kitti_object]=kitti:$real/kitti_object/training
  [semantickitti]=semantickitti:$real/semantickitti/sequences/00
  [squeezeseg]=squeezeseg:$real/squeezeseg
)
for name in tracking_val kitti_object semantickitti squeezeseg; do
  "$python" -m volmap_ros.cli evaluate --preset kitti "${model[@]}" --data "${sources[$name]}" \
    --threads 1 --workers 1 --json "$out/$name.json" > "$out/$name.txt" 2> /dev/null
done
