"""Evaluation: per-class IoU on the raw points, the sensor ablation (``volmap evaluate``).

Each frame goes through :class:`~volmap_ros.pipeline.VolMapPipeline` exactly as the node runs it;
the predicted cell class is back-projected to every point and compared with the point's ground
truth. Points outside the ROI (and ground truth marked UNLABELLED) are not counted. IoU_c =
TP / (TP + FP + FN) accumulated over all frames.

The sensor ablation (``--sensors S1,S5``, or ``--ablation`` for the paper's Table 5 set) runs the
same model on the same frames with only some LiDARs; IoU then counts the points those LiDARs see.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
from typing import Any, Callable, Iterable, Mapping, Sequence

import numpy as np

from volmap_ros.config import VolMapConfig
from volmap_ros.data.frames import LabelledFrame, select_sensors, split_by_sensor
from volmap_ros.metrics import ConfusionMatrix
from volmap_ros.peers.pipeline import make_pipeline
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
        from volmap_ros.progress import progress_bar
        iterator = progress_bar(frames, desc='evaluating', unit='frame')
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
    """Evaluate a network (eval mode; VolMapNet or a peer) on frames, for each sensor subset
    (default: all)."""
    sets = [tuple(s) for s in (sensor_sets or [config.sensor_names])]
    pipelines = {names: make_pipeline(config.with_sensors(names), model, backend)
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
