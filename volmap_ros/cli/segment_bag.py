"""``volmap segment-bag IN OUT``: the segmenter's pipeline over a recorded bag, without DDS.

Example::

    volmap segment-bag bags/drive7 bags/drive7_labelled --weights runs/cocoon.pt

See :mod:`volmap_ros.offline` for what OUT holds and how cycles are formed.
"""

from __future__ import annotations

import argparse
from pathlib import Path
import sys

from volmap_ros.config import apply_overrides, ConfigError, load_preset
from volmap_ros.model import WeightsError
from volmap_ros.offline import segment_bag
from volmap_ros.pipeline import VolMapPipeline
from volmap_ros.progress import print_summary


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument('input', metavar='IN', help='rosbag2 bag folder to segment')
    parser.add_argument('output', metavar='OUT', help='new bag folder: IN + /volmap/labels')
    parser.add_argument('--rig', default='cocoon',
                        help='preset (cocoon, kitti) or params file (default: cocoon)')
    parser.add_argument('--weights', help='checkpoint (default: model.weights, or shipped)')
    parser.add_argument('--threads', type=int, help='torch threads (default: model.threads)')
    parser.add_argument('-p', '--param', action='append', default=[], metavar='NAME:=VALUE',
                        help="override a parameter, as the node's -p (e.g. sync.timeout:=0.1)")
    parser.add_argument('--overwrite', action='store_true', help='replace an existing OUT')


def run(args: argparse.Namespace) -> int:
    assignments = list(args.param)
    if args.weights:
        assignments.append(f'model.weights:={args.weights}')
    if args.threads is not None:
        assignments.append(f'model.threads:={args.threads}')
    try:
        config = apply_overrides(load_preset(args.rig), assignments)
        pipeline = VolMapPipeline.from_config(config)
    except (ConfigError, WeightsError) as error:
        print(f'volmap segment-bag: {error}', file=sys.stderr)
        return 2
    from volmap_ros.bagio import clear_output

    try:
        out = clear_output(args.output, args.overwrite)
    except FileExistsError as error:
        print(f'volmap segment-bag: {error}', file=sys.stderr)
        return 2
    if not Path(args.input).exists():
        print(f'volmap segment-bag: {args.input}: no such bag', file=sys.stderr)
        return 2
    try:
        report = segment_bag(args.input, out, pipeline, progress=True)
    except ConfigError as error:
        print(f'volmap segment-bag: {error}', file=sys.stderr)
        return 2
    if report.skipped_topics:
        print(f'volmap segment-bag: not copied (message types unknown here): '
              f'{report.skipped_topics}', file=sys.stderr)
    print(f'wrote {out}: {report.summary()}')
    print_summary('segment-bag', report.cycles, 'cycles', report.wall_s)
    return 0
