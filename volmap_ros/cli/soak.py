"""``volmap soak --minutes M --rate HZ``: the segmenter under a steady load over real DDS.

Runs :mod:`volmap_ros.ros.soak` in a subprocess (this layer does not import rclpy): it starts the
segmenter, publishes the rig's clouds at ``--rate`` for ``--minutes`` and prints outputs per
cycle, latency percentiles, loss counters and the node's memory at start, middle and end.
"""

from __future__ import annotations

import argparse
import subprocess
import sys


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument('--minutes', type=float, default=1.0, help='duration (default 1)')
    parser.add_argument('--rate', type=float, default=10.0, help='cycles per second (10)')
    parser.add_argument('--preset', default='kitti', help='rig preset or params file (kitti)')
    parser.add_argument('--points', type=int, default=120_000,
                        help='points per sensor cloud (default 120000, an HDL-64E scan)')
    parser.add_argument('--weights', default='', help='checkpoint (default: shipped)')
    parser.add_argument('-p', '--param', action='append', default=[], metavar='NAME:=VALUE',
                        help='a parameter of the segmenter')
    parser.add_argument('--no-profile', action='store_true',
                        help="Fast DDS' built-in transports (to see what the profile fixes)")
    parser.add_argument('--log', default='', help="file for the segmenter's log")


def run(args: argparse.Namespace) -> int:
    from volmap_ros.cli.common import check_arguments

    check_arguments(args, {'minutes': 'positive', 'rate': 'positive', 'points': 'count'})
    command = [sys.executable, '-m', 'volmap_ros.ros.soak', '--minutes', str(args.minutes),
               '--rate', str(args.rate), '--preset', args.preset, '--points', str(args.points)]
    if args.weights:
        command += ['--weights', args.weights]
    for assignment in args.param:
        command += ['-p', assignment]
    if args.no_profile:
        command.append('--no-profile')
    if args.log:
        command += ['--log', args.log]
    return subprocess.call(command)
