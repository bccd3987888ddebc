"""``volmap train-bench``: training samples per second for 1, 2, ... processes on this machine.

Each count of processes runs a short ``volmap train`` (under torchrun for more than one, gloo
on CPU or nccl with ``--device cuda``) on the same data and global batch, and reports the
throughput of its last epoch (the first one warms up), counting the global batch::

    volmap train-bench --procs 1,2 --data toy:1:48 --epochs 2 --threads 1
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
import subprocess
import sys
import tempfile

from volmap_ros.cli.common import ArgumentError
from volmap_ros.errors import VolmapError
from volmap_ros.learning.distributed import DEVICES
from volmap_ros.learning.training import TrainOptions

DEFAULTS = TrainOptions()


class BenchRunError(VolmapError, RuntimeError):
    """A benchmark run failed (its command and the tail of its output are in the message); the
    command exits 1, as for a failed measurement, not 2 as for a usage error."""

    exit_status = 1


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument('--procs', default='1,2',
                        help='comma list of process counts (default %(default)s)')
    parser.add_argument('--data', default='toy:1:48',
                        help='training frames, a volmap train --data spec (default %(default)s)')
    parser.add_argument('--preset', default='cocoon', help='rig preset (default cocoon)')
    parser.add_argument('--batch-size', type=int, default=DEFAULTS.batch_size,
                        help='global batch (default %(default)s)')
    parser.add_argument('--widths', default=','.join(map(str, DEFAULTS.widths)),
                        help='network widths (default: the shipped %(default)s)')
    parser.add_argument('--epochs', type=int, default=2,
                        help='epochs per run; the last one is timed (default %(default)s)')
    parser.add_argument('--threads', type=int, default=1,
                        help='torch threads per process (default %(default)s)')
    parser.add_argument('--loader-workers', type=int, default=0,
                        help='DataLoader processes per rank (default %(default)s)')
    parser.add_argument('--device', choices=DEVICES, default=DEFAULTS.device)
    parser.add_argument('--work', default='',
                        help='folder for the runs (default: a temporary one)')


def _command(procs: int, args: argparse.Namespace, output: Path) -> list[str]:
    """``volmap train`` for ``procs`` processes: plain for one, under torchrun for more."""
    launcher = ([sys.executable, '-m', 'volmap_ros.cli'] if procs == 1 else
                [sys.executable, '-m', 'torch.distributed.run', '--standalone',
                 '--nproc_per_node', str(procs), '-m', 'volmap_ros.cli'])
    return [*launcher, 'train', '--preset', args.preset, '--data', args.data,
            '--batch-size', str(args.batch_size), '--widths', args.widths,
            '--epochs', str(args.epochs), '--threads', str(args.threads),
            '--loader-workers', str(args.loader_workers), '--device', args.device,
            '--optimizer', 'adam', '--lr', '1e-3', '--no-cache', '--quiet',
            '--output', str(output)]


def bench_one(procs: int, args: argparse.Namespace, work: Path) -> dict[str, float]:
    """One run with ``procs`` processes; -> its last epoch's samples/s and seconds."""
    from volmap_ros.model import load_checkpoint

    output = work / f'procs{procs}'
    command = _command(procs, args, output)
    env = dict(os.environ, OMP_NUM_THREADS=str(args.threads), VOLMAP_PROGRESS='0')
    done = subprocess.run(command, capture_output=True, text=True, env=env)
    if done.returncode != 0:
        raise BenchRunError(f'{" ".join(command)} failed ({done.returncode}):\n'
                            f'{(done.stdout + done.stderr)[-3000:]}')
    last = load_checkpoint(output / 'last.pt')['extra']['history'][-1]
    return {'samples_per_s': float(last['samples_per_s']), 'epoch_s': float(last['epoch_s'])}


def run(args: argparse.Namespace) -> int:
    """Run the benchmark for each process count and print a table."""
    try:
        counts = [int(p) for p in args.procs.split(',')]
    except ValueError:
        raise ArgumentError(f'--procs: expected integers, got {args.procs!r}') from None
    if not counts or min(counts) < 1:
        raise ArgumentError(f'--procs: expected counts >= 1, got {args.procs!r}')
    with tempfile.TemporaryDirectory(prefix='volmap-train-bench-') as scratch:
        work = Path(args.work or scratch)
        print(f'{args.data}, global batch {args.batch_size}, widths {args.widths}, '
              f'{args.threads} thread(s) per process, {args.device}, {os.cpu_count()} cores')
        print(f'{"procs":>5} {"samples/s":>10} {"epoch s":>8} {"speed-up":>9}')
        base = None
        for procs in counts:
            result = bench_one(procs, args, work)
            base = base or result['samples_per_s']
            print(f'{procs:>5} {result["samples_per_s"]:>10.1f} {result["epoch_s"]:>8.1f} '
                  f'{result["samples_per_s"] / base:>8.2f}x', flush=True)
    return 0
