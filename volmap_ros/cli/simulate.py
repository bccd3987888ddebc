"""``volmap simulate``: simulate a drive of a rig and record it as a rosbag2 MCAP bag.

Example::

    volmap simulate --rig config/cocoon.yaml --frames 1000 --seed 7 --out bags/drive7

The bag holds one PointCloud2 topic per sensor, per-point ground truth aligned with every cloud,
the 3D boxes, ``/tf_static`` and ``/tf`` (see :mod:`volmap_ros.bagio` for the layout).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from volmap_ros.cli.common import check_arguments, check_output_rule, file_inputs
from volmap_ros.config import load_preset


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument('--rig', default='cocoon',
                        help='preset name (cocoon, kitti) or rig YAML path (default: cocoon)')
    parser.add_argument('--frames', type=int, default=100, help='frames at 10 Hz (default 100)')
    parser.add_argument('--seed', type=int, default=0, help='scene seed (default 0)')
    parser.add_argument('--out', required=True, help='bag folder to create')
    parser.add_argument('--density', type=float, default=0.5,
                        help='traffic density, 0 (empty road) to 1 (dense urban); default 0.5')
    parser.add_argument('--ego-speed', type=float, default=0.0,
                        help='ego desired speed in m/s (default: drawn from the seed)')
    parser.add_argument('--flat', action='store_true', help='flat ground, no curbs')
    parser.add_argument('--no-clutter', action='store_true',
                        help='no buildings, vegetation, poles, fences')
    parser.add_argument('--no-ground-truth', action='store_true',
                        help='record the sensor clouds and TF only')
    parser.add_argument('--compress', action='store_true', help='zstd-compress the MCAP chunks')
    parser.add_argument('--overwrite', action='store_true', help='replace an existing --out')
    parser.add_argument('--stats', action='store_true',
                        help='print statistics of the drive (points per class, ranges, ...)')


def run(args: argparse.Namespace) -> int:
    from volmap_ros.bagio import check_output
    from volmap_ros.progress import print_summary, progress_bar
    from volmap_ros.sim.bag import SimBagWriter
    from volmap_ros.sim.scene import SceneConfig
    from volmap_ros.sim.sequence import Simulator
    from volmap_ros.sim.stats import SequenceStats

    check_arguments(args, {'frames': 'count', 'seed': 'natural'})
    check_output_rule({'--out': args.out}, file_inputs(rig=args.rig))
    config = load_preset(args.rig)
    scene = SceneConfig(density=args.density, ego_speed=args.ego_speed, terrain=not args.flat,
                        clutter=not args.no_clutter)
    simulator = Simulator(config, scene, args.seed)
    out = check_output(args.out, args.overwrite)
    start = time.perf_counter()
    sim_seconds = 0.0
    counts = np.zeros(len(config.class_names), np.int64)
    stats = SequenceStats(config, simulator.ground) if args.stats else None
    with SimBagWriter(out, config, compress=args.compress,
                      ground_truth=not args.no_ground_truth, overwrite=args.overwrite) as writer:
        frames = simulator.frames(args.frames)
        with progress_bar(total=args.frames, unit='frame', desc='simulate') as progress:
            while True:
                tick = time.perf_counter()
                frame = next(frames, None)
                sim_seconds += time.perf_counter() - tick
                if frame is None:
                    break
                writer.write_frame(frame)
                if stats is not None:
                    stats.add(frame)
                for scan in frame.clouds:
                    counts += np.bincount(scan.labels, minlength=counts.size)[:counts.size]
                progress.update(1)
                progress.set_postfix(points=frame.num_points, refresh=False)
    elapsed = time.perf_counter() - start
    size = sum(f.stat().st_size for f in out.iterdir())
    per_class = ', '.join(f'{name} {c / writer.frames:.0f}'
                          for name, c in zip(config.class_names, counts))
    print(f'wrote {out}: {writer.frames} frames, {len(config.sensors)} sensors, '
          f'{writer.points / writer.frames:.0f} points/frame ({per_class}), '
          f'{size / 1e6:.1f} MB')
    print(f'{elapsed:.1f} s ({1000 * elapsed / writer.frames:.1f} ms/frame, of which simulation '
          f'{1000 * sim_seconds / writer.frames:.1f} ms)')
    if stats is not None:
        print(stats.format())
    print_summary('simulate', writer.frames, 'frames', elapsed)
    return 0
