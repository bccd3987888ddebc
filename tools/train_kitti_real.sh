#!/usr/bin/env bash
# Reproduces the shipped volmap_ros/weights/kitti.pt (candidate H3 of docs/training.md,
# "Candidates on the cross-drive split"): first candidate B (the shipped sim-trained
# kitti_sim.pt fine-tuned on sweeps 0-95 and 129-153 of KITTI tracking drive 0000 plus 300
# simulated frames, the epoch chosen on sweeps 100-124), then B fine-tuned jointly with a new
# point head and cross-entropy + Lovasz on the cells, on the training split of the cross-drive
# split (the same sweeps plus 16 kitti_object_more frames of other drives), the epoch chosen on
# the pooled choosing frames (sweeps 100-124 and 8 kitti_object_more frames). About 10 + 10 min
# on 2 idle cores. Run from the repo root.
set -euo pipefail
python=${PYTHON:-python}
shared=${REAL:-../shared/data/real}
real=$shared/kitti_tracking
more=$shared/kitti_object_more/training
out=${1:-runs/kitti_real}
augment=(--rotate-deg 10 --mirror-p 0.5 --scale-jitter 0.05 --intensity-jitter 0.2
         --intensity-noise 0.05 --intensity-log-jitter 0.7 --point-dropout 0.3 --ring-dropout 0.2)
"$python" -m volmap_ros.cli train --preset kitti \
  --data "kitti-tracking:$real::0-95,129-153" --data sim:1000-1149:2 --density 0.2-0.9 \
  --no-ego-body --val "kitti-tracking:$real::100-124" --select present \
  --init volmap_ros/weights/kitti_sim.pt --optimizer adam --lr 5e-4 --epochs 16 --batch-size 8 \
  "${augment[@]}" --threads 1 --workers 1 --quiet --output "$out/B"
"$python" -m volmap_ros.cli train --preset kitti \
  --data "kitti-tracking:$real::0-95,129-153" \
  --data "kitti:$more:10,13,14,16,17,18,20,21,23,24,26,27,28,29,142,4747" \
  --data sim:1000-1149:2 --density 0.2-0.9 --no-ego-body \
  --val "kitti-tracking:$real::100-124" --val "kitti:$more:9,11,12,15,19,22,25,217" \
  --select present --init "$out/B/model.pt" --point-head joint --loss ce+lovasz \
  --optimizer adam --lr 2e-4 --epochs 10 --batch-size 8 "${augment[@]}" --threads 2 \
  --workers 1 --loader-workers 1 --quiet --output "$out/H3"
# The tables: the model as shipped (the preset's ground filter), without the filter, the floor.
for model in "$out/H3/model.pt" geometric; do
  name=H3; [ "$model" = geometric ] && name=geometric
  PYTHON=$python bash tools/eval_kitti_real.sh "$model" "runs/eval/$name"
done
PYTHON=$python bash tools/eval_kitti_real.sh "$out/H3/model.pt" runs/eval/H3_raw --ground-filter 0
"$python" tools/iou_table.py runs/eval/geometric runs/eval/H3 runs/eval/H3_raw
