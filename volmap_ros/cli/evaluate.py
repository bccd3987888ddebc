"""``volmap evaluate``: per-class IoU on the raw points, confusion matrix, sensor ablation, BEV.

The options become an :class:`~volmap_ros.learning.evaluation.EvaluateOptions`;
:func:`~volmap_ros.learning.evaluation.evaluate` scores them (see that module for how points are
scored), and this command prints the tables and writes the JSON and the pictures.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
from pathlib import Path
import sys

from volmap_ros.cli.common import (add_data_arguments, ArgumentError, check_arguments,
                                   check_output_rule, check_writable_file, data_help, DATA_RULES,
                                   file_inputs, resolve_preset, source_options, spec_inputs)
from volmap_ros.cli.output import write_text
from volmap_ros.config import apply_overrides, load_preset, VolMapConfig
from volmap_ros.learning.evaluation import (ablation_table, DEFAULT_TEST_DATA, evaluate,
                                            EvaluateOptions, EvaluationReport, latency_line,
                                            ORACLES, scored_truth)
from volmap_ros.learning.training import SamplesSeen
from volmap_ros.progress import print_summary


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_data_arguments(parser)
    parser.add_argument('--data', action='append', metavar='SPEC',
                        help=data_help(f'frames to evaluate (default {DEFAULT_TEST_DATA}, '
                                       'held out)'))
    from volmap_ros.peers import PEERS

    parser.add_argument('--model', choices=('volmap', 'geometric', *PEERS), default='volmap',
                        help='volmap: the network (--weights); geometric: the no-learning '
                             'floor of volmap_ros.geometric (ground, BEV clusters, box sizes); '
                             'squeezeseg, pointnet2: the peers of the paper (--weights, default '
                             'the shipped weights/<kind>_<preset>.pt)')
    parser.add_argument('--oracle', choices=ORACLES, default='',
                        help='score an oracle instead of a model: cell paints every point with '
                             "its cell's TRUE majority class (the ceiling of VolMapNet's one "
                             'class per cell); positions, with --model squeezeseg|pointnet2, '
                             "gives every output position of the peer's layout (range-image "
                             'pixel, sampled point) its TRUE target and back-projects it as the '
                             'peer does (the ceiling of that layout)')
    parser.add_argument('--backend', default=None,
                        help="inference engine (default: the preset's model.backend); the "
                             'IoU of the fp32 engines agrees')
    parser.add_argument('--ground-filter', type=float, metavar='M',
                        help="model.ground_filter for this run (default: the preset's; 0 off)")
    parser.add_argument('--weights', default='',
                        help='checkpoint (default: the weights shipped for the preset)')
    parser.add_argument('--sensors', default='',
                        help='evaluate with only these LiDARs, comma separated (S1,S5)')
    parser.add_argument('--ablation', action='store_true',
                        help="also run the paper's Table 5 ablation (S5, S1, S1+S5, all)")
    parser.add_argument('--json', metavar='FILE', help='write the result as JSON')
    parser.add_argument('--bev', metavar='PNG',
                        help="write a bird's-eye view of prediction vs ground truth")
    parser.add_argument('--bev-frame', type=int, default=0,
                        help='which frame (0-based) --bev draws (default 0)')
    parser.add_argument('--confusion-png', metavar='PNG',
                        help='write the confusion matrix (all sensors of --sensors) as a picture')
    parser.add_argument('--iou-by-range-png', metavar='PNG',
                        help='write the IoU of --range-class per 10 m range bin as a bar chart, '
                             'and its numbers beside it (PNG with .json)')
    parser.add_argument('--range-class', default='car',
                        help='the class --iou-by-range-png draws (default car)')
    parser.add_argument('--max-frames', type=int, default=0,
                        help='stop after this many frames (0 = all)')
    parser.add_argument('--salvage', action='store_true',
                        help='bag sources: score the frames that can be read of a damaged bag '
                             '(exit status 3, naming the damage) instead of failing')


def rig_config(args: argparse.Namespace, specs: list[str]) -> VolMapConfig:
    """The preset (``--preset``, else from the data) with ``--ground-filter`` and
    ``--backend``."""
    config = load_preset(resolve_preset(args, specs))
    if args.ground_filter is not None:
        config = apply_overrides(config, [f'model.ground_filter:={args.ground_filter}'])
    if args.backend:
        config = apply_overrides(config, [f'model.backend:={args.backend}'])
    return config


def evaluate_options(args: argparse.Namespace, specs: list[str]) -> EvaluateOptions:
    """The parsed options as :class:`EvaluateOptions`."""
    return EvaluateOptions(
        data=tuple(specs), model=args.model, weights=args.weights,
        sensors=tuple(s.strip() for s in args.sensors.split(',') if s.strip()),
        ablation=args.ablation, max_frames=args.max_frames,
        bev_frame=args.bev_frame if args.bev else None, by_range=bool(args.iou_by_range_png),
        source=dataclasses.replace(source_options(args), salvage=args.salvage),
        oracle=args.oracle)


def run(args: argparse.Namespace) -> int:
    from volmap_ros.inference import set_threads

    check_arguments(args, {**DATA_RULES, 'max_frames': 'natural', 'bev_frame': 'natural'})
    check_writable_file('--json', args.json)
    check_writable_file('--bev', args.bev)
    specs = args.data or [DEFAULT_TEST_DATA]
    range_png = args.iou_by_range_png
    check_output_rule(
        {'--json': args.json, '--bev': args.bev, '--confusion-png': args.confusion_png,
         '--iou-by-range-png': [range_png, range_png and str(Path(range_png).with_suffix(
             '.json'))]},
        spec_inputs('--data', specs) + file_inputs(weights=args.weights, preset=args.preset))
    config = rig_config(args, specs)
    if args.iou_by_range_png and args.range_class not in config.class_names:
        raise ArgumentError(f'--range-class {args.range_class!r} is not a class of '
                            f'{list(config.class_names)}')
    set_threads(args.threads)
    report = evaluate(config, evaluate_options(args, specs))
    budget = samples_seen_of(report.weights)
    print_report(report, budget)
    if args.json:
        document = report.document()
        if budget is not None:
            document.update(budget.to_dict())
        write_text(args.json, json.dumps(document, indent=2) + '\n')
    if args.bev and report.bev is None:
        print(f'no frame {args.bev_frame} to draw (only {report.main.frames} frames)',
              file=sys.stderr)
        return 1
    write_pictures(args, report)
    if report.damage:
        print(f'volmap evaluate: salvaged: scored the {report.main.frames} frames that could be '
              f'read; {"; ".join(report.damage)}', file=sys.stderr)
        return 3
    print_summary('evaluate', report.main.frames, 'frames', report.elapsed_s,
                  f'{len(report.results)} sensor set(s), {report.main.confusion.points} points')
    return 0


def samples_seen_of(weights: str) -> SamplesSeen | None:
    """The training samples the evaluated checkpoint records (unknown for older files); None
    for what is not a checkpoint (the geometric floor, an oracle)."""
    from volmap_ros.model import load_checkpoint

    if not Path(weights).is_file():
        return None
    return SamplesSeen.of(load_checkpoint(weights))


def print_report(report: EvaluationReport, budget: SamplesSeen | None = None) -> None:
    """What was scored (with the checkpoint's ``budget`` of training samples), the confusion
    table, the latency and the ablation table."""
    main, names = report.main, report.config.class_names
    print(f'weights {report.weights}; data {", ".join(report.options.data)}; sensors '
          f'{" + ".join(report.main_set)}; {main.frames} frames, {main.confusion.points} points '
          f'in the ROI, {report.elapsed_s:.0f} s')
    if budget is not None:
        print(f'training samples seen: {budget.text()}'
              + (f' ({budget.source})' if budget.source else ''))
    print(main.confusion.table(names))
    print(latency_line(main))
    if report.options.ablation:
        print('\nsensor ablation (IoU % on the points the used LiDARs see):')
        print(ablation_table(report.results, names))


def write_pictures(args: argparse.Namespace, report: EvaluationReport) -> None:
    """``--bev``, ``--confusion-png`` and ``--iou-by-range-png`` (with its numbers)."""
    main, names, config = report.main, report.config.class_names, report.config
    specs = ', '.join(report.options.data)
    weights = Path(report.weights).name
    if args.bev:
        from volmap_ros.viz import bev_title, save_bev
        frame, result = report.bev
        save_bev(args.bev, frame.points.xyz, result.labels, scored_truth(frame, result),
                 config.grid, names, title=bev_title(specs, frame.name, report.weights,
                                                     ' + '.join(report.main_set)))
        print(f'wrote {args.bev}')
    if args.confusion_png:
        from volmap_ros.viz import save_confusion_png
        save_confusion_png(args.confusion_png, main.confusion.matrix, names,
                           title=f'{specs}: {main.frames} frames, '
                                 f'{main.confusion.points:,} points; weights {weights}')
        print(f'wrote {args.confusion_png}')
    if report.by_range is not None:
        from volmap_ros.viz import save_range_iou_png
        bins = report.by_range.to_dict()
        png = Path(args.iou_by_range_png)
        save_range_iou_png(png, bins, args.range_class,
                           title=f'{args.range_class} IoU by range: {specs}, '
                                 f'{main.frames} frames; weights {weights}')
        numbers = png.with_suffix('.json')
        numbers.write_text(json.dumps({'class': args.range_class,
                                       'bin_m': report.by_range.bin_m,
                                       'weights': report.weights,
                                       'data': list(report.options.data),
                                       'frames': main.frames, 'bins': bins}, indent=2) + '\n')
        print(f'wrote {png} and {numbers}')
