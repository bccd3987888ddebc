"""``volmap demo``: simulate a short cocoon drive, segment it as the node does, score it.

On a fresh machine with only the package's shipped weights::

    volmap demo                 # 50 frames of a held-out seed into ./volmap_demo/

1. simulates the five-LiDAR cocoon driving through a scene of seed ``--seed`` (9900 by
   default: a held-out seed, never trained on) and records it as a rosbag2 MCAP bag
   (``drive/``) with per-point ground truth;
2. runs the bag through the segmenter's offline pipeline (:func:`volmap_ros.offline.
   segment_bag`: the node's admission, grouping and pipeline), which writes ``drive_labelled/``
   with ``/volmap/labels``;
3. compares every labelled point with its ground truth and prints the per-class IoU, the
   confusion matrix and the median latency per pipeline stage; writes ``bev.png`` (prediction
   beside ground truth for one frame) and ``demo.json``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import shutil
import time
from typing import Any

import numpy as np

from volmap_ros.cli.common import check_arguments, check_output_rule, file_inputs
from volmap_ros.errors import VolmapError

DEFAULT_SEED = 9900
DEFAULT_OUT = 'volmap_demo'
DEMO_OUTPUTS = ('drive', 'drive_labelled', 'bev.png', 'demo.json')
"""What the demo writes (and replaces) in ``--out``; nothing else there is touched."""


class DemoError(VolmapError, RuntimeError):
    """The demo cannot go on (an output in the way, a cycle whose points do not match)."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument('--out', default=DEFAULT_OUT,
                        help=f'output folder (default ./{DEFAULT_OUT}); its drive/, '
                             'drive_labelled/, bev.png and demo.json are replaced')
    parser.add_argument('--frames', type=int, default=50, help='frames at 10 Hz (default 50)')
    parser.add_argument('--seed', type=int, default=DEFAULT_SEED,
                        help=f'scene seed (default {DEFAULT_SEED}, held out from training)')
    parser.add_argument('--density', type=float, default=0.5,
                        help='traffic density 0..1 (default 0.5)')
    parser.add_argument('--rig', default='cocoon',
                        help='preset (cocoon, kitti) or rig YAML to simulate (default cocoon)')
    parser.add_argument('--weights', default='',
                        help="checkpoint (default: model.weights, else the rig's shipped ones)")
    parser.add_argument('--threads', type=int, default=0, help='threads (0 = all cores)')
    parser.add_argument('--backend', default='',
                        help="inference backend (default: the preset's, auto)")
    parser.add_argument('--bev-frame', type=int, default=-1,
                        help='frame drawn in bev.png (default: the middle one)')


def _clear(out: Path) -> None:
    """Remove the demo's own outputs in ``out`` (never anything else)."""
    for name in DEMO_OUTPUTS[:2]:
        path = out / name
        if path.is_dir():
            if not (path / 'metadata.yaml').exists() and any(path.iterdir()):
                raise DemoError(f'{path} is in the way and is not a bag; remove it or pick '
                                'another --out')
            shutil.rmtree(path)
    for name in DEMO_OUTPUTS[2:]:
        (out / name).unlink(missing_ok=True)


def run(args: argparse.Namespace) -> int:
    from volmap_ros.config import load_preset
    from volmap_ros.inference import set_threads
    from volmap_ros.learning.evaluation import Evaluation
    from volmap_ros.metrics import ConfusionMatrix
    from volmap_ros.model import load_weights
    from volmap_ros.offline import Cycle, segment_bag
    from volmap_ros.pipeline import VolMapPipeline
    from volmap_ros.progress import print_summary, progress_bar
    from volmap_ros.sim import SceneConfig, Simulator
    from volmap_ros.sim.bag import write_sim_bag
    from volmap_ros.viz import bev_title, save_bev
    from volmap_ros.volume import UNLABELLED

    check_arguments(args, {'frames': 'count', 'seed': 'natural'})
    out = Path(args.out)
    check_output_rule({'--out': [str(out / name) for name in DEMO_OUTPUTS]},
                      file_inputs(rig=args.rig, weights=args.weights))
    config = load_preset(args.rig)
    out.mkdir(parents=True, exist_ok=True)
    _clear(out)
    model, _checkpoint, weights = load_weights(config, args.weights)
    threads = set_threads(args.threads)
    pipeline = VolMapPipeline.from_model(config, model, args.backend or None)

    # 1. Simulate and record.
    start = time.perf_counter()
    simulator = Simulator(config, SceneConfig(density=args.density), seed=args.seed)
    frames = list(progress_bar(simulator.frames(args.frames), total=args.frames,
                               unit='frame', desc='simulate'))
    drive = out / 'drive'
    write_sim_bag(drive, config, frames)
    simulate_s = time.perf_counter() - start
    truth_of = {(scan.sensor, scan.stamp_ns): scan.labels[
        np.isfinite(scan.points['x']) & np.isfinite(scan.points['y'])
        & np.isfinite(scan.points['z'])]
        for frame in frames for scan in frame.clouds}

    # 2. Segment as the node does; 3. score every cycle on its raw points.
    evaluation = Evaluation(ConfusionMatrix(len(config.class_names)), config.sensor_names)
    cycles: list[dict[str, Any]] = []
    bev_index = args.bev_frame if args.bev_frame >= 0 else args.frames // 2

    def score(cycle: Cycle) -> None:
        parts = []
        for name in config.sensor_names:
            if name in cycle.group.clouds:
                labels = truth_of.get((name, cycle.group.stamps_ns[name]))
                if labels is None or len(labels) != len(cycle.group.clouds[name].points):
                    raise DemoError(f'cycle at {cycle.stamp_ns}: no ground truth matching the '
                                    f'{name} cloud')
                parts.append(labels)
        truth = np.concatenate(parts) if parts else np.zeros(0, np.uint8)
        result = cycle.result
        truth = np.where(result.cell_index >= 0, truth, UNLABELLED).astype(np.uint8)
        evaluation.add(truth, result)
        if len(cycles) == bev_index:
            save_bev(out / 'bev.png', result.points.xyz, result.labels, truth, config.grid,
                     config.class_names, title=bev_title(str(drive), str(bev_index), str(weights)))
        cycles.append({'stamp_ns': cycle.stamp_ns, 'points': len(result.points)})

    # Build the inference engine before timing (the first call compiles it), unscored.
    pipeline.segment_arrays({scan.sensor: scan.points for scan in frames[0].clouds})
    start = time.perf_counter()
    labelled = out / 'drive_labelled'
    report = segment_bag(drive, labelled, pipeline, on_cycle=score, progress=True)
    segment_s = time.perf_counter() - start

    names = config.class_names
    print(f'volmap demo: seed {args.seed}, {len(frames)} frames simulated in {simulate_s:.1f} s; '
          f'{report.cycles} cycles segmented in {segment_s:.1f} s ({threads} threads, '
          f'{pipeline.engine.name} engine); weights {weights}')
    print(evaluation.confusion.table(names))
    median = evaluation.median_latency_ms()
    stages = ', '.join(f'{k} {v:.1f}' for k, v in median.items() if k != 'total')
    print(f'latency per cycle, median ms: {stages}; total {median.get("total", 0.0):.1f} '
          f'(p95 {np.percentile(evaluation.timings_ms.get("total", [0.0]), 95):.1f})')
    document = evaluation.to_dict(names)
    document.update(seed=args.seed, density=args.density, weights=str(weights),
                    engine=pipeline.engine.name, threads=threads, cycles=report.cycles,
                    bag=str(drive), labelled_bag=str(labelled), bev=str(out / 'bev.png'))
    (out / 'demo.json').write_text(json.dumps(document, indent=2) + '\n')
    print(f'left behind: {drive}/ (simulated drive with ground truth), {labelled}/ (with '
          f'/volmap/labels), {out / "bev.png"}, {out / "demo.json"}')
    print_summary('demo', len(frames), 'frames', simulate_s + segment_s,
                  f'simulated in {simulate_s:.1f} s, segmented in {segment_s:.1f} s')
    return 0
