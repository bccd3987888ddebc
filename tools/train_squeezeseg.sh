#!/usr/bin/env bash
# Reproduces the first SqueezeSeg peers (docs/peers.md, "Trained weights"), trained on a budget
# cut from the VolMap weights' recipes to fit a shared 2-core CPU (docs/peers.md says what): the
# cocoon model on simulated drives and the first KITTI model. Neither is shipped any more: the
# shipped squeezeseg_kitti.pt and squeezeseg_cocoon.pt come from the equal recipes,
# `THREADS=2 tools/train_variant.sh runs/sq_equal_kitti kitti --model squeezeseg` and
# `THREADS=1 tools/train_variant.sh runs/sq_equal_cocoon cocoon --model squeezeseg`.
# Usage: tools/train_squeezeseg.sh [cocoon|kitti|both] (from the repo root; default both; the
# two presets may run at the same time, as they did, each with one PyTorch thread).
set -euo pipefail
python=${PYTHON:-python}
real=${REAL:-../shared/data/real}/kitti_tracking/training
which=${1:-both}
# Each preset ran in stages, each from the previous stage's model.pt with a fresh cosine schedule
# (the stages were sized for the machine's load at the time; it fell as other jobs ended).
if [ "$which" = cocoon ] || [ "$which" = both ]; then
  cocoon=(--model squeezeseg --preset cocoon --data sim:1000-1999:1 --val sim:5000-5039:4
          --density 0.2-0.9 --optimizer adam --lr 2e-3 --batch-size 8 --threads 1 --workers 1)
  "$python" -m volmap_ros.cli train "${cocoon[@]}" --epochs 3 --max-minutes 40 \
    --output runs/squeezeseg_cocoon
  "$python" -m volmap_ros.cli train "${cocoon[@]}" --epochs 3 --max-minutes 30 \
    --init runs/squeezeseg_cocoon/model.pt --output runs/squeezeseg_cocoon2
  "$python" -m volmap_ros.cli train "${cocoon[@]}" --epochs 5 --max-minutes 25 \
    --init runs/squeezeseg_cocoon2/model.pt --output runs/squeezeseg_cocoon3
  "$python" -m volmap_ros.cli train "${cocoon[@]}" --epochs 4 --max-minutes 18 \
    --init runs/squeezeseg_cocoon3/model.pt --output runs/squeezeseg_cocoon4
fi
if [ "$which" = kitti ] || [ "$which" = both ]; then
  kitti=(--model squeezeseg --preset kitti
         --data "kitti-tracking:$real::0-95,129-153" --data sim:1000-1149:1 --density 0.2-0.9
         --no-ego-body --val "kitti-tracking:$real::100-124" --select present
         --optimizer adam --lr 2e-3 --batch-size 8
         --rotate-deg 10 --mirror-p 0.5 --scale-jitter 0.05 --intensity-jitter 0.2
         --intensity-noise 0.05 --intensity-log-jitter 0.7 --point-dropout 0.3 --ring-dropout 0.2
         --threads 1 --workers 1)
  "$python" -m volmap_ros.cli train "${kitti[@]}" --epochs 2 --max-minutes 45 \
    --output runs/squeezeseg_kitti
  "$python" -m volmap_ros.cli train "${kitti[@]}" --epochs 3 --max-minutes 35 \
    --init runs/squeezeseg_kitti/model.pt --output runs/squeezeseg_kitti2
  "$python" -m volmap_ros.cli train "${kitti[@]}" --epochs 8 --max-minutes 30 \
    --init runs/squeezeseg_kitti2/model.pt --output runs/squeezeseg_kitti3
  "$python" -m volmap_ros.cli train "${kitti[@]}" --epochs 8 --max-minutes 18 \
    --init runs/squeezeseg_kitti3/model.pt --output runs/squeezeseg_kitti4
fi
