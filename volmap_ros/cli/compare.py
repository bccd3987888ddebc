"""``volmap compare``: VolMap against its peers (and the geometric floor) in one table.

Trains nothing: it takes checkpoints (``--checkpoint NAME=PATH``, the kind read from the file;
default the shipped ``weights/<preset>.pt`` and ``weights/<kind>_<preset>.pt`` that exist),
data sources (``--data``, the usual specs) and the engines to time, and prints (and writes with
``--json`` / ``--markdown``) the per-class IoU on raw points per model and per source (with the
training samples each checkpoint records, and their ratio to VolMap's), the
full-cycle latency per model and engine (interleaved, median, p95, ratio to VolMap's fp32 row on
the same engine; VolMap's OpenVINO rows at each ``--precisions`` value, default fp32 and the
node's ``auto``) and the paper's KITTI numbers as a block of their own. See
:mod:`volmap_ros.learning.comparison`.
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import sys
from typing import Any, Sequence

from volmap_ros.cli.common import (add_data_arguments, ArgumentError, check_arguments,
                                   check_output_rule, check_readable_file, check_writable_file,
                                   data_help, DATA_RULES, file_inputs, peer_options,
                                   resolve_preset, source_options, spec_inputs)
from volmap_ros.cli.output import write_text
from volmap_ros.config import apply_overrides, load_preset, PRECISIONS, VolMapConfig
from volmap_ros.learning.bench import SOURCES
from volmap_ros.learning.comparison import (comparison_document, Contender, format_markdown,
                                            format_text, GEOMETRIC, score, time_contenders)
from volmap_ros.learning.evaluation import DEFAULT_TEST_DATA
from volmap_ros.progress import print_summary

ENGINES = ('eager', 'openvino')
PRECISIONS_TIMED = ('fp32', 'auto')


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_data_arguments(parser)
    parser.add_argument('--checkpoint', action='append', default=[], metavar='[NAME=]PATH',
                        help='a model to compare (any kind: volmap, squeezeseg, pointnet2; the '
                             'row is NAME, default its kind); repeatable; default: the shipped '
                             'weights of the preset that exist')
    parser.add_argument('--peer-option', action='append', default=[], metavar='NAME:KEY=VALUE',
                        help="a field of row NAME's peer config at inference, the value as "
                             "YAML (e.g. 'squeezeseg (no CRF):crf=false' with --checkpoint "
                             "'squeezeseg (no CRF)=PATH': the same weights without the CRF); "
                             'repeatable')
    parser.add_argument('--data', action='append', metavar='SPEC',
                        help=data_help(f'frames to score, one table per source (default '
                                       f'{DEFAULT_TEST_DATA}, held out)'))
    parser.add_argument('--max-frames', type=int, default=0,
                        help='frames per source (0 = all)')
    parser.add_argument('--no-geometric', action='store_true',
                        help='leave out the geometric floor row')
    parser.add_argument('--ground-filter', type=float, metavar='M',
                        help="model.ground_filter for every model (default: the preset's)")
    parser.add_argument('--engines', default=','.join(ENGINES),
                        help='engines to time, comma separated (eager, openvino; default '
                             '%(default)s); a model that cannot run on one says so')
    parser.add_argument('--precisions', default=','.join(PRECISIONS_TIMED),
                        help="model.precision values for VolMap's OpenVINO rows, comma "
                             "separated (auto: the node's default, decided on the check "
                             'frames beside the checkpoint; fp32, bf16, int8; default '
                             '%(default)s); the peers and eager PyTorch run fp32')
    parser.add_argument('--cycles', type=int, default=50,
                        help='timed cycles per model and engine (default %(default)s)')
    parser.add_argument('--warmup', type=int, default=5, help='untimed cycles first')
    parser.add_argument('--pause-ms', type=float, default=50.0,
                        help='untimed pause before each timed call, so that the previous '
                             "engine's threads stop spinning (default %(default)s)")
    parser.add_argument('--timing-source', choices=SOURCES,
                        default='synthetic',
                        help="clouds of the latency cycles, as volmap bench's --source "
                             '(default %(default)s: full-rate sensor messages)')
    parser.add_argument('--timing-frames', type=int, default=5,
                        help='distinct timing frames, used in turn (default %(default)s)')
    parser.add_argument('--real-data', default=None,
                        help='folder of the real scans of --timing-source real')
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--json', metavar='FILE', help='write the table as JSON')
    parser.add_argument('--markdown', metavar='FILE', help='write the table as Markdown')


def parse_choices(flag: str, text: str, choices: Sequence[str]) -> list[str]:
    """A comma-separated ``flag`` value -> its entries in order, each once; ArgumentError
    where one is not among ``choices`` or none is given."""
    entries = [e.strip() for e in text.split(',') if e.strip()]
    bad = [e for e in entries if e not in choices]
    if not entries or bad:
        raise ArgumentError(f'{flag} {text!r}: choose from {", ".join(choices)}')
    return list(dict.fromkeys(entries))


def default_checkpoints(config: VolMapConfig) -> list[str]:
    """``KIND=PATH`` of the shipped weights of the preset that exist (VolMapNet first)."""
    from volmap_ros.model import shipped_weights_path
    from volmap_ros.peers import MODEL_KINDS

    found = []
    for kind in MODEL_KINDS:
        path = shipped_weights_path(config.model.preset, kind)
        if path.is_file():
            found.append(f'{kind}={path}')
    return found


def row_options(entries: list[str]) -> dict[str, dict[str, Any]]:
    """``--peer-option NAME:KEY=VALUE`` entries -> {row name: {key: value}}."""
    grouped: dict[str, list[str]] = {}
    for entry in entries:
        target, equals, value = entry.partition('=')
        name, sep, key = target.rpartition(':')  # a row name may hold ':', the value too
        if not (sep and name and equals):
            raise ArgumentError(f'--peer-option {entry!r}: expected NAME:KEY=VALUE')
        grouped.setdefault(name, []).append(f'{key}={value}')
    return {name: peer_options(items, f'--peer-option {name}:') for name, items in grouped.items()}


def load_contenders(entries: list[str], config: VolMapConfig, geometric: bool,
                    options: dict[str, dict[str, Any]] | None = None) -> list[Contender]:
    """``[NAME=]PATH`` entries -> contenders, each checked to fit the rig; names unique;
    ``options`` {row name: peer config fields} change a row's network at inference."""
    from volmap_ros.learning.training import SamplesSeen
    from volmap_ros.model import checkpoint_kind, load_checkpoint
    from volmap_ros.peers import check_network_fits, network_from_checkpoint, network_with_options

    options = options or {}
    contenders = []
    for entry in entries:
        name, sep, path = entry.partition('=')
        if not sep:
            name, path = '', entry
        check_readable_file('--checkpoint', path)
        checkpoint = load_checkpoint(path)
        row = name or checkpoint_kind(checkpoint)
        model = (network_with_options(checkpoint, options[row], path) if row in options
                 else network_from_checkpoint(checkpoint, path))
        check_network_fits(model, checkpoint, config, path)
        kind = checkpoint_kind(checkpoint)
        contenders.append(Contender(row, kind, model, str(path), SamplesSeen.of(checkpoint)))
    names = [c.name for c in contenders]
    unused = sorted(set(options) - set(names))
    if unused:
        raise ArgumentError(f'--peer-option: no --checkpoint row named {unused}; the rows are '
                            f'{names}')
    doubles = sorted({n for n in names if names.count(n) > 1})
    if doubles:
        raise ArgumentError(f'--checkpoint: the row name(s) {doubles} come twice; name them '
                            '(NAME=PATH)')
    if geometric:
        contenders.append(Contender(GEOMETRIC, GEOMETRIC, None))
    return contenders


def _log(text: str) -> None:
    print(text, file=sys.stderr, flush=True)


def run(args: argparse.Namespace) -> int:
    import time

    from volmap_ros.data import open_source
    from volmap_ros.inference import set_threads
    from volmap_ros.learning.bench import make_frames

    check_arguments(args, {**DATA_RULES, 'max_frames': 'natural', 'cycles': 'count',
                           'warmup': 'natural', 'timing_frames': 'count',
                           'pause_ms': 'non_negative'})
    check_writable_file('--json', args.json)
    check_writable_file('--markdown', args.markdown)
    engines = parse_choices('--engines', args.engines, ENGINES)
    precisions = parse_choices('--precisions', args.precisions, PRECISIONS)
    specs = args.data or [DEFAULT_TEST_DATA]
    check_output_rule({'--json': args.json, '--markdown': args.markdown},
                      spec_inputs('--data', specs) + file_inputs(
                          checkpoint=[e.partition('=')[2] or e for e in args.checkpoint],
                          preset=args.preset,
                          real_data=args.real_data if args.timing_source == 'real' else None))
    config = load_preset(resolve_preset(args, specs))
    if args.ground_filter is not None:
        config = apply_overrides(config, [f'model.ground_filter:={args.ground_filter}'])
    threads = set_threads(args.threads)
    entries = args.checkpoint or default_checkpoints(config)
    contenders = load_contenders(entries, config, not args.no_geometric,
                                 row_options(args.peer_option))
    if not any(c.model is not None for c in contenders):
        raise ArgumentError(f'no checkpoint to compare: none shipped for {args.preset}; pass '
                            '--checkpoint')
    started = time.perf_counter()
    sources: dict[str, Any] = {}
    options = source_options(args)
    for spec in specs:
        source = open_source(spec, config, options)
        frames = list(itertools.islice(source, args.max_frames or None))
        if not frames:
            raise ArgumentError(f'--data {spec}: no frames')
        sources[spec] = frames
    scores = score(contenders, sources, config, progress=_log)
    inputs = make_frames(config, args.timing_source, args.timing_frames, args.seed,
                         args.real_data)
    latency = time_contenders(contenders, config, inputs, engines, args.cycles, args.warmup,
                              pause_s=args.pause_ms / 1000.0, progress=_log,
                              precisions=precisions)
    meta = {'data': list(specs), 'engines': engines, 'precisions': precisions,
            'cycles': args.cycles, 'warmup': args.warmup, 'pause_ms': args.pause_ms,
            'timing_source': args.timing_source,
            'timing_frames': args.timing_frames, 'threads': threads,
            'load_average': list(os.getloadavg()),
            'command': 'volmap compare ' + ' '.join(sys.argv[2:])
            if sys.argv[1:2] == ['compare'] else None}
    document = comparison_document(config, contenders, scores, latency, meta)
    print(format_text(document))
    if args.json:
        write_text(args.json, json.dumps(document, indent=2) + '\n')
    if args.markdown:
        write_text(args.markdown, format_markdown(document))
    print_summary('compare', len(contenders), 'models', time.perf_counter() - started,
                  f'{len(specs)} source(s), {len(engines)} engine(s), {args.cycles} cycles')
    return 0
