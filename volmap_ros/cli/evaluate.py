"""``volmap evaluate``: per-class IoU on the raw points, confusion matrix, sensor ablation, BEV.

See :mod:`volmap_ros.learning.evaluation` for how points are scored.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
from pathlib import Path
import sys
import time
from typing import Any, Iterable

from volmap_ros.cli.common import (add_data_arguments, ArgumentError, check_arguments,
                                   check_writable_file, data_help, DATA_RULES, resolve_preset,
                                   source_options)
from volmap_ros.config import apply_overrides, load_preset
from volmap_ros.data import LabelledFrame, open_source
from volmap_ros.learning.evaluation import (ablation_table, DEFAULT_TEST_DATA, evaluate_frames,
                                            Evaluation, latency_line, scored_truth,
                                            TABLE5_SENSOR_SETS)
from volmap_ros.pipeline import SegmentationResult, VolMapPipeline
from volmap_ros.progress import print_summary, show_progress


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


def _limited(frames: Iterable[LabelledFrame], count: int) -> Iterable[LabelledFrame]:
    for number, frame in enumerate(frames):
        if count and number >= count:
            return
        yield frame


def run(args: argparse.Namespace) -> int:
    from volmap_ros.inference import set_threads
    from volmap_ros.peers import load_network_weights

    check_arguments(args, {**DATA_RULES, 'max_frames': 'natural', 'bev_frame': 'natural'})
    check_writable_file('--json', args.json)
    check_writable_file('--bev', args.bev)
    specs = args.data or [DEFAULT_TEST_DATA]
    config = load_preset(resolve_preset(args, specs))
    if args.ground_filter is not None:
        config = apply_overrides(config, [f'model.ground_filter:={args.ground_filter}'])
    set_threads(args.threads)
    geometric = args.model == 'geometric'
    if geometric:
        model, weights = None, 'geometric'
    else:
        model, _checkpoint, weights = load_network_weights(config, args.model, args.weights)
    subset = tuple(s.strip() for s in args.sensors.split(',') if s.strip())
    for name in subset:
        config.sensor(name)  # ConfigError naming the unknown sensor
    main_set = subset or config.sensor_names
    sets = [main_set]
    if args.ablation:
        table5 = [s for s in TABLE5_SENSOR_SETS if all(n in config.sensor_names for n in s)]
        if not table5:
            table5 = [(name,) for name in config.sensor_names] + [config.sensor_names]
        sets += [s for s in table5 if s not in sets]
    if geometric:
        from volmap_ros.geometric import GeometricPipeline
        pipelines = {names: GeometricPipeline(config.with_sensors(names)) for names in sets}
    elif args.model != 'volmap':
        from volmap_ros.peers.pipeline import PeerPipeline
        backend = config.model.backend if config.model.backend in ('auto', 'openvino') else 'eager'
        pipelines = {names: PeerPipeline(config.with_sensors(names), model, backend)
                     for names in sets}
    else:
        pipelines = {names: VolMapPipeline.from_model(config.with_sensors(names), model)
                     for names in sets}
    options = dataclasses.replace(source_options(args), salvage=args.salvage)
    damage: list[str] = []

    bev_frame: dict[str, Any] = {}
    by_range = None
    if args.iou_by_range_png:
        from volmap_ros.range_metrics import RangeIoU
        if args.range_class not in config.class_names:
            print(f'volmap evaluate: --range-class {args.range_class!r} is not a class of '
                  f'{list(config.class_names)}', file=sys.stderr)
            return 2
        by_range = RangeIoU(config.class_names, config.grid)

    def keep_bev(number: int, names: tuple[str, ...], frame: LabelledFrame,
                 result: SegmentationResult) -> None:
        if names != main_set:
            return
        if args.bev and number == args.bev_frame:
            bev_frame.update(frame=frame, result=result)
        if by_range is not None:
            by_range.update(frame.points.xyz, scored_truth(frame, result), result.labels)

    start = time.perf_counter()
    results: dict[tuple[str, ...], Evaluation] = {}
    offset = 0
    for spec in specs:
        source = open_source(spec, config, options)
        frames = _limited(source, args.max_frames)

        def shifted(number, names, frame, result, offset=offset):
            keep_bev(number + offset, names, frame, result)

        part = evaluate_frames(pipelines, frames, config, on_frame=shifted,
                               progress=show_progress())
        for names, evaluation in part.items():
            if names in results:
                results[names].confusion.merge(evaluation.confusion)
                results[names].frames += evaluation.frames
                for stage, values in evaluation.timings_ms.items():
                    results[names].timings_ms.setdefault(stage, []).extend(values)
            else:
                results[names] = evaluation
        offset += part[main_set].frames
        damage.extend(getattr(source, 'damage', ()))
    elapsed = time.perf_counter() - start

    main = results[main_set]
    if not main.frames:
        raise ArgumentError(f'no frame scored: the data {", ".join(specs)} gave no frames')
    names = config.class_names
    print(f'weights {weights}; data {", ".join(specs)}; sensors {" + ".join(main_set)}; '
          f'{main.frames} frames, {main.confusion.points} points in the ROI, {elapsed:.0f} s')
    print(main.confusion.table(names))
    print(latency_line(main))
    if args.ablation:
        print('\nsensor ablation (IoU % on the points the used LiDARs see):')
        print(ablation_table(results, names))
    if args.json:
        document = main.to_dict(names)
        document['weights'] = str(weights)
        document['data'] = list(specs)
        document['ground_filter'] = config.model.ground_filter
        if args.ablation:
            document['ablation'] = {'+'.join(k): v.to_dict(names) for k, v in results.items()}
        if by_range is not None:
            document['iou_by_range'] = by_range.to_dict()
        target = Path(args.json)
        target.parent.mkdir(parents=True, exist_ok=True)
        partial = target.with_name(f'.{target.name}.partial')
        partial.write_text(json.dumps(document, indent=2) + '\n')
        os.replace(partial, target)  # a full disk leaves the old file, not half a document
        print(f'wrote {args.json}')
    if args.bev:
        if not bev_frame:
            print(f'no frame {args.bev_frame} to draw (only {main.frames} frames)',
                  file=sys.stderr)
            return 1
        from volmap_ros.viz import bev_title, save_bev
        frame, result = bev_frame['frame'], bev_frame['result']
        save_bev(args.bev, frame.points.xyz, result.labels, scored_truth(frame, result),
                 config.grid, names, title=bev_title(', '.join(specs), frame.name, weights,
                                                     ' + '.join(main_set)))
        print(f'wrote {args.bev}')
    if args.confusion_png:
        from volmap_ros.viz import save_confusion_png
        save_confusion_png(args.confusion_png, main.confusion.matrix, names,
                           title=f'{", ".join(specs)}: {main.frames} frames, '
                                 f'{main.confusion.points:,} points; weights {Path(weights).name}')
        print(f'wrote {args.confusion_png}')
    if by_range is not None:
        from volmap_ros.viz import save_range_iou_png
        bins = by_range.to_dict()
        png = Path(args.iou_by_range_png)
        save_range_iou_png(png, bins, args.range_class,
                           title=f'{args.range_class} IoU by range: {", ".join(specs)}, '
                                 f'{main.frames} frames; weights {Path(weights).name}')
        numbers = png.with_suffix('.json')
        numbers.write_text(json.dumps({'class': args.range_class, 'bin_m': by_range.bin_m,
                                       'weights': str(weights), 'data': list(specs),
                                       'frames': main.frames, 'bins': bins}, indent=2) + '\n')
        print(f'wrote {png} and {numbers}')
    if damage:
        print(f'volmap evaluate: salvaged: scored the {main.frames} frames that could be read; '
              f'{"; ".join(damage)}', file=sys.stderr)
        return 3
    print_summary('evaluate', main.frames, 'frames', elapsed,
                  f'{len(sets)} sensor set(s), {main.confusion.points} points')
    return 0
