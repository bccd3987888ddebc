"""Backfill ``extra.training.samples_seen`` into the shipped weights (issue #24: budgets).

``volmap train`` now counts the training samples a checkpoint's weights have seen, its
``--init`` chain included. The weights shipped before that are given the same fields here, from
what each file records (its chosen epoch, training frames, batch size, ``--init``) and, for the
runs they started from that are not shipped, from the recipes of docs/training.md and
docs/peers.md (:data:`DOCUMENTED`); nothing else. One epoch of one process is
``min(steps x batch, frames)`` samples (the last short batch is dropped when there are two full
ones, :func:`volmap_ros.learning.distributed.steps_per_epoch`), cross-checked against the chosen
epoch's recorded ``samples_per_s x epoch_s``. Where a run's chosen epoch is not on record the
count is a range: ``samples_seen`` is its upper bound, ``samples_seen_exact`` False and
``samples_seen_bounds`` [low, high].

Only ``extra['training']`` changes; the state_dict is checked bit-identical after the write
(``torch.equal``), so the int8 IRs and the precision check files (which name the weights by the
state_dict's sha256) stay valid. ``--check`` writes nothing and fails where a file's fields differ
from the arithmetic.

Usage (from the repository root)::

    PYTHONPATH=. .venv/bin/python tools/backfill_samples_seen.py [--check] [--weights DIR]
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path
import sys
from typing import Any

import torch

from volmap_ros.atomic import replacing
from volmap_ros.learning.distributed import steps_per_epoch

SHIPPED = ('cocoon.pt', 'kitti_sim.pt', 'kitti.pt')
"""The checkpoints shipped before ``volmap train`` counted, each after the shipped files it
starts from (those shipped since, the peers' squeezeseg_kitti.pt, pointnet2_kitti.pt and
squeezeseg_cocoon.pt of 2026-12-21, carry the count of the run itself)."""

TOOL = 'tools/backfill_samples_seen.py'
FIELDS = ('samples_seen', 'samples_seen_exact', 'samples_seen_bounds', 'samples_seen_source',
          'samples_trained', 'init_samples_seen', 'init_checkpoint')
"""The fields this tool writes into ``extra['training']`` (and nothing else)."""


class BackfillError(RuntimeError):
    """A file whose record does not give a count (another world size, balanced epochs, ...)."""


@dataclass(frozen=True)
class Stage:
    """A run that is not shipped but that a shipped file (or another stage) started from, as
    documented: its training ``frames`` and ``batch_size``, ``epochs`` run, the ``chosen``
    epoch (None: not documented) and its own ``init`` (a key of :data:`DOCUMENTED`, a shipped
    file's path, or '')."""

    label: str
    doc: str
    frames: int
    batch_size: int
    epochs: int
    chosen: int | None
    init: str


DOCUMENTED = {
    '/work/runs/kitti_B.pt': Stage(
        'candidate B', 'docs/training.md, "The candidate B": kitti-tracking sweeps 0-95, '
        '129-153 + sim:1000-1149:2 (421 frames), batch 8, chosen epoch 8 of 16, --init the '
        'sim-trained weights, shipped as kitti_sim.pt', 421, 8, 16, 8,
        'volmap_ros/weights/kitti_sim.pt'),
}
"""The documented runs behind the shipped files, by the ``--init`` path their records name."""


@dataclass
class Count:
    """Samples seen: ``low`` .. ``high`` (equal where exact), the arithmetic as text, and the
    ``--init`` record of the field ``init_checkpoint``."""

    low: int
    high: int
    lines: list[str]
    init: dict[str, Any]

    @property
    def exact(self) -> bool:
        return self.low == self.high


def epoch_samples(frames: int, batch_size: int) -> int:
    """Samples of one epoch of one process: its global batches, the last one short only where
    the epoch has fewer than two full ones."""
    return min(steps_per_epoch(frames, batch_size) * batch_size, frames)


def _number(low: int, high: int) -> str:
    return f'{high:,}' if low == high else f'{low:,} to {high:,}'


def _init_record(path: str, count: Count, source: str) -> dict[str, Any]:
    return {'path': path, 'name': Path(path).name, 'samples_seen': count.high,
            'samples_seen_exact': count.exact, 'samples_seen_source': source,
            'init_checkpoint': count.init}


def count_init(path: str, folder: Path, shipped: dict[str, Count]) -> Count | None:
    """The samples seen by the ``--init`` named ``path`` (None: no ``--init``)."""
    if not path:
        return None
    name = Path(path).name
    if path.startswith('volmap_ros/weights/') and name in shipped:
        found = shipped[name]
        return Count(found.low, found.high, [f'its --init {name}: {_number(found.low, found.high)}'
                                             ' (its own record)'], found.init)
    if path not in DOCUMENTED:
        raise BackfillError(f'--init {path}: neither shipped nor documented')
    stage = DOCUMENTED[path]
    per_epoch = epoch_samples(stage.frames, stage.batch_size)
    if stage.chosen is None:
        low, high = per_epoch, stage.epochs * per_epoch
        arithmetic = (f'1 to {stage.epochs} epochs x {per_epoch:,} = {low:,} to {high:,} '
                      '(the chosen epoch is not on record)')
    else:
        low = high = (stage.chosen + 1) * per_epoch
        arithmetic = (f'chosen epoch {stage.chosen}: {stage.chosen + 1} epochs x '
                      f'{per_epoch:,} = {low:,}')
    lines = [f'its --init {path} ({stage.label}; {stage.doc}): {stage.frames:,} frames, batch '
             f'{stage.batch_size}: {per_epoch:,} samples an epoch; {arithmetic}']
    before = count_init(stage.init, folder, shipped)
    init: dict[str, Any] = {}
    if before is not None:
        lines += ['  ' + line for line in before.lines]
        init = _init_record(stage.init, before, source_of(before))
        low, high = low + before.low, high + before.high
        lines.append(f'  {stage.label} in all: {_number(low, high)}')
    return Count(low, high, lines, init)


def count_own(name: str, training: dict[str, Any], epoch: int) -> tuple[int, list[str]]:
    """The samples of the run that wrote the file, up to its chosen epoch ``epoch``, from its
    record; BackfillError where the record does not give them."""
    options, sources, last = training['options'], training['sources'], training['last']
    if float(options.get('balance_frames', 0.0)):
        raise BackfillError(f'{name}: --balance-frames epochs vary in length')
    if int(training.get('world_size', 1)) != 1:
        raise BackfillError(f'{name}: trained by {training["world_size"]} processes')
    if int(training['epochs_done']) != epoch + 1 or int(last['epoch']) != epoch:
        raise BackfillError(f'{name}: epochs_done {training["epochs_done"]} does not end at the '
                            f'chosen epoch {epoch}')
    frames, batch = int(sources['train_frames']), int(options['batch_size'])
    per_epoch = epoch_samples(frames, batch)
    measured = last['samples_per_s'] * last['epoch_s']
    if round(measured) != per_epoch:
        raise BackfillError(f'{name}: the chosen epoch recorded {measured:.1f} samples '
                            f'(samples_per_s x epoch_s), the arithmetic {per_epoch}')
    own = (epoch + 1) * per_epoch
    return own, [f'its record: {frames:,} frames, batch {batch}: '
                 f'{steps_per_epoch(frames, batch)} steps, {per_epoch:,} samples an epoch '
                 f'(the chosen epoch recorded samples_per_s x epoch_s = {measured:.1f}); chosen '
                 f'epoch {epoch}: {epoch + 1} epochs x {per_epoch:,} = {own:,}']


def source_of(count: Count) -> str:
    """``samples_seen_source``: how the count was made, and whether it is exact."""
    bound = ('' if count.exact else f'; not exact: the records bound it to {count.low:,} to '
             f'{count.high:,} (a chosen epoch not on record), samples_seen is the upper bound')
    return f'backfilled from {"; ".join(line.strip() for line in count.lines)}{bound} ({TOOL})'


def backfill(path: Path, shipped: dict[str, Count]) -> tuple[dict[str, Any], dict[str, Any],
                                                             Count]:
    """(the checkpoint, its new ``extra['training']`` fields, the count) of one shipped file."""
    checkpoint = torch.load(path, map_location='cpu', weights_only=True)
    training = checkpoint['extra']['training']
    own, lines = count_own(path.name, training, int(checkpoint['extra']['epoch']))
    init_path = str(training['options'].get('init', ''))
    before = count_init(init_path, path.parent, shipped)
    low = high = own
    init: dict[str, Any] = {}
    if before is not None:
        lines += before.lines
        low, high = own + before.low, own + before.high
        init = _init_record(init_path, before, source_of(before))
    lines.append(f'samples seen: {_number(low, high)}')
    count = Count(low, high, lines, init)
    fields = {'samples_seen': high, 'samples_seen_exact': count.exact,
              'samples_seen_source': source_of(count), 'samples_trained': own}
    if not count.exact:
        fields['samples_seen_bounds'] = [low, high]
    if before is not None:
        fields.update(init_samples_seen=before.high, init_checkpoint=init)
    return checkpoint, fields, count


def write(path: Path, checkpoint: dict[str, Any], fields: dict[str, Any]) -> None:
    """Rewrite ``extra['training']`` with ``fields``; the state_dict read back must be equal."""
    before = {name: tensor.clone() for name, tensor in checkpoint['state_dict'].items()}
    training = {k: v for k, v in checkpoint['extra']['training'].items() if k not in FIELDS}
    checkpoint['extra']['training'] = {**training, **fields}
    with replacing(path, path.with_suffix(path.suffix + '.tmp')) as tmp:
        torch.save(checkpoint, tmp)
    again = torch.load(path, map_location='cpu', weights_only=True)
    if list(again['state_dict']) != list(before) or not all(
            a.dtype == b.dtype and torch.equal(a, b)
            for a, b in zip(again['state_dict'].values(), before.values())):
        raise BackfillError(f'{path}: the state_dict changed in the rewrite')
    if {k: again['extra']['training'].get(k) for k in fields} != fields:
        raise BackfillError(f'{path}: the fields did not read back')


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--weights', default='volmap_ros/weights', help='folder of the files')
    parser.add_argument('--check', action='store_true',
                        help='write nothing; exit 1 where a file differs from the arithmetic')
    args = parser.parse_args(argv)
    folder = Path(args.weights)
    shipped: dict[str, Count] = {}
    stale = []
    for name in SHIPPED:
        checkpoint, fields, count = backfill(folder / name, shipped)
        shipped[name] = count
        print(f'{name}:')
        print('\n'.join(f'  {line}' for line in count.lines))
        recorded = {k: checkpoint['extra']['training'].get(k) for k in FIELDS}
        if recorded == {k: fields.get(k) for k in FIELDS}:
            print('  (already recorded)')
        elif args.check:
            stale.append(name)
            print('  DIFFERS from what the file records')
        else:
            write(folder / name, checkpoint, fields)
            print('  written; state_dict bit-identical')
    if stale:
        print(f'not backfilled: {", ".join(stale)} (run without --check)', file=sys.stderr)
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
