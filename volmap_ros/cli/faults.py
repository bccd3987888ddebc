"""``volmap faults``: the fault cases against the installed package, in one command.

Runs every case of :mod:`volmap_ros.learning.faults` (or those named by ``--case``) in a
temporary folder and prints one line per case, ``held`` or ``FAILED`` with its seconds and what
it saw, then the total. Exit status 0 only when every case held, 1 otherwise. No DDS: the
node's own cases are the test suite's (``volmap soak`` loads the node for minutes).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import shutil
import tempfile
import time


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from volmap_ros.learning.faults import CASES

    parser.add_argument('--case', action='append', choices=sorted(CASES), metavar='NAME',
                        help='run only this case (repeatable; default: all of '
                             f'{", ".join(CASES)})')
    parser.add_argument('--json', metavar='FILE', help='write the per-case results here')
    parser.add_argument('--keep', action='store_true',
                        help='keep the temporary folder of the cases (its path is printed)')


def run(args: argparse.Namespace) -> int:
    from volmap_ros.atomic import replacing
    from volmap_ros.cli.common import check_output_rule
    from volmap_ros.learning.faults import BAG_CASES, CASES, run_case, Workspace

    if args.json:
        check_output_rule({'--json': args.json}, [])
    names = list(dict.fromkeys(args.case or CASES))  # each case once, in the order given
    root = Path(tempfile.mkdtemp(prefix='volmap-faults-'))
    print(f'volmap faults: {len(names)} fault case(s) in {root}', flush=True)
    start = time.perf_counter()
    results = []
    try:
        space = Workspace(root)
        if BAG_CASES.intersection(names):
            made = time.perf_counter()
            bag = space.sim_bag()
            print(f'  made    a simulated KITTI drive ({bag.name}) '
                  f'in {time.perf_counter() - made:.2f} s', flush=True)
        width = max(map(len, names))
        for name in names:
            result = run_case(name, space)
            results.append(result)
            verdict = 'held  ' if result.held else 'FAILED'
            print(f'  {verdict}  {name:<{width}}  {result.seconds:6.2f} s  {result.detail}',
                  flush=True)
    finally:
        if not args.keep:
            shutil.rmtree(root, ignore_errors=True)
    seconds = round(time.perf_counter() - start, 2)
    held = sum(result.held for result in results)
    print(f'{held} of {len(results)} held in {seconds:.1f} s'
          + (f' (kept {root})' if args.keep else ''))
    if args.json:
        path = Path(args.json)
        summary = {'held': held, 'cases': len(results), 'seconds': seconds,
                   'results': [result.as_dict() for result in results]}
        with replacing(path, path.with_name(path.name + '.tmp')) as temporary:
            temporary.write_text(json.dumps(summary, indent=2) + '\n')
    return 0 if held == len(results) else 1
