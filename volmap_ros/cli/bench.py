"""``volmap bench``: the segmentation cycle stage by stage, against the paper and this CPU's peak.

The options become a :class:`~volmap_ros.learning.bench.BenchOptions` (the flags are its field
names); :mod:`volmap_ros.learning.bench` runs it (what is measured, and how, is said there), and
this command prints the table and writes the JSON (``--json FILE``).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
from pathlib import Path
import sys
from typing import Any, Sequence

from volmap_ros.benchmark import BenchError
from volmap_ros.cli.common import check_output_rule, file_inputs, spec_inputs
from volmap_ros.data.sources import default_real_data
from volmap_ros.learning.bench import BenchOptions, PAPER_MS, POINT_HEAD, SOURCES, STAGES

DEFAULTS = BenchOptions()
"""The defaults of the flags."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from volmap_ros.config import PRECISIONS
    from volmap_ros.inference import BACKENDS

    parser.add_argument('--presets', default=','.join(DEFAULTS.presets),
                        help='comma-separated presets (names or YAML paths); default: %(default)s')
    parser.add_argument('--cycles', type=int, default=DEFAULTS.cycles,
                        help='measured cycles per preset')
    parser.add_argument('--warmup', type=int, default=DEFAULTS.warmup,
                        help='unmeasured cycles first')
    parser.add_argument('--threads', type=int, default=DEFAULTS.threads,
                        help='threads (0: all cores)')
    parser.add_argument('--backend', default=DEFAULTS.backend, choices=BACKENDS,
                        help='inference engine (auto: the fastest one available)')
    parser.add_argument('--precision', default=DEFAULTS.precision, choices=PRECISIONS,
                        help='model.precision of the OpenVINO engine (auto: the fastest within '
                             'the tolerance of fp32 on the check frames); default: %(default)s')
    parser.add_argument('--compare-precisions', action='store_true',
                        help='also run the full cycle at every precision this CPU has')
    parser.add_argument('--busy-core', action='store_true',
                        help='also run the cycles with a spinning process on another core')
    parser.add_argument('--compare-threads', action='store_true',
                        help='also run the cycle with 1 and with 2 threads in alternating '
                             'blocks, idle and with another process spinning')
    parser.add_argument('--peers', metavar='JSON', action='append', default=[],
                        help='median cycles of the peers: a `volmap compare --json` file, or '
                             '{preset: {peer: ms or {"median_ms": ms}}}; repeatable (one per '
                             'preset); gives ratio_to_best_peer')
    parser.add_argument('--weights', action='append', default=[], metavar='[PRESET=]PATH',
                        help='checkpoint for a preset (or for every preset without PRESET=); '
                             'default: the shipped weights if installed, else random init')
    parser.add_argument('--widths', default=','.join(map(str, DEFAULTS.widths)),
                        help='level widths of the random-init network; default: %(default)s')
    parser.add_argument('--source', choices=SOURCES, default=DEFAULTS.source,
                        help='synthetic full-rate clouds, simulated drives, or (kitti only; the '
                             'cocoon gets synthetic) the real HDL-64 scans of --real-data')
    parser.add_argument('--real-data', default=str(default_real_data()),
                        help='folder of the real frames (default: %(default)s)')
    parser.add_argument('--frames', type=int, default=DEFAULTS.frames,
                        help='distinct frames, used in turn; default: %(default)s')
    parser.add_argument('--seed', type=int, default=DEFAULTS.seed)
    parser.add_argument('--peak-size', type=int, default=DEFAULTS.peak_size,
                        help='N of the N x N x N fp32 matmul that measures the peak')
    parser.add_argument('--compare-backends', action='store_true',
                        help='also time the inference alone with every installed backend')
    parser.add_argument('--iou-check', metavar='SPEC', default=DEFAULTS.iou_check,
                        help='also score fp32 (eager) and --low-precision on these held-out '
                             'frames (e.g. sim:9000-9049:4; needs a checkpoint)')
    parser.add_argument('--low-precision', default=DEFAULTS.low_precision,
                        choices=('openvino-bf16', 'openvino-int8'),
                        help='the reduced precision of --iou-check')
    parser.add_argument('--point-head', choices=POINT_HEAD, default=DEFAULTS.point_head,
                        help='the point head: auto (as the weights have it), on (a seeded '
                             'random-init head where they have none: its cost does not depend '
                             'on its values), off, or both (timed side by side, interleaved)')
    parser.add_argument('--json', metavar='FILE', help='write the results as JSON')
    add_model_argument(parser)


def add_model_argument(parser: argparse.ArgumentParser) -> None:
    """``--model``: VolMapNet (the default, everything above) or a peer network."""
    from volmap_ros.peers import PEERS

    parser.add_argument('--model', choices=('volmap', *PEERS), default=DEFAULTS.model,
                        help='volmap, or a peer of the paper (squeezeseg, pointnet2): its full '
                             'cycle stage by stage (decode, fusion, projection, inference, '
                             'backproject) on eager or openvino; --weights as for volmap '
                             '(default weights/<kind>_<preset>.pt, else random init)')


def parse_weights(entries: Sequence[str], presets: Sequence[str]) -> dict[str, str]:
    """``--weights [PRESET=]PATH`` entries -> {preset: path}; a path without PRESET= serves every
    preset not named."""
    mapping: dict[str, str] = {}
    for entry in entries:
        preset, sep, path = entry.partition('=')
        if sep and preset in presets:
            mapping[preset] = path
        elif sep and not Path(entry).exists():
            raise BenchError(f'--weights {entry!r}: {preset!r} is not one of --presets '
                             f'{list(presets)}')
        else:
            mapping.update({p: entry for p in presets if p not in mapping})
    return mapping


def bench_options(args: argparse.Namespace) -> BenchOptions:
    """The parsed options as :class:`BenchOptions`: every field from the flag of its name, the
    comma-separated ``--presets`` and ``--widths`` and the ``--weights`` entries parsed."""
    presets = tuple(p.strip() for p in args.presets.split(',') if p.strip())
    try:
        widths = tuple(int(w) for w in args.widths.split(','))
    except ValueError:
        raise BenchError(f'--widths: expected integers like 12,24,48,96, got '
                         f'{args.widths!r}') from None
    parsed = {'presets': presets, 'widths': widths,
              'weights': parse_weights(args.weights, presets), 'peers': tuple(args.peers)}
    return BenchOptions(**{f.name: parsed[f.name] if f.name in parsed else getattr(args, f.name)
                           for f in dataclasses.fields(BenchOptions)})


def run(args: argparse.Namespace) -> int:
    from volmap_ros.learning.bench import run_bench, run_peer_bench

    options = bench_options(args)
    check_output_rule({'--json': args.json}, spec_inputs(
        '--iou-check', [options.iou_check] if options.iou_check else []) + file_inputs(
        weights=list(options.weights.values()), peers=list(options.peers),
        presets=list(options.presets),
        real_data=options.real_data if options.source == 'real' else None))
    if options.model != 'volmap':
        results = run_peer_bench(options)
        print(format_peer_table(results))
    else:
        results = run_bench(options)
        results['command'] = ('volmap bench ' + ' '.join(sys.argv[2:])
                              if sys.argv[1:2] == ['bench'] else None)
        print(format_table(results))
    if args.json:
        from volmap_ros.cli.output import write_text

        write_text(args.json, json.dumps(results, indent=2) + '\n')
    return 0


def format_table(results: dict[str, Any]) -> str:
    """The human-readable report of :func:`run_bench`'s results."""
    peaks = ', '.join(f'{d} {v:.0f}' for d, v in results.get('peaks', {}).items())
    lines = [f'volmap bench: {results["threads"]} threads on {results["cpu"]}; fp32 matmul '
             f'peak {results["peak_gflops"]:.0f} GFLOP/s ({results["peak_size"]}^3, best of '
             f'the run; median {results["peak_gflops_median"]:.0f}); peaks {peaks} G(FL)OP/s; '
             f'memcpy {results.get("memcpy_gb_per_s", 0):.1f} GB/s']
    for preset in results['presets']:
        r = results[preset]
        model = r['model']
        what = (f'checkpoint {model["path"]}' if model['source'] == 'checkpoint'
                else 'random-init')
        lines += ['', f'{preset}: grid {r["grid"]}, {r["points"]:.0f} points in '
                  f'{r["sensors"]} clouds ({r["source"]}, {r["frames"]} frames), {what} widths '
                  f'{tuple(model["widths"])}, backend {r["backend"]}, {r["cycles"]} cycles after '
                  f'{r["warmup"]} warm-up',
                  f'  {"stage":<12}{"median ms":>10}{"p95 ms":>9}']
        for stage in STAGES:
            s = r['stages'][stage]
            lines.append(f'  {stage:<12}{s["median_ms"]:10.2f}{s["p95_ms"]:9.2f}')
        t = r['total']
        paper = PAPER_MS.get(preset)
        versus = f'   paper: {paper} ms (model alone)' if paper else ''
        lines.append(f'  {"total":<12}{t["median_ms"]:10.2f}{t["p95_ms"]:9.2f}{versus}')
        shares = ', '.join(f'{100 * v:.0f} % of {d}' for d, v in r['peak_shares'].items())
        lines.append(f'  inference {r["gflop"]:.3f} GFLOP/frame at {r["gflops"]:.0f} GFLOP/s '
                     f'= {shares} matmul peak')
        decision = r.get('precision_decision')
        if decision:
            lines.append(f'  precision {decision["precision"]} ({decision["requested"]}): '
                         f'{decision["reason"]}')
        point = r['point_stages']
        lines.append(f'  point stages {point["median_ms"]:.2f} ms; memory floor '
                     f'{point["memory_floor_ms"]:.3f} ms')
        busy = r.get('busy_core')
        if busy:
            lines.append(f'  other core busy: total {busy["total"]["median_ms"]:.2f} / '
                         f'{busy["total"]["p95_ms"]:.2f} ms = {busy["ratio_to_idle"]:.2f} x idle')
        for count, entry in (r.get('threads') or {}).items():
            lines.append(f'  {count} thread(s), {entry["backend"]}: total idle '
                         f'{entry["idle"]["median_ms"]:.2f} / {entry["idle"]["p95_ms"]:.2f} ms, '
                         f'other core busy {entry["busy"]["median_ms"]:.2f} / '
                         f'{entry["busy"]["p95_ms"]:.2f} ms')
        for name, entry in (r.get('precisions') or {}).items():
            lines.append(f'  at {name:<5} total {entry["total"]["median_ms"]:6.2f} ms, '
                         f'inference {entry["stages"]["inference"]["median_ms"]:5.2f} ms, '
                         f'{entry["gflops"]:4.0f} GFLOP/s')
        if r.get('ratio_to_best_peer') is not None:
            lines.append(f'  best peer {r["best_peer"]}: ratio {r["ratio_to_best_peer"]:.2f}')
        if r.get('backends'):
            lines.append('  inference alone (interleaved): median ms, share of the peak')
            for name, t in r['backends'].items():
                share = t['gflops'] / results['peak_gflops']
                lines.append(f'    {name:<16}{t["median_ms"]:7.2f} ms  p95 {t["p95_ms"]:6.2f}  '
                             f'{t["gflops"]:5.0f} GFLOP/s  {100 * share:3.0f} %')
        head = r.get('point_head')
        if head:
            on, off = head['on'], head['off']
            cost = on['stages']['point_head']['median_ms']
            before = sum(off['stages'][k]['median_ms'] for k in ('backproject', 'ground_filter'))
            lines.append(f'  point head on / off (interleaved): total '
                         f'{on["total"]["median_ms"]:.2f} / {off["total"]["median_ms"]:.2f} ms '
                         f'({head["added_ms"]:+.2f} ms); '
                         f'point_head {cost:.2f} ms in place of backproject + ground_filter '
                         f'{before:.2f} ms')
        check = r.get('precision_check')
        if check:
            fp32, low = (check[k]['miou_objects'] for k in ('fp32', 'low_precision'))
            lines.append(f'  IoU on {check["data"]} ({check["frames"]} frames): mIoU objects '
                         f'fp32 {100 * (fp32 or 0):.2f} %, {check["backend"]} '
                         f'{100 * (low or 0):.2f} %; largest class gap '
                         f'{check["max_class_iou_gap_points"]:.2f} points')
    return '\n'.join(lines)


def format_peer_table(results: dict[str, Any]) -> str:
    """One line per preset: the engine, each stage's median and the cycle's median and p95."""
    lines = []
    for preset in results['presets']:
        row = results[preset]
        stages = ', '.join(f'{name} {s["median_ms"]:.1f}' for name, s in row['stages'].items())
        lines.append(f'{preset}: {results["model"]} on {row["backend"]} ({row["model"]["source"]}'
                     f'); median ms: {stages}; cycle {row["total"]["median_ms"]:.1f} '
                     f'(p95 {row["total"]["p95_ms"]:.1f})')
        if row['fallback']:
            lines.append(f'  (asked for another engine: {row["fallback"]})')
    return '\n'.join(lines)
