#!/usr/bin/env bash
# Trains the PointNet++ peer on the kitti recipe of tools/train_variant.sh (the stages of
# kitti.pt: the simulated run, then the B and H3 fine-tunes, with their data, samples,
# augmentation and selection; no point head), in the configuration that fits a budget of one
# core (docs/peers.md, "PointNet++ / Training"): P = 8192 sampled points, the paper's SSG
# layout otherwise. A last.pt every 5 minutes (mid-epoch), so that a run that is killed loses
# at most that: run the same command again and it resumes each stage where it stopped and
# skips the stages that are done. Extra arguments go to every stage's `volmap train`
# (e.g. --device cuda where a GPU is at hand). glibc's malloc gets no mmap and keeps what is
# freed: a batch of 16 allocates tensors of hundreds of MB every step, which otherwise come
# fresh from the kernel each time (half the step's CPU time in page faults; the process then
# holds its peak, a few GB).
# Usage: tools/train_pointnet2.sh [OUT [TRAIN_ARGS...]] (from the repo root; OUT defaults to
# runs/pointnet2_kitti; THREADS, PYTHON, REAL as for train_variant.sh), e.g.
#   PYTHON=.venv/bin/python nice tools/train_pointnet2.sh runs/pointnet2_kitti
set -euo pipefail
export MALLOC_MMAP_MAX_=${MALLOC_MMAP_MAX_:-0}
export MALLOC_TRIM_THRESHOLD_=${MALLOC_TRIM_THRESHOLD_:-68719476736}
out=${1:-runs/pointnet2_kitti}
shift $(($# > 0 ? 1 : 0))
exec "$(dirname "$0")/train_variant.sh" "$out" kitti --model pointnet2 \
  --peer-option num_points=8192 --checkpoint-minutes 5 "$@"
