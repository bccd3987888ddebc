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
                                   check_writable_file, data_help, DATA_RULES, source_options)
from volmap_ros.config import load_preset
from volmap_ros.data import LabelledFrame, open_source
from volmap_ros.learning.evaluation import (ablation_table, DEFAULT_TEST_DATA, evaluate_frames,
                                            Evaluation, latency_line, scored_truth,
                                            TABLE5_SENSOR_SETS)
from volmap_ros.pipeline import SegmentationResult, VolMapPipeline


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_data_arguments(parser)
    parser.add_argument('--data', action='append', metavar='SPEC',
                        help=data_help(f'frames to evaluate (default {DEFAULT_TEST_DATA}, '
                                       'held out)'))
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
    from volmap_ros.model import load_weights

    check_arguments(args, {**DATA_RULES, 'max_frames': 'natural', 'bev_frame': 'natural'})
    check_writable_file('--json', args.json)
    check_writable_file('--bev', args.bev)
    config = load_preset(args.preset)
    set_threads(args.threads)
    model, _checkpoint, weights = load_weights(config, args.weights)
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
    pipelines = {names: VolMapPipeline.from_model(config.with_sensors(names), model)
                 for names in sets}
    specs = args.data or [DEFAULT_TEST_DATA]
    options = dataclasses.replace(source_options(args), salvage=args.salvage)
    damage: list[str] = []

    bev_frame: dict[str, Any] = {}

    def keep_bev(number: int, names: tuple[str, ...], frame: LabelledFrame,
                 result: SegmentationResult) -> None:
        if args.bev and number == args.bev_frame and names == main_set:
            bev_frame.update(frame=frame, result=result)

    start = time.perf_counter()
    results: dict[tuple[str, ...], Evaluation] = {}
    offset = 0
    for spec in specs:
        source = open_source(spec, config, options)
        frames = _limited(source, args.max_frames)

        def shifted(number, names, frame, result, offset=offset):
            keep_bev(number + offset, names, frame, result)

        part = evaluate_frames(pipelines, frames, config, on_frame=shifted, progress=True)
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
        if args.ablation:
            document['ablation'] = {'+'.join(k): v.to_dict(names) for k, v in results.items()}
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
        from volmap_ros.viz import save_bev
        frame, result = bev_frame['frame'], bev_frame['result']
        save_bev(args.bev, frame.points.xyz, result.labels, scored_truth(frame, result),
                 config.grid, names, title=f'{frame.name} ({" + ".join(main_set)})')
        print(f'wrote {args.bev}')
    if damage:
        print(f'volmap evaluate: salvaged: scored the {main.frames} frames that could be read; '
              f'{"; ".join(damage)}', file=sys.stderr)
        return 3
    return 0
