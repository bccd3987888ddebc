#!/usr/bin/env bash
# Evaluate one kitti-preset model (a checkpoint, or "geometric" for the no-learning floor) on the
# real sources of the cross-drive split (docs/training.md): the two blocks that choose (not
# blind: sweeps 100-124 of tracking drive 0000, and kitti_object_more ids 9, 11, 12, 15, 19, 22,
# 25, 217 of other drives), both pooled as the training's selection sees them ("choose"), and
# the drives nothing here trains or chooses on (KITTI object 000000-000002, SemanticKITTI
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
choose_more=kitti:$real/kitti_object_more/training:9,11,12,15,19,22,25,217
declare -A sources=(
  [choose]="kitti-tracking:$real/kitti_tracking::100-124 --data $choose_more"
  [tracking_val]=kitti-tracking:$real/kitti_tracking::100-124
  [more_val]=$choose_more
  [kitti_object]=kitti:$real/kitti_object/training
  [semantickitti]=semantickitti:$real/semantickitti/sequences/00
  [squeezeseg]=squeezeseg:$real/squeezeseg
)
for name in choose tracking_val more_val kitti_object semantickitti squeezeseg; do
  "$python" -m volmap_ros.cli evaluate --preset kitti "${model[@]}" --data ${sources[$name]} \
    --threads 1 --workers 1 --json "$out/$name.json" > "$out/$name.txt" 2> /dev/null
done
