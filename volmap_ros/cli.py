"""The ``volmap`` command: one entry point, a subcommand per tool.

Each subcommand lives in its own module with ``add_arguments(parser)`` and ``run(args) -> int``;
modules are imported only when their subcommand runs, so ``volmap --help`` stays fast.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from typing import Sequence

SUBCOMMANDS = {
    'simulate': ('volmap_ros.sim.record', 'simulate a cocoon drive and record it as an MCAP bag'),
    'segment-bag': ('volmap_ros.segment_bag', 'run the pipeline over a bag, add /volmap/labels'),
    'train': ('volmap_ros.train', 'train VolMapNet on simulated bags, KITTI or labelled bags'),
    'evaluate': ('volmap_ros.evaluate', 'per-class IoU on raw points, confusion matrix'),
    'demo': ('volmap_ros.demo', 'simulate, segment and score a short cocoon drive'),
    'bench': ('volmap_ros.bench', 'measure the segmentation cycle stage by stage'),
    'sim-vs-real': ('volmap_ros.realism', 'hold real scans against simulated ones, same sensor'),
}


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = argparse.ArgumentParser(prog='volmap', description=__doc__.splitlines()[0])
    subparsers = parser.add_subparsers(dest='command', metavar='COMMAND')
    subparsers.required = True
    for name, (module_name, help_text) in SUBCOMMANDS.items():
        sub = subparsers.add_parser(name, help=help_text, description=help_text)
        sub.set_defaults(module_name=module_name)
        if argv[:1] == [name]:
            importlib.import_module(module_name).add_arguments(sub)
    args = parser.parse_args(argv)
    module = importlib.import_module(args.module_name)
    return int(module.run(args) or 0)


if __name__ == '__main__':
    sys.exit(main())
