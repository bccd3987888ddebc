#!/usr/bin/env bash
# Reproduces runs/kitti_real/model.pt (candidate B of docs/training.md, "Fine-tuning on the real
# KITTI tracking drive"): the shipped sim-trained kitti.pt fine-tuned on sweeps 0-95 and 129-153
# of KITTI tracking drive 0000 plus 300 simulated frames, the epoch chosen on sweeps 100-124.
# About 9 min on 2 idle cores (1 PyTorch thread, 1 simulation process). Run from the repo root.
set -euo pipefail
python=${PYTHON:-python}
real=${REAL:-../shared/data/real}/kitti_tracking
out=${1:-runs/kitti_real}
"$python" -m volmap_ros.cli train --preset kitti \
  --data "kitti-tracking:$real::0-95,129-153" --data sim:1000-1149:2 --density 0.2-0.9 \
  --no-ego-body --val "kitti-tracking:$real::100-124" --select present \
  --init volmap_ros/weights/kitti_sim.pt --optimizer adam --lr 5e-4 --epochs 16 --batch-size 8 \
  --rotate-deg 10 --mirror-p 0.5 --scale-jitter 0.05 --intensity-jitter 0.2 \
  --intensity-noise 0.05 --intensity-log-jitter 0.7 --point-dropout 0.3 --ring-dropout 0.2 \
  --threads 1 --workers 1 --quiet --output "$out"
# The tables: the model (with the preset's ground filter), without it, and the geometric floor.
for model in "$out/model.pt" geometric; do
  name=$(basename "$(dirname "$model")"); [ "$model" = geometric ] && name=geometric
  PYTHON=$python bash tools/eval_kitti_real.sh "$model" "runs/eval/$name"
done
PYTHON=$python bash tools/eval_kitti_real.sh "$out/model.pt" "runs/eval/$(basename "$out")_raw" \
  --ground-filter 0
"$python" tools/iou_table.py runs/eval/geometric "runs/eval/$(basename "$out")" \
  "runs/eval/$(basename "$out")_raw"
