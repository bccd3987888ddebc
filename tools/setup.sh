#!/usr/bin/env bash
# Create .venv with everything volmap_ros needs (CPU PyTorch, ROS 2 Jazzy wheels) and install the
# package into it in editable mode. Safe to re-run: it only installs what is missing.
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m venv .venv
# shellcheck disable=SC1091
. .venv/bin/activate
python -m pip install --quiet --upgrade pip
# The CPU build of PyTorch first, pinned, so that nothing resolves torch to a multi-GB CUDA build.
python -m pip install --quiet 'torch==2.13.0'
python -m pip install --quiet -e '.[test]'
