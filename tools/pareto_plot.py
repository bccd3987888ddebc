"""Accuracy against latency of the VolMapNet variants: the Pareto plot (PNG) and table of
issue #25's sweep.

Reads the latency JSON of ``tools/sweep_latency.py`` and a file of validation IoUs per variant
(filled from the trainings), one of:

* JSON ``{variant: {preset: mIoU}}`` or ``{variant: {preset: {"miou": m, "classes": {class:
  IoU}}}}`` (IoUs as fractions or percentages: values over 1 are read as percent);
* CSV with columns ``variant``, ``preset``, ``miou`` and optionally one column per class.

Draws, per preset, each variant's cycle median (``--engine``, default openvino) against its
mIoU, labels the points, joins the Pareto front (no other variant both faster and at least as
accurate) and marks today's network; prints the table and the fastest variant whose every class
(or, without classes, its mIoU) is within ``--within`` IoU points of today's.

Rows named ``today@NAME`` (e.g. ``today@seed1``) are today's network retrained by the same
recipe with another seed. They have no latency of their own: they are drawn at today's, and the
table adds their range per class (how far one retraining moves a class) and the fastest variant
whose every class is at least the lowest of today's trainings: a rule that the retraining noise
does not decide by itself.

    PYTHONPATH=. .venv/bin/python tools/pareto_plot.py runs/sweep.json runs/val_iou.csv \\
        --out docs/figures/pareto.png

Needs matplotlib (the test extras; not the runtime install).
"""

from __future__ import annotations

import argparse
import csv
import json
from pathlib import Path
import sys
from typing import Any, Mapping, Sequence

BASELINE = 'today'
"""The variant name of today's network (the sweep's default set names it so)."""

RETRAINED = BASELINE + '@'
"""The prefix of the rows of today's network retrained with another seed."""


def _fraction(value: Any) -> float:
    value = float(value)
    return value / 100.0 if value > 1.0 else value


def read_ious(path: str | Path) -> dict[str, dict[str, dict[str, Any]]]:
    """{variant: {preset: {'miou': fraction, 'classes': {class: fraction}}}} of a JSON or CSV
    file (see the module docstring); ValueError names what does not fit."""
    path = Path(path)
    table: dict[str, dict[str, dict[str, Any]]] = {}
    if path.suffix.lower() == '.csv':
        with path.open(newline='') as handle:
            for row in csv.DictReader(handle):
                try:
                    variant, preset, miou = row.pop('variant'), row.pop('preset'), row.pop('miou')
                except KeyError:
                    raise ValueError(f'{path}: needs the columns variant, preset, miou') from None
                classes = {k: _fraction(v) for k, v in row.items() if v not in ('', None)}
                table.setdefault(variant, {})[preset] = {'miou': _fraction(miou),
                                                         'classes': classes}
        return table
    data = json.loads(path.read_text())
    for variant, presets in data.items():
        for preset, value in presets.items():
            if isinstance(value, Mapping):
                table.setdefault(variant, {})[preset] = {
                    'miou': _fraction(value['miou']),
                    'classes': {k: _fraction(v) for k, v in (value.get('classes') or {}).items()}}
            else:
                table.setdefault(variant, {})[preset] = {'miou': _fraction(value), 'classes': {}}
    return table


def points(sweep: Mapping[str, Any], ious: Mapping[str, Mapping[str, Any]], preset: str,
           engine: str) -> list[dict[str, Any]]:
    """The variants of ``preset`` with both a latency on ``engine`` and an IoU: name, GFLOP,
    median and p95 ms, mIoU, classes."""
    rows = []
    for name, row in sweep[preset]['variants'].items():
        timed = row['engines'].get(engine)
        score = ious.get(name, {}).get(preset)
        if timed is None or score is None:
            continue
        rows.append({'variant': name, 'gflop': row['gflop'],
                     'median_ms': timed['total']['median_ms'],
                     'p95_ms': timed['total']['p95_ms'], 'miou': score['miou'],
                     'classes': score['classes']})
    return sorted(rows, key=lambda r: r['median_ms'])


def pareto_front(rows: Sequence[Mapping[str, Any]]) -> list[str]:
    """Names of the rows no other row beats on both latency (lower) and mIoU (higher)."""
    front, best = [], -1.0
    for row in sorted(rows, key=lambda r: (r['median_ms'], -r['miou'])):
        if row['miou'] > best:
            front.append(row['variant'])
            best = row['miou']
    return front


def fastest_within(rows: Sequence[Mapping[str, Any]], points_allowed: float) -> str | None:
    """The fastest row whose every class IoU (its mIoU where either has no classes) is at most
    ``points_allowed`` IoU points below today's; None without today's row."""
    base = next((r for r in rows if r['variant'] == BASELINE), None)
    if base is None:
        return None
    allowed = points_allowed / 100.0
    return fastest_above(rows, {**{c: v - allowed for c, v in base['classes'].items()},
                                'miou': base['miou'] - allowed})


def retrainings(ious: Mapping[str, Mapping[str, Any]], preset: str) -> list[dict[str, Any]]:
    """Today's IoUs and those of its retrainings (``today@NAME`` rows) on ``preset``: the
    trainings of today's recipe, today's first; empty without a retraining."""
    again = [{'variant': name, **presets[preset]} for name, presets in sorted(ious.items())
             if name.startswith(RETRAINED) and preset in presets]
    if not again or preset not in ious.get(BASELINE, {}):
        return []
    return [{'variant': BASELINE, **ious[BASELINE][preset]}] + again


def training_floor(trainings: Sequence[Mapping[str, Any]]) -> dict[str, float]:
    """Per class (and ``miou``) the lowest IoU of today's trainings."""
    classes = set.intersection(*(set(t['classes']) for t in trainings)) if trainings else set()
    floor = {c: min(t['classes'][c] for t in trainings) for c in classes}
    if trainings:
        floor['miou'] = min(t['miou'] for t in trainings)
    return floor


def fastest_above(rows: Sequence[Mapping[str, Any]], floor: Mapping[str, float]) -> str | None:
    """The fastest row whose every class of ``floor`` (its mIoU where it has no classes) is at
    least ``floor``'s; None where none is, or without a floor."""
    if not floor:
        return None
    for row in sorted(rows, key=lambda r: r['median_ms']):
        shared = set(row['classes']) & (set(floor) - {'miou'})
        keys = shared or {'miou'}
        values = {**row['classes'], 'miou': row['miou']}
        if all(values[c] >= floor[c] - 1e-12 for c in keys):
            return str(row['variant'])
    return None


def draw(sweep: Mapping[str, Any], ious: Mapping[str, Any], engine: str, out: Path) -> None:
    """One panel per preset: median cycle ms against mIoU, the front joined, today's marked."""
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    presets = [p for p in sweep['presets'] if points(sweep, ious, p, engine)]
    if not presets:
        raise ValueError(f'no variant has both a {engine} latency and an IoU')
    figure, axes = plt.subplots(1, len(presets), figsize=(6.0 * len(presets), 4.5),
                                squeeze=False)
    for axis, preset in zip(axes[0], presets):
        rows = points(sweep, ious, preset, engine)
        front = pareto_front(rows)
        for row in rows:
            on_front = row['variant'] in front
            axis.errorbar(row['median_ms'], 100 * row['miou'],
                          xerr=[[0], [row['p95_ms'] - row['median_ms']]],
                          fmt='o' if on_front else 's', color='C0' if on_front else 'C7',
                          ecolor='0.8', capsize=2,
                          markersize=8 if row['variant'] == BASELINE else 5)
            axis.annotate(f'{row["variant"]} ({row["gflop"]:.2f} GF)',
                          (row['median_ms'], 100 * row['miou']), textcoords='offset points',
                          xytext=(4, 4), fontsize=7)
        base = next((r for r in rows if r['variant'] == BASELINE), None)
        again = retrainings(ious, preset)[1:]
        if base is not None and again:
            axis.plot([base['median_ms']] * len(again), [100 * t['miou'] for t in again], 'x',
                      color='C3', label=f'{BASELINE}, retrained ({len(again)} more seeds)')
        line = [r for r in rows if r['variant'] in front]
        axis.plot([r['median_ms'] for r in line], [100 * r['miou'] for r in line], '-',
                  color='C0', alpha=0.5, label='Pareto front')
        capped = (sweep.get('env') or {}).get('ONEDNN_MAX_CPU_ISA')
        axis.set_title(f'{preset}: {engine}, {sweep.get("cpu", "")}'
                       f'{f", oneDNN capped at {capped}" if capped else ""}', fontsize=9)
        axis.set_xlabel('full cycle, median ms (bar: to p95)')
        axis.set_ylabel('validation mIoU, %')
        axis.grid(alpha=0.3)
        axis.legend(fontsize=7, loc='lower right')
    figure.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(out, dpi=120)
    plt.close(figure)


def format_table(sweep: Mapping[str, Any], ious: Mapping[str, Any], engine: str,
                 within: float) -> str:
    """Per preset the variants by latency: GFLOP, median / p95 ms, mIoU, on the front."""
    lines = []
    for preset in sweep['presets']:
        rows = points(sweep, ious, preset, engine)
        if not rows:
            continue
        front = pareto_front(rows)
        lines += [f'{preset} ({engine}):', '| variant | GFLOP | median ms | p95 ms | mIoU % | '
                  'Pareto |', '|---|---|---|---|---|---|']
        lines += [f'| {r["variant"]} | {r["gflop"]:.3f} | {r["median_ms"]:.2f} | '
                  f'{r["p95_ms"]:.2f} | {100 * r["miou"]:.2f} | '
                  f'{"yes" if r["variant"] in front else ""} |' for r in rows]
        chosen = fastest_within(rows, within)
        lines.append(f'fastest within {within:g} IoU points of {BASELINE} per class: '
                     f'{chosen or "none (or no " + BASELINE + " row)"}')
        trainings = retrainings(ious, preset)
        if trainings:
            floor = training_floor(trainings)
            spread = ', '.join(
                f'{c} {100 * floor[c]:.1f}-{100 * max(t["classes"][c] for t in trainings):.1f}'
                for c in sorted(set(floor) - {'miou'}))
            lines.append(f'{BASELINE} trained {len(trainings)} times ('
                         f'{", ".join(t["variant"] for t in trainings)}): {spread}')
            lines.append(f'fastest at or above the lowest of those per class: '
                         f'{fastest_above(rows, floor) or "none"}')
        missing = sorted(set(sweep[preset]['variants']) - {r['variant'] for r in rows})
        if missing:
            lines.append(f'no IoU (or no {engine} latency) yet: {", ".join(missing)}')
        lines.append('')
    return '\n'.join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('sweep', help='the JSON of tools/sweep_latency.py')
    parser.add_argument('ious', help='validation IoUs per variant (JSON or CSV)')
    parser.add_argument('--engine', default='openvino', help='whose latency (default %(default)s)')
    parser.add_argument('--within', type=float, default=0.5,
                        help='IoU points of today allowed per class (default %(default)s)')
    parser.add_argument('--out', default='pareto.png', help='the PNG (default %(default)s)')
    args = parser.parse_args(argv)
    sweep = json.loads(Path(args.sweep).read_text())
    ious = read_ious(args.ious)
    print(format_table(sweep, ious, args.engine, args.within))
    draw(sweep, ious, args.engine, Path(args.out))
    print(f'wrote {args.out}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
