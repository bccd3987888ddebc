"""``volmap segment-bag IN OUT``: the segmenter's pipeline over a recorded bag, without DDS.

Example::

    volmap segment-bag bags/drive7 bags/drive7_labelled --weights runs/cocoon.pt

Many bags: give several INs, a glob (quoted) or a list file ``@FILE`` (one bag or glob a line);
OUT is then a folder and each bag goes to OUT/<its path below the inputs' common folder>, run in
``--workers`` processes; one summary line per bag as it finishes and a total::

    volmap segment-bag 'runs/*/drive' labelled/ --workers 4

See :mod:`volmap_ros.offline` for what OUT holds and how cycles are formed.
"""

from __future__ import annotations

import argparse
from concurrent.futures import as_completed, ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
import glob
import multiprocessing
import os
from pathlib import Path
import sys
import time

from volmap_ros.cli.common import check_arguments, check_output_rule, error_line, file_inputs
from volmap_ros.config import apply_overrides, load_preset
from volmap_ros.data.sources import expand_paths
from volmap_ros.errors import VolmapError
from volmap_ros.offline import segment_bag
from volmap_ros.peers.pipeline import pipeline_from_config
from volmap_ros.pipeline import VolMapPipeline
from volmap_ros.progress import print_summary


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument('inputs', metavar='IN', nargs='+',
                        help='bag to segment (a rosbag2 bag folder or a bare .mcap file); '
                             'several, a quoted glob or @LIST for many')
    parser.add_argument('output', metavar='OUT',
                        help='new bag folder: IN + /volmap/labels (a folder of them for many)')
    parser.add_argument('--rig', default='cocoon',
                        help='preset (cocoon, kitti) or params file (default: cocoon)')
    parser.add_argument('--weights', help='checkpoint (default: model.weights, or shipped)')
    parser.add_argument('--threads', type=int,
                        help='torch threads per process (default: model.threads; with '
                             '--workers N, cores / N)')
    parser.add_argument('--workers', type=int, default=1,
                        help='bags segmented at once, in processes (default %(default)s)')
    parser.add_argument('-p', '--param', action='append', default=[], metavar='NAME:=VALUE',
                        help="override a parameter, as the node's -p (e.g. sync.timeout:=0.1)")
    parser.add_argument('--overwrite', action='store_true',
                        help='replace an existing OUT (only once the new bag is complete)')
    parser.add_argument('--salvage', action='store_true',
                        help='segment what can be read of a damaged IN (truncated, failed CRC) '
                             'and say what was lost, instead of failing (exit status 3)')


@dataclass
class BagJob:
    """One bag to segment and what it yielded (a summary line, or an error)."""

    source: str
    target: str
    line: str = ''
    error: str = ''
    damage: str = ''
    cycles: int = 0
    points: int = 0
    seconds: float = 0.0


def _is_many(inputs: list[str]) -> bool:
    """Several INs, a glob or a list file: OUT is a folder."""
    return len(inputs) > 1 or any(i.startswith('@') or glob.has_magic(i) for i in inputs)


def plan_jobs(inputs: list[str], output: str) -> list[BagJob]:
    """The bags of ``inputs`` (paths, globs, @lists) and their outputs below ``output`` (a bare
    ``drive.mcap`` goes to the bag folder ``drive``)."""
    paths: list[Path] = []
    for text in inputs:
        for path in expand_paths(text, f'segment-bag IN {text!r}'):
            if path.resolve() not in {p.resolve() for p in paths}:
                paths.append(path)
    absolute = [p.resolve() for p in paths]
    common = Path(os.path.commonpath(absolute)) if len(absolute) > 1 else absolute[0].parent
    targets = [a.relative_to(common).with_suffix('') if a.is_file() else a.relative_to(common)
               for a in absolute]
    return [BagJob(str(path), str(Path(output) / target)) for path, target in zip(paths, targets)]


def _segment_one(job: BagJob, rig: str, assignments: list[str], overwrite: bool,
                 salvage: bool, progress: bool, pipeline: VolMapPipeline | None = None,
                 catch: bool = True) -> BagJob:
    """Segment one bag (in this process or a worker). ``segment_bag`` validates IN and OUT
    before it writes and moves OUT into place only when complete; with ``catch`` an expected
    failure ends up in ``job.error`` (the other bags go on), else it propagates."""
    try:
        if pipeline is None:
            pipeline = pipeline_from_config(apply_overrides(load_preset(rig), assignments))
        report = segment_bag(job.source, job.target, pipeline, progress=progress,
                             overwrite=overwrite, salvage=salvage)
    except (VolmapError, OSError) as error:
        if not catch:
            raise
        job.error = error_line(error, salvage)
        return job
    skipped = (f' (not copied, message types unknown here: {report.skipped_topics})'
               if report.skipped_topics else '')
    job.line = f'wrote {job.target}: {report.summary()}{skipped}'
    job.damage = report.damage or ''
    job.cycles, job.points, job.seconds = report.cycles, report.points, report.wall_s
    return job


def run(args: argparse.Namespace) -> int:
    """Segment one bag (IN OUT) or many (OUT a folder), printing a line per bag."""
    assignments = list(args.param)
    if args.weights:
        assignments.append(f'model.weights:={args.weights}')
    check_arguments(args, {'workers': 'count'})
    threads = args.threads
    if threads is None and args.workers > 1:
        threads = max(1, (os.cpu_count() or 1) // args.workers)
    if threads is not None:
        assignments.append(f'model.threads:={threads}')
    many = _is_many(args.inputs)
    jobs = plan_jobs(args.inputs, args.output) if many else [BagJob(args.inputs[0], args.output)]
    # Every output (OUT, and each bag below it) against every input, before any bag is read.
    check_output_rule({'OUT': [args.output] + [j.target for j in jobs if many]},
                      [('IN', j.source) for j in jobs]
                      + file_inputs(rig=args.rig, weights=args.weights))
    if not many:
        from volmap_ros.bagio import bag_files, check_output

        # Errors (VolmapError) are printed by ``volmap`` as one line; nothing is written first.
        bag_files(args.inputs[0])  # a bag folder or a bare .mcap (bagio.check_bag_path)
        check_output(args.output, args.overwrite, inputs=[args.inputs[0]])
        pipeline = pipeline_from_config(apply_overrides(load_preset(args.rig), assignments))
        job = _segment_one(BagJob(args.inputs[0], args.output), args.rig, assignments,
                           args.overwrite, args.salvage, True, pipeline, catch=False)
        print(job.line)
        print_summary('segment-bag', job.cycles, 'cycles', job.seconds)
        if job.damage:
            print(f'volmap segment-bag: salvaged: IN is damaged, OUT holds what could be read: '
                  f'{job.damage}', file=sys.stderr)
            return 3
        return 0
    apply_overrides(load_preset(args.rig), assignments)  # a bad -p fails before any bag
    return _run_many(jobs, args, assignments)


def _run_many(jobs: list[BagJob], args: argparse.Namespace, assignments: list[str]) -> int:
    """Segment ``jobs`` in ``--workers`` processes (spawned), a fresh pipeline per bag."""
    started = time.perf_counter()
    done: list[BagJob] = []

    def report(job: BagJob) -> None:
        """Print a finished bag's line (stdout) or error (stderr)."""
        done.append(job)
        if job.error:
            print(f'volmap segment-bag: {job.source}: {job.error}', file=sys.stderr)
        else:
            print(job.line, flush=True)
        if job.damage:
            print(f'volmap segment-bag: {job.source}: salvaged: {job.damage}', file=sys.stderr)

    if args.workers == 1 or len(jobs) == 1:
        for job in jobs:
            report(_segment_one(job, args.rig, assignments, args.overwrite, args.salvage,
                                False))
    else:
        # forkserver: workers fork from a fresh process that imported this module once (no
        # fork of this process's threaded torch, no import per worker as with spawn).
        context = multiprocessing.get_context('forkserver')
        context.set_forkserver_preload([__name__])
        with ProcessPoolExecutor(min(args.workers, len(jobs)), mp_context=context) as pool:
            futures = {pool.submit(_segment_one, job, args.rig, assignments, args.overwrite,
                                   args.salvage, False): job for job in jobs}
            for future in as_completed(futures):
                try:
                    report(future.result())
                except BrokenProcessPool as error:
                    job = futures[future]
                    job.error = f'its worker process died ({error})'
                    report(job)
    failed = sum(1 for j in done if j.error)
    wall = time.perf_counter() - started
    cycles = sum(j.cycles for j in done)
    print(f'total: {len(done) - failed} of {len(done)} bags segmented, {cycles} cycles, '
          f'{sum(j.points for j in done)} points in {wall:.1f} s '
          f'({cycles / wall if wall > 0 else 0:.1f} cycles/s, {args.workers} workers)'
          + (f'; {failed} failed' if failed else ''))
    return 1 if failed else 0
