"""``volmap segment-bag IN OUT``: the segmenter's pipeline over a recorded bag, without DDS.

Example::

    volmap segment-bag bags/drive7 bags/drive7_labelled --weights runs/cocoon.pt

See :mod:`volmap_ros.offline` for what OUT holds and how cycles are formed.
"""

from __future__ import annotations

import argparse
import sys

from volmap_ros.config import apply_overrides, load_preset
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
    parser.add_argument('--overwrite', action='store_true',
                        help='replace an existing OUT (only once the new bag is complete)')
    parser.add_argument('--salvage', action='store_true',
                        help='segment what can be read of a damaged IN (truncated, failed CRC) '
                             'and say what was lost, instead of failing')


def run(args: argparse.Namespace) -> int:
    """Errors (:class:`volmap_ros.errors.VolmapError`) are printed by ``volmap`` as one line."""
    assignments = list(args.param)
    if args.weights:
        assignments.append(f'model.weights:={args.weights}')
    if args.threads is not None:
        assignments.append(f'model.threads:={args.threads}')
    from volmap_ros.bagio import bag_files, check_output

    bag_files(args.input)  # BagFormatError for a missing IN, before anything else
    check_output(args.output, args.overwrite, inputs=[args.input])
    config = apply_overrides(load_preset(args.rig), assignments)
    pipeline = VolMapPipeline.from_config(config)
    report = segment_bag(args.input, args.output, pipeline, progress=True,
                         overwrite=args.overwrite, salvage=args.salvage)
    if report.skipped_topics:
        print(f'volmap segment-bag: not copied (message types unknown here): '
              f'{report.skipped_topics}', file=sys.stderr)
    print(f'wrote {args.output}: {report.summary()}')
    print_summary('segment-bag', report.cycles, 'cycles', report.wall_s)
    if report.damage:
        print(f'volmap segment-bag: salvaged: IN is damaged, OUT holds the {report.messages} '
              f'messages that could be read: {report.damage}', file=sys.stderr)
        return 3
    return 0
