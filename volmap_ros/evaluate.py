"""``volmap evaluate``: per-class IoU on the raw points, confusion matrix, sensor ablation, BEV.

Each frame goes through :class:`~volmap_ros.pipeline.VolMapPipeline` exactly as the node runs it;
the predicted cell class is back-projected to every point and compared with the point's ground
truth. Points outside the ROI (and ground truth marked UNLABELLED) are not counted. IoU_c =
TP / (TP + FP + FN) accumulated over all frames.

The sensor ablation (``--sensors S1,S5``, or ``--ablation`` for the paper's Table 5 set) runs the
same model on the same frames with only some LiDARs; IoU then counts the points those LiDARs see.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass, field
import json
import math
from pathlib import Path
import sys
import time
from typing import Any, Callable, Iterable, Mapping, Sequence

import numpy as np

from volmap_ros.config import load_preset, VolMapConfig
from volmap_ros.datasets import (LabelledFrame, open_source, select_sensors, split_by_sensor)
from volmap_ros.metrics import ConfusionMatrix
from volmap_ros.pipeline import SegmentationResult, VolMapPipeline
from volmap_ros.volume import UNLABELLED

DEFAULT_TEST_DATA = 'sim:9000-9049:4'
"""Held-out simulated test drives (seeds 9000+ are never used for training or model choice)."""

TABLE5_SENSOR_SETS = (('S5',), ('S1',), ('S1', 'S5'), ('S1', 'S2', 'S3', 'S4', 'S5'))
"""The paper's Table 5 sensor ablation on the cocoon."""


@dataclass
class Evaluation:
    """Accumulated result over frames.

    Attributes:
        confusion: point-level confusion matrix (K, K + 1).
        sensors: names of the sensors used.
        frames: number of frames seen.
        timings_ms: per pipeline stage, the list of per-frame milliseconds.
    """

    confusion: ConfusionMatrix
    sensors: tuple[str, ...]
    frames: int = 0
    timings_ms: dict[str, list[float]] = field(default_factory=dict)

    def add(self, truth: np.ndarray, result: SegmentationResult) -> None:
        self.confusion.update(truth, result.labels)
        self.frames += 1
        total = 0.0
        for stage, value in result.timings_ms.items():
            self.timings_ms.setdefault(stage, []).append(value)
            total += value
        self.timings_ms.setdefault('total', []).append(total)

    def median_latency_ms(self) -> dict[str, float]:
        """Median milliseconds per stage (and ``total``)."""
        return {stage: float(np.median(values)) for stage, values in self.timings_ms.items()}

    def to_dict(self, class_names: Sequence[str]) -> dict[str, Any]:
        """``{"iou": {class: fraction}, "miou", "points", "frames", ...}`` (JSON-ready).

        IoU is a fraction in [0, 1], None for a class absent from truth and prediction.
        """
        iou = self.confusion.iou()
        miou = self.confusion.miou()
        objects = self.confusion.miou(range(1, len(class_names)))
        return {
            'iou': {name: _number(v) for name, v in zip(class_names, iou)},
            'miou': _number(miou),
            'miou_objects': _number(objects),
            'points': self.confusion.points,
            'frames': self.frames,
            'sensors': list(self.sensors),
            'class_names': list(class_names),
            'points_per_class': {name: int(n) for name, n in
                                 zip(class_names, self.confusion.matrix.sum(axis=1))},
            'confusion': self.confusion.matrix.tolist(),
            'latency_ms': self.median_latency_ms(),
        }


def _number(value: float) -> float | None:
    return None if math.isnan(value) else round(float(value), 6)


def scored_truth(frame: LabelledFrame, result: SegmentationResult) -> np.ndarray:
    """Ground truth (N,) with points outside the ROI set to UNLABELLED (not counted)."""
    if result.labels.shape != frame.labels.shape:
        raise ValueError(f'{frame.name}: {result.labels.shape[0]} segmented points for '
                         f'{frame.labels.shape[0]} labelled points')
    return np.where(result.cell_index >= 0, frame.labels, UNLABELLED).astype(np.uint8)


def segment_frame(pipeline: VolMapPipeline, frame: LabelledFrame) -> SegmentationResult:
    """Run the pipeline on a labelled frame (its points per sensor)."""
    return pipeline.segment(split_by_sensor(frame, pipeline.config))


def evaluate_frames(pipelines: Mapping[tuple[str, ...], VolMapPipeline],
                    frames: Iterable[LabelledFrame], full_config: VolMapConfig,
                    on_frame: Callable[[int, tuple[str, ...], LabelledFrame,
                                        SegmentationResult], None] | None = None,
                    progress: bool = False) -> dict[tuple[str, ...], Evaluation]:
    """Evaluate one or several sensor subsets over the same frames (read once).

    Args:
        pipelines: sensor-name tuple -> pipeline built on ``full_config.with_sensors(names)``.
        frames: labelled frames of the full rig.
        full_config: the rig the frames were made with.
        on_frame: called with (frame number, sensors, frame, result) for each evaluation.
        progress: show a progress bar.
    """
    results = {names: Evaluation(ConfusionMatrix(len(full_config.class_names)), names)
               for names in pipelines}
    iterator: Iterable[LabelledFrame] = frames
    if progress:
        from tqdm import tqdm
        iterator = tqdm(frames, total=len(frames) if hasattr(frames, '__len__') else None,
                        desc='evaluating', unit='frame', dynamic_ncols=True, file=sys.stderr)
    for number, frame in enumerate(iterator):
        for names, pipeline in pipelines.items():
            subset = (frame if names == full_config.sensor_names
                      else select_sensors(frame, full_config, names))
            result = segment_frame(pipeline, subset)
            results[names].add(scored_truth(subset, result), result)
            if on_frame is not None:
                on_frame(number, names, subset, result)
    return results


def evaluate_model(model, config: VolMapConfig, frames: Iterable[LabelledFrame],
                   sensor_sets: Sequence[Sequence[str]] | None = None, backend: str = 'eager',
                   progress: bool = False) -> dict[tuple[str, ...], Evaluation]:
    """Evaluate a network (eval mode) on frames, for each sensor subset (default: all)."""
    sets = [tuple(s) for s in (sensor_sets or [config.sensor_names])]
    pipelines = {names: VolMapPipeline.from_model(config.with_sensors(names), model, backend)
                 for names in sets}
    return evaluate_frames(pipelines, frames, config, progress=progress)


def ablation_table(results: Mapping[tuple[str, ...], Evaluation],
                   class_names: Sequence[str]) -> str:
    """IoU % per class for each sensor subset, one row per subset (the paper's Table 5)."""
    shown = list(class_names[1:])
    width = max(14, max(len(' + '.join(k)) for k in results) + 2)
    lines = [f'{"sensors":<{width}}' + ''.join(f'{n[:10]:>11}' for n in shown)
             + f'{"mIoU obj":>10}{"points":>10}']
    for names, evaluation in results.items():
        iou = evaluation.confusion.iou()[1:]
        cells = ''.join('        n/a' if math.isnan(v) else f'{100 * v:11.1f}' for v in iou)
        objects = evaluation.confusion.miou(range(1, len(class_names)))
        lines.append(f'{" + ".join(names):<{width}}{cells}{100 * objects:10.1f}'
                     f'{evaluation.confusion.points:>10}')
    return '\n'.join(lines)


def latency_line(evaluation: Evaluation) -> str:
    median = evaluation.median_latency_ms()
    parts = [f'{stage} {value:.1f}' for stage, value in median.items() if stage != 'total']
    return f'latency ms (median): {", ".join(parts)}; total {median.get("total", 0.0):.1f}'


# --------------------------------------------------------------------------- command line

def add_data_arguments(parser: argparse.ArgumentParser) -> None:
    """Options shared by train and evaluate for choosing the rig and reading frames."""
    parser.add_argument('--preset', default='cocoon',
                        help='rig preset (cocoon, kitti) or a rig YAML (default cocoon)')
    parser.add_argument('--frames-per-seed', type=int, default=10,
                        help='frames per simulated drive for sim:SEEDS sources (default 10)')
    parser.add_argument('--density', default='',
                        help='sim sources: traffic density D or a range LOW-HIGH drawn per seed '
                             "(default: the simulator's default scene)")
    parser.add_argument('--no-ego-body', action='store_true',
                        help="sim sources: the ego's body does not occlude the LiDARs (a roof "
                             "sensor well above the roof, as KITTI's)")
    parser.add_argument('--label-topic', default='/volmap/labels',
                        help='labelled:PATH sources: the PointCloud2 topic (default '
                             '/volmap/labels)')
    parser.add_argument('--label-field', default='label',
                        help='labelled:PATH sources: the class field (default label)')
    parser.add_argument('--workers', type=int, default=0,
                        help='processes for simulating or loading frames (0 = all cores)')
    parser.add_argument('--threads', type=int, default=0,
                        help='PyTorch threads (0 = all cores)')


def source_options(args: argparse.Namespace) -> dict[str, Any]:
    import os
    return {'frames_per_seed': args.frames_per_seed, 'density': args.density,
            'ego_body': not args.no_ego_body,
            'workers': args.workers or os.cpu_count() or 1, 'label_topic': args.label_topic,
            'label_field': args.label_field}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_data_arguments(parser)
    parser.add_argument('--data', action='append', metavar='SPEC',
                        help='frames to evaluate, repeatable: sim:SEEDS[:FRAMES], bag:PATH, '
                             'kitti:DIR[:IDS], kitti-tracking:DIR[:SEQ[:FRAMES]], '
                             'semantickitti:DIR[:IDS], squeezeseg:PATH, '
                             f'labelled:PATH, cache:FILE (default {DEFAULT_TEST_DATA}, held '
                             'out)')
    parser.add_argument('--model', choices=('volmap', 'geometric'), default='volmap',
                        help='volmap: the network (--weights); geometric: the no-learning '
                             'floor of volmap_ros.geometric (ground, BEV clusters, box sizes)')
    parser.add_argument('--ground-filter', action='store_true',
                        help='evaluation only, not the node: points within 0.25 m of the local '
                             'ground (volmap_ros.geometric) become background after painting')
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


def _limited(frames: Iterable[LabelledFrame], count: int) -> Iterable[LabelledFrame]:
    for number, frame in enumerate(frames):
        if count and number >= count:
            return
        yield frame


def run(args: argparse.Namespace) -> int:
    from volmap_ros.inference import set_threads
    from volmap_ros.model import load_model, shipped_weights_path
    from volmap_ros.pipeline import check_model_fits

    config = load_preset(args.preset)
    set_threads(args.threads)
    geometric = getattr(args, 'model', 'volmap') == 'geometric'
    if geometric:
        weights = 'geometric'
    else:
        weights = args.weights or config.model.weights or str(
            shipped_weights_path(config.model.preset))
        model, checkpoint = load_model(weights)
        check_model_fits(model, checkpoint, config, weights)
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
    else:
        pipelines = {names: VolMapPipeline.from_model(config.with_sensors(names), model)
                     for names in sets}
    if getattr(args, 'ground_filter', False) and not geometric:
        from volmap_ros.geometric import GroundFilteredPipeline
        pipelines = {names: GroundFilteredPipeline(p) for names, p in pipelines.items()}
    specs = args.data or [DEFAULT_TEST_DATA]
    options = source_options(args)

    bev_frame: dict[str, Any] = {}

    def keep_bev(number: int, names: tuple[str, ...], frame: LabelledFrame,
                 result: SegmentationResult) -> None:
        if args.bev and number == args.bev_frame and names == main_set:
            bev_frame.update(frame=frame, result=result)

    start = time.perf_counter()
    results: dict[tuple[str, ...], Evaluation] = {}
    offset = 0
    for spec in specs:
        frames = _limited(open_source(spec, config, **options), args.max_frames)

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
    elapsed = time.perf_counter() - start

    main = results[main_set]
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
        document['ground_filter'] = bool(getattr(args, 'ground_filter', False))
        document['data'] = list(specs)
        if args.ablation:
            document['ablation'] = {'+'.join(k): v.to_dict(names) for k, v in results.items()}
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(document, indent=2) + '\n')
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
    return 0
