"""The volmap command: one entry point, a subcommand per tool.

Each subcommand lives in its own module of this package with ``add_arguments(parser)`` and
``run(args) -> int``; modules are imported only when their subcommand runs, so ``volmap --help``
stays fast. Every subcommand takes ``--quiet`` and ``--verbose`` (:mod:`.common`).

Failures the user can fix (:class:`volmap_ros.errors.VolmapError`, and ``OSError`` of an output)
print one line ``volmap COMMAND: what`` on stderr, here and nowhere else: a subcommand raises, it
does not print an error. The exit status is 2 (the error's ``exit_status``, 1 for a failed
benchmark run); Ctrl-C exits 130.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from typing import NoReturn, Sequence

from volmap_ros.cli.common import add_logging_arguments, configure_logging, error_line
from volmap_ros.errors import VolmapError
from volmap_ros.progress import quiet

SUBCOMMANDS = {
    'simulate': ('volmap_ros.cli.simulate', 'simulate a drive of a rig, record it as an MCAP bag'),
    'segment-bag': ('volmap_ros.cli.segment_bag', 'run the pipeline over a bag, add the labels'),
    'train': ('volmap_ros.cli.train', 'train VolMapNet on simulated bags, KITTI or labelled bags'),
    'bank': ('volmap_ros.cli.bank', 'cut labelled instances out of data sources for --paste'),
    'evaluate': ('volmap_ros.cli.evaluate', 'per-class IoU on raw points, confusion matrix'),
    'demo': ('volmap_ros.cli.demo', 'simulate, segment and score a short cocoon drive'),
    'bench': ('volmap_ros.cli.bench', 'measure the segmentation cycle stage by stage'),
    'compare': ('volmap_ros.cli.compare',
                'VolMap against its peers: IoU on raw points and full-cycle latency'),
    'check-bag': ('volmap_ros.cli.check_bag', 'message counts, time range and CRCs of a bag'),
    'soak': ('volmap_ros.cli.soak', 'the segmenter under a steady load over DDS, for minutes'),
    'faults': ('volmap_ros.cli.faults',
               'the fault cases of issue 22, one line each: held or FAILED'),
    'sim-vs-real': ('volmap_ros.cli.sim_vs_real',
                    'hold real scans against simulated ones of the same sensor'),
    'train-bench': ('volmap_ros.cli.train_bench', 'training samples/s for 1, 2, ... processes'),
}


class OneLineParser(argparse.ArgumentParser):
    """argparse, but a bad option is one line ``volmap COMMAND: what`` (exit status 2), not the
    usage block; ``--help`` still shows it."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f'{self.prog}: {message} (see {self.prog} --help)\n')


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    # The docstring's first line is plain text (no reST markup): it is the --help description.
    parser = OneLineParser(prog='volmap', description=__doc__.splitlines()[0])
    subparsers = parser.add_subparsers(dest='command', metavar='COMMAND')
    subparsers.required = True
    for name, (module_name, help_text) in SUBCOMMANDS.items():
        sub = subparsers.add_parser(name, help=help_text, description=help_text)
        sub.set_defaults(module_name=module_name)
        if argv[:1] == [name]:
            add_logging_arguments(sub)
            importlib.import_module(module_name).add_arguments(sub)
    # A command that hands its arguments on to another parser (soak) sets ``forwarded``.
    args, unknown = parser.parse_known_args(argv)
    if 'forwarded' in vars(args):
        args.forwarded = unknown
    elif unknown:
        parser.error(f'unrecognized arguments: {" ".join(unknown)}')
    configure_logging(args)
    module = importlib.import_module(args.module_name)
    try:
        with quiet(args.quiet):
            return int(module.run(args) or 0)
    except VolmapError as error:
        line = error_line(error, getattr(args, 'salvage', None))
        print(f'volmap {args.command}: {line}', file=sys.stderr)
        return error.exit_status
    except OSError as error:  # an output that cannot be written, a full disk
        where = f'{error.filename}: ' if error.filename else ''
        print(f'volmap {args.command}: {where}{error.strerror or error}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f'volmap {args.command}: interrupted', file=sys.stderr)
        return 130


if __name__ == '__main__':
    sys.exit(main())
