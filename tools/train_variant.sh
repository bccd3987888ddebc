#!/usr/bin/env bash
# Trains a VolMapNet variant (docs/performance.md, "Cheaper networks") with the shipped recipes:
# cocoon.pt's command, or kitti_sim.pt's simulated run followed by the B and H3 fine-tunes of
# tools/train_kitti_real.sh, each stage from the previous one's model.pt (every flag as shipped
# but --threads, THREADS or 1, so that two presets can train side by side). Run again, it
# resumes a stage that stopped from its last.pt and skips the stages that are done. With
# `--model KIND` among NET_ARGS it trains a peer (docs/peers.md) on the same recipe: the same
# stages, data, samples, augmentation and selection, without the point head (VolMap's own).
# Usage: tools/train_variant.sh OUT cocoon|kitti NET_ARGS... (from the repo root), e.g.
#   tools/train_variant.sh runs/w8 kitti --widths 8,16,32,64
#   tools/train_variant.sh runs/w8l1rf cocoon --widths 8,16,32,64 \
#       --net-option 'level_convs=[1,2,2,2]' --net-option reduce_first=true
#   THREADS=2 tools/train_variant.sh runs/squeezeseg_equal kitti --model squeezeseg
# SIM_EPOCHS (kitti only; default 10, kitti_sim.pt's) shortens the simulated stage for a slow
# peer: it runs SIM_EPOCHS of a cosine schedule of 1.5 x SIM_EPOCHS epochs, as shipped 10 of 15.
# DISTILL=1 adds knowledge distillation (volmap train --distill) from the shipped weights of
# each stage: cocoon.pt; kitti_sim.pt for the simulated stage, kitti.pt for the fine-tunes.
set -euo pipefail
out=$1; preset=$2; shift 2; net=("$@")
py=${PYTHON:-python}
threads=${THREADS:-1}
sim_epochs=${SIM_EPOCHS:-10}
point_head=(--point-head joint)
weights=volmap_ros/weights
# teacher FILE: the --distill arguments of a stage under DISTILL=1 (none otherwise)
teacher() { [ "${DISTILL:-0}" = 1 ] && echo "--distill $weights/$1" || true; }
case " ${net[*]} " in *' --model '*) point_head=() ;; esac
real=${REAL:-../shared/data/real}
tracking=$real/kitti_tracking; more=$real/kitti_object_more/training
augment=(--rotate-deg 10 --mirror-p 0.5 --scale-jitter 0.05 --intensity-jitter 0.2
         --intensity-noise 0.05 --intensity-log-jitter 0.7 --point-dropout 0.3 --ring-dropout 0.2)

# stage DIR EPOCHS_TO_RUN TRAIN_ARGS...: one stage, resumed from DIR/last.pt where it stopped
# (EPOCHS_TO_RUN counts the epochs of every session, as --stop-after counts this session's).
stage() {
  local dir=$1 run=$2; shift 2
  [ -f "$dir/DONE" ] && return 0
  local from=() done_epochs=0
  if [ -f "$dir/last.pt" ]; then
    done_epochs=$("$py" -c "import sys, torch; c = torch.load(sys.argv[1], map_location='cpu',
weights_only=False); print(len(c['extra'].get('history', [])))" "$dir/last.pt")
    from=(--resume "$dir/last.pt")
  fi
  if [ "$done_epochs" -lt "$run" ]; then
    "$py" -m volmap_ros.cli train "$@" "${net[@]}" --stop-after $((run - done_epochs)) \
      --threads "$threads" --workers 1 --quiet --output "$dir" "${from[@]}"
  fi
  touch "$dir/DONE"
}

if [ "$preset" = cocoon ]; then
  stage "$out/cocoon" 8 --preset cocoon --data sim:1000-1999:4 --val sim:5000-5039:4 \
    --density 0.2-0.9 --optimizer adam --lr 2e-3 --epochs 10 $(teacher cocoon.pt)
  exit 0
fi
stage "$out/sim" "$sim_epochs" --preset kitti --data sim:1000-1599:2 --val sim:5000-5029:2 \
  --density 0.2-0.9 --no-ego-body --intensity-log-jitter 1.1 --optimizer adam --lr 2e-3 \
  --epochs $((sim_epochs * 3 / 2)) $(teacher kitti_sim.pt)
stage "$out/B" 16 --preset kitti --data "kitti-tracking:$tracking::0-95,129-153" \
  --data sim:1000-1149:2 --density 0.2-0.9 --no-ego-body \
  --val "kitti-tracking:$tracking::100-124" --select present --init "$out/sim/model.pt" \
  --optimizer adam --lr 5e-4 --epochs 16 --batch-size 8 "${augment[@]}" $(teacher kitti.pt)
stage "$out/H3" 10 --preset kitti --data "kitti-tracking:$tracking::0-95,129-153" \
  --data "kitti:$more:10,13,14,16,17,18,20,21,23,24,26,27,28,29,142,4747" \
  --data sim:1000-1149:2 --density 0.2-0.9 --no-ego-body \
  --val "kitti-tracking:$tracking::100-124" --val "kitti:$more:9,11,12,15,19,22,25,217" \
  --select present --init "$out/B/model.pt" "${point_head[@]}" --loss ce+lovasz \
  --optimizer adam --lr 2e-4 --epochs 10 --batch-size 8 "${augment[@]}" --loader-workers 1 \
  $(teacher kitti.pt)
