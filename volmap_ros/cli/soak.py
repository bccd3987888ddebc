"""``volmap soak --minutes M --rate HZ``: the segmenter under a steady load over real DDS.

The soak is :mod:`volmap_ros.ros.soak` (it starts the segmenter, publishes the rig's clouds at
``--rate`` for ``--minutes`` and prints outputs per cycle, latency percentiles, loss counters and
the node's memory). This layer does not import rclpy, so the command runs that module's entry
point in a subprocess and forwards its arguments, ``--help`` included, to the soak's own parser:
the options are declared once, there.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from typing import Any, NoReturn, Sequence

ENTRY_POINT = ('import sys; from volmap_ros.ros.soak import main; '
               "sys.exit(main(sys.argv[1:], prog='volmap soak'))")
"""The soak's ``main`` under this command's name (so its usage and errors say volmap soak)."""


def forward(argv: Sequence[str]) -> int:
    """Run the soak with ``argv``; -> its exit status."""
    return subprocess.call([sys.executable, '-c', ENTRY_POINT, *argv])


class SoakHelp(argparse.Action):
    """``-h``: the soak parser's help, with every option it takes."""

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace,
                 values: Any, option_string: str | None = None) -> NoReturn:
        parser.exit(forward(['--help']))


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """No options of its own: ``forwarded`` asks ``volmap`` for the unparsed arguments."""
    # The soak's help replaces argparse's -h (a group made after this takes 'resolve').
    parser.conflict_handler = 'resolve'
    parser.add_argument_group('soak').add_argument(
        '-h', '--help', action=SoakHelp, nargs=0, help="show the soak's options and exit")
    parser.set_defaults(forwarded=[])


def run(args: argparse.Namespace) -> int:
    return forward(args.forwarded)
