"""``volmap bank``: cut every labelled instance out of data sources into one object bank file
for paste augmentation (``volmap train --paste-bank``); prints a per-class table.

See :mod:`volmap_ros.data.bank` for what an instance holds and which sources have instances.
The bank holds only the frames of the specs given: build the training run's bank from its
training specs alone, so that no frame that chooses (validation) is pasted into training.
"""

from __future__ import annotations

import argparse
import time

from volmap_ros.cli.common import (add_data_arguments, ArgumentError, check_arguments,
                                   check_output_rule, check_writable_file, data_help,
                                   DATA_RULES, file_inputs, resolve_preset, source_options,
                                   spec_inputs)
from volmap_ros.config import load_preset
from volmap_ros.data.bank import build_bank, format_table
from volmap_ros.data.run_frames import warn_held_out
from volmap_ros.progress import print_summary


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_data_arguments(parser)
    parser.add_argument('--data', action='append', metavar='SPEC', required=True,
                        help=data_help('frames to cut the instances from (kitti, '
                                       'kitti-tracking, semantickitti or sim sources)'))
    parser.add_argument('--min-points', type=int, default=10,
                        help='leave out instances with fewer points (default %(default)s)')
    parser.add_argument('--output', default='bank.npz',
                        help='the bank file, .npz (default %(default)s)')


def run(args: argparse.Namespace) -> int:
    """Check the options, read every frame once, write the bank, print its table."""
    check_arguments(args, {**DATA_RULES, 'min_points': 'count'})
    if not args.output.endswith('.npz'):
        raise ArgumentError(f'--output {args.output}: expected a .npz file name')
    check_writable_file('--output', args.output)
    check_output_rule({'--output': args.output},
                      spec_inputs('--data', args.data) + file_inputs(preset=args.preset))
    config = load_preset(resolve_preset(args, list(args.data)))
    warn_held_out(args.data)
    started = time.perf_counter()
    bank = build_bank(args.data, config, args.min_points, args.preset, source_options(args),
                      progress=True)
    bank.save(args.output)
    frames = len(set(bank.frame.tolist()))
    print(format_table(bank))
    print(f'bank {args.output}: {len(bank)} instances from {frames} frames of '
          f'{len(args.data)} specs')
    print_summary('bank', frames, 'frames', time.perf_counter() - started,
                  f'{len(bank)} instances')
    return 0
