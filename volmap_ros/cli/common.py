"""What the ``volmap`` subcommands share: the rig and data-source options, logging, errors."""

from __future__ import annotations

import argparse
import logging
import os

from volmap_ros.data import DATA_HELP, SourceOptions

DEFAULTS = SourceOptions()


def add_data_arguments(parser: argparse.ArgumentParser) -> None:
    """Options shared by train and evaluate for choosing the rig and reading frames; their
    defaults are :class:`volmap_ros.data.SourceOptions`'."""
    parser.add_argument('--preset', default='cocoon',
                        help='rig preset (cocoon, kitti) or a rig YAML (default cocoon)')
    parser.add_argument('--frames-per-seed', type=int, default=DEFAULTS.frames_per_seed,
                        help='frames per simulated drive for sim:SEEDS sources '
                             '(default %(default)s)')
    parser.add_argument('--density', default=DEFAULTS.density,
                        help='sim sources: traffic density D or a range LOW-HIGH drawn per seed '
                             "(default: the simulator's default scene)")
    parser.add_argument('--no-ego-body', action='store_true',
                        help="sim sources: the ego's body does not occlude the LiDARs (a roof "
                             "sensor well above the roof, as KITTI's)")
    parser.add_argument('--label-topic', default=DEFAULTS.label_topic,
                        help='labelled:PATH sources: the PointCloud2 topic (default '
                             '%(default)s)')
    parser.add_argument('--label-field', default=DEFAULTS.label_field,
                        help='labelled:PATH sources: the class field (default %(default)s)')
    parser.add_argument('--workers', type=int, default=0,
                        help='processes for simulating or loading frames (0 = all cores)')
    parser.add_argument('--threads', type=int, default=0,
                        help='PyTorch threads (0 = all cores)')


def data_help(what: str) -> str:
    """Help text of a repeatable ``--data``-like option."""
    return f'{what}, repeatable: {DATA_HELP}'


def source_options(args: argparse.Namespace) -> SourceOptions:
    """The :class:`SourceOptions` of parsed :func:`add_data_arguments`."""
    return SourceOptions(frames_per_seed=args.frames_per_seed, density=args.density,
                         ego_body=not args.no_ego_body,
                         workers=args.workers or os.cpu_count() or 1,
                         label_topic=args.label_topic, label_field=args.label_field)


def add_logging_arguments(parser: argparse.ArgumentParser) -> None:
    """``--quiet`` (warnings only, no progress bars) and ``--verbose`` (debug)."""
    group = parser.add_mutually_exclusive_group()
    group.add_argument('-q', '--quiet', action='store_true',
                       help='print results and warnings only: no progress, no info logs')
    group.add_argument('-v', '--verbose', action='store_true', help='debug logs')


def configure_logging(args: argparse.Namespace) -> None:
    """Library logs to stderr, one plain line each, at the level the flags choose."""
    level = (logging.WARNING if getattr(args, 'quiet', False)
             else logging.DEBUG if getattr(args, 'verbose', False) else logging.INFO)
    logging.basicConfig(level=level, format='%(message)s', force=True)
