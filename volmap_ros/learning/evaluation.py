"""Evaluation: per-class IoU on the raw points, the sensor ablation (``volmap evaluate``).

Each frame goes through :class:`~volmap_ros.pipeline.VolMapPipeline` exactly as the node runs it;
the predicted cell class is back-projected to every point and compared with the point's ground
truth. Points outside the ROI (and ground truth marked UNLABELLED) are not counted. IoU_c =
TP / (TP + FP + FN) accumulated over all frames.

The sensor ablation (``--sensors S1,S5``, or ``--ablation`` for the paper's Table 5 set) runs the
same model on the same frames with only some LiDARs; IoU then counts the points those LiDARs see.

:func:`evaluate` is what ``volmap evaluate`` runs, in named steps: the model
(:func:`load_evaluated_model`), the sensor sets (:func:`sensor_sets`), a pipeline per set
(:func:`sensor_pipelines`), the sources scored one after another (:func:`score_sources`), and
the report (:class:`EvaluationReport`, its JSON document).
"""

from __future__ import annotations

from dataclasses import dataclass, field
import itertools
import math
import time
from typing import Any, Callable, Hashable, Iterable, Mapping, Sequence

import numpy as np

from volmap_ros.config import VolMapConfig
from volmap_ros.data.frames import LabelledFrame, select_sensors, split_by_sensor
from volmap_ros.data.sources import open_source, SourceOptions, split_spec
from volmap_ros.errors import VolmapError
from volmap_ros.metrics import ConfusionMatrix
from volmap_ros.peers.pipeline import make_pipeline
from volmap_ros.pipeline import SegmentationResult, VolMapPipeline
from volmap_ros.range_metrics import RangeIoU
from volmap_ros.volume import cell_labels, labels_to_points, UNLABELLED, VolumeEncoder

DEFAULT_TEST_DATA = 'sim:9000-9049:4'
"""Held-out simulated test drives (seeds 9000+ are never used for training or model choice)."""

TABLE5_SENSOR_SETS = (('S5',), ('S1',), ('S1', 'S5'), ('S1', 'S2', 'S3', 'S4', 'S5'))
"""The paper's Table 5 sensor ablation on the cocoon."""

OnFrame = Callable[[int, Hashable, LabelledFrame, SegmentationResult], None]
"""Called with (frame number, pipeline key, the frame it saw, its result) per evaluation."""


class EvaluationError(VolmapError, ValueError):
    """An evaluation that cannot score anything; the message names the data."""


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

    def merge(self, other: 'Evaluation') -> None:
        """Add the counts of another Evaluation of the same sensors (the next data source)."""
        self.confusion.merge(other.confusion)
        self.frames += other.frames
        for stage, values in other.timings_ms.items():
            self.timings_ms.setdefault(stage, []).extend(values)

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
    """Run the pipeline on a labelled frame (its points per sensor); an oracle
    (:class:`Oracle`) sees the frame's labels."""
    if isinstance(pipeline, Oracle):
        return pipeline.segment_labelled(frame)
    return pipeline.segment(split_by_sensor(frame, pipeline.config))


ORACLES = ('cell', 'positions')
"""``volmap evaluate --oracle``: what an oracle paints (the ceiling of an output layout)."""


class Oracle:
    """A perfect network on some output layout, scored against the per-point truth like a
    pipeline: what a model whose every output is right still gets wrong on the raw points."""

    def __init__(self, config: VolMapConfig) -> None:
        self.config = config
        self.encoder = VolumeEncoder(config.grid)

    def segment_labelled(self, frame: LabelledFrame) -> SegmentationResult:
        raise NotImplementedError


class CellOracle(Oracle):
    """The ceiling of painting cells (VolMapNet's layout): every point gets its cell's TRUE
    majority class (:func:`~volmap_ros.volume.cell_labels`)."""

    def segment_labelled(self, frame: LabelledFrame) -> SegmentationResult:
        cell_index = self.encoder.cell_index(frame.points.xyz)
        majority = cell_labels(cell_index, frame.labels, self.encoder.num_cells,
                               len(self.config.class_names))
        labels = labels_to_points(majority, cell_index, UNLABELLED)
        return SegmentationResult(frame.points, labels,
                                  (labels != UNLABELLED).astype(np.float32), cell_index,
                                  majority)


class PositionOracle(Oracle):
    """The ceiling of a peer's layout (SqueezeSeg's range image, PointNet++'s sampled points):
    every output position gets its TRUE training target (:meth:`PeerNet.position_targets`)
    and the points take it back as the peer's own back-projection gives them (a point the
    layout does not cover stays unlabelled, a miss)."""

    def __init__(self, config: VolMapConfig, model: Any) -> None:
        super().__init__(config)
        self.model = model

    def segment_labelled(self, frame: LabelledFrame) -> SegmentationResult:
        projected = self.model.project(frame.points)
        targets = self.model.position_targets(projected, frame.labels)
        decided = np.flatnonzero(targets < self.model.num_classes)
        logits = np.zeros((self.model.num_classes, targets.size), np.float32)
        logits[targets[decided], decided] = 1.0
        labels, confidence = self.model.backproject(projected, logits)
        return SegmentationResult(frame.points, labels, confidence,
                                  self.encoder.cell_index(frame.points.xyz),
                                  np.zeros(0, np.uint8))


def oracle_pipelines(config: VolMapConfig, options: 'EvaluateOptions',
                     sets: Sequence[tuple[str, ...]]) -> tuple[dict[tuple[str, ...], Oracle],
                                                               str]:
    """(an oracle per sensor set, its name) for ``options.oracle``: ``cell`` for VolMapNet's
    layout, ``positions`` for the layout of the peer of ``options.model`` (its config from
    ``options.weights`` or the shipped checkpoint)."""
    from volmap_ros.peers import PEERS

    if options.oracle not in ORACLES:
        raise EvaluationError(f'--oracle {options.oracle!r}: choose from {", ".join(ORACLES)}')
    if options.oracle == 'cell':
        if options.model not in ('volmap', 'geometric'):
            raise EvaluationError(f"--oracle cell is the ceiling of VolMapNet's cells; for "
                                  f'--model {options.model} use --oracle positions')
        return {names: CellOracle(config.with_sensors(names)) for names in sets}, 'oracle:cell'
    if options.model not in PEERS:
        raise EvaluationError(f"--oracle positions needs a peer's layout: --model "
                              f'{" or ".join(PEERS)} (got {options.model}; for VolMapNet use '
                              '--oracle cell)')
    model, weights = load_evaluated_model(config, options.model, options.weights)
    return ({names: PositionOracle(config.with_sensors(names), model) for names in sets},
            f'oracle:positions of {weights}')


def evaluate_frames(pipelines: Mapping[Hashable, Any], frames: Iterable[LabelledFrame],
                    full_config: VolMapConfig, on_frame: OnFrame | None = None,
                    progress: bool = False) -> dict[Hashable, Evaluation]:
    """Evaluate several pipelines over the same frames (read once), each on the sensors of its
    own ``config``.

    Args:
        pipelines: key (e.g. the sensor-name tuple, a model's name) -> pipeline built on
            ``full_config`` or on ``full_config.with_sensors(names)``.
        frames: labelled frames of the full rig.
        full_config: the rig the frames were made with.
        on_frame: called with (frame number, key, frame, result) for each evaluation.
        progress: show a progress bar.
    """
    results = {key: Evaluation(ConfusionMatrix(len(full_config.class_names)),
                               tuple(pipeline.config.sensor_names))
               for key, pipeline in pipelines.items()}
    iterator: Iterable[LabelledFrame] = frames
    if progress:
        from volmap_ros.progress import progress_bar
        iterator = progress_bar(frames, desc='evaluating', unit='frame')
    for number, frame in enumerate(iterator):
        for key, pipeline in pipelines.items():
            names = results[key].sensors
            subset = (frame if names == full_config.sensor_names
                      else select_sensors(frame, full_config, names))
            result = segment_frame(pipeline, subset)
            results[key].add(scored_truth(subset, result), result)
            if on_frame is not None:
                on_frame(number, key, subset, result)
    return results


def sensor_pipelines(config: VolMapConfig, model: Any, sets: Sequence[tuple[str, ...]],
                     backend: str | None = None) -> dict[tuple[str, ...], Any]:
    """One pipeline per sensor set: the geometric floor (``model`` None), else
    :func:`~volmap_ros.peers.pipeline.make_pipeline` of the network (``backend`` None: as
    configured, precision check included; a named one runs fp32)."""
    from volmap_ros.geometric import GeometricPipeline

    return {names: (GeometricPipeline(config.with_sensors(names)) if model is None
                    else make_pipeline(config.with_sensors(names), model, backend))
            for names in sets}


def evaluate_model(model, config: VolMapConfig, frames: Iterable[LabelledFrame],
                   sensor_sets: Sequence[Sequence[str]] | None = None, backend: str = 'eager',
                   progress: bool = False) -> dict[tuple[str, ...], Evaluation]:
    """Evaluate a network (eval mode; VolMapNet or a peer) on frames, for each sensor subset
    (default: all)."""
    sets = [tuple(s) for s in (sensor_sets or [config.sensor_names])]
    return evaluate_frames(sensor_pipelines(config, model, sets, backend), frames, config,
                           progress=progress)


# --------------------------------------------------------------------------- volmap evaluate

@dataclass(frozen=True)
class EvaluateOptions:
    """What ``volmap evaluate`` scores; the CLI flags are these names with dashes.

    Attributes:
        data: data specs, scored one after another (frame numbers run on across them).
        model: volmap, geometric (the no-learning floor) or a peer kind.
        weights: the checkpoint (empty: the weights shipped for the preset and kind).
        sensors: evaluate with only these LiDARs (empty: all).
        ablation: also the paper's Table 5 sensor sets that the rig has (else each sensor
            alone and all).
        max_frames: frames of each source at most (0: all).
        bev_frame: the frame (0-based, over all sources) kept for a bird's-eye view (None:
            none).
        by_range: also the IoU per range bin of the main sensor set.
        source: options of the data sources (``salvage`` included).
        oracle: one of ORACLES to score instead of the model ('' none).
    """

    data: tuple[str, ...] = (DEFAULT_TEST_DATA,)
    model: str = 'volmap'
    weights: str = ''
    sensors: tuple[str, ...] = ()
    ablation: bool = False
    max_frames: int = 0
    bev_frame: int | None = None
    by_range: bool = False
    source: SourceOptions = field(default_factory=SourceOptions)
    oracle: str = ''


@dataclass
class EvaluationReport:
    """What :func:`evaluate` scored.

    Attributes:
        config: the rig.
        options: what was asked.
        weights: the checkpoint's path (``geometric`` for the floor).
        results: sensor set -> Evaluation; the first is the main set.
        elapsed_s: seconds of the scoring.
        damage: what salvaged bag sources read around, one line each.
        bev: (frame, result) of ``options.bev_frame`` of the main set; None where not reached.
        by_range: the IoU per range bin of the main set; None where not asked for.
    """

    config: VolMapConfig
    options: EvaluateOptions
    weights: str
    results: dict[tuple[str, ...], Evaluation]
    elapsed_s: float
    damage: list[str]
    bev: tuple[LabelledFrame, SegmentationResult] | None = None
    by_range: RangeIoU | None = None

    @property
    def main_set(self) -> tuple[str, ...]:
        return next(iter(self.results))

    @property
    def main(self) -> Evaluation:
        return self.results[self.main_set]

    def document(self) -> dict[str, Any]:
        """The JSON-ready result: the main set's :meth:`Evaluation.to_dict`, what was scored,
        and the ablation and the IoU by range where asked for."""
        names = self.config.class_names
        document = self.main.to_dict(names)
        document['weights'] = self.weights
        document['data'] = list(self.options.data)
        document['ground_filter'] = self.config.model.ground_filter
        if self.options.ablation:
            document['ablation'] = {'+'.join(k): v.to_dict(names)
                                    for k, v in self.results.items()}
        if self.by_range is not None:
            document['iou_by_range'] = self.by_range.to_dict()
        return document


def evaluate(config: VolMapConfig, options: EvaluateOptions) -> EvaluationReport:
    """``volmap evaluate``: ``options.model`` on the frames of ``options.data``, for each sensor
    set; EvaluationError where no frame was scored."""
    for spec in options.data:  # a bad spec refused before the model and its precision
        split_spec(spec)
    sets = sensor_sets(config, options.sensors, options.ablation)
    pipelines: dict[tuple[str, ...], Any]
    if options.oracle:
        pipelines, weights = oracle_pipelines(config, options, sets)
    else:
        model, weights = load_evaluated_model(config, options.model, options.weights)
        pipelines = sensor_pipelines(config, model, sets)
    keeper = MainSetFrames(sets[0], options.bev_frame,
                           RangeIoU(config.class_names, config.grid) if options.by_range
                           else None)
    start = time.perf_counter()
    results, damage = score_sources(pipelines, options.data, config, options.source,
                                    options.max_frames, keeper)
    elapsed = time.perf_counter() - start
    if not results[sets[0]].frames:
        raise EvaluationError(f'no frame scored: the data {", ".join(options.data)} gave no '
                              'frames')
    return EvaluationReport(config, options, weights, results, elapsed, damage, keeper.bev,
                            keeper.by_range)


def load_evaluated_model(config: VolMapConfig, kind: str, weights: str = ''
                         ) -> tuple[Any, str]:
    """(network in eval mode, its checkpoint's path) of ``kind``; (None, 'geometric') for the
    no-learning floor."""
    from volmap_ros.peers import load_network_weights

    if kind == 'geometric':
        return None, 'geometric'
    model, _checkpoint, path = load_network_weights(config, kind, weights)
    return model, str(path)


def sensor_sets(config: VolMapConfig, sensors: Sequence[str] = (), ablation: bool = False
                ) -> list[tuple[str, ...]]:
    """The main set (``sensors``, else all; ConfigError naming an unknown one), then with
    ``ablation`` the paper's Table 5 sets the rig has (else each sensor alone and all)."""
    for name in sensors:
        config.sensor(name)  # ConfigError naming the unknown sensor
    sets = [tuple(sensors) or config.sensor_names]
    if ablation:
        table5 = [s for s in TABLE5_SENSOR_SETS if all(n in config.sensor_names for n in s)]
        if not table5:
            table5 = [(name,) for name in config.sensor_names] + [config.sensor_names]
        sets += [s for s in table5 if s not in sets]
    return sets


class MainSetFrames:
    """The :data:`OnFrame` hook of :func:`evaluate`: keeps the main set's frame ``bev_frame``
    and adds every main-set frame to ``by_range``."""

    def __init__(self, main_set: tuple[str, ...], bev_frame: int | None,
                 by_range: RangeIoU | None) -> None:
        self.main_set = main_set
        self.bev_frame = bev_frame
        self.by_range = by_range
        self.bev: tuple[LabelledFrame, SegmentationResult] | None = None

    def __call__(self, number: int, names: Hashable, frame: LabelledFrame,
                 result: SegmentationResult) -> None:
        if names != self.main_set:
            return
        if number == self.bev_frame:
            self.bev = (frame, result)
        if self.by_range is not None:
            self.by_range.update(frame.points.xyz, scored_truth(frame, result), result.labels)


def score_sources(pipelines: Mapping[Hashable, Any], specs: Sequence[str],
                  config: VolMapConfig, options: SourceOptions, max_frames: int = 0,
                  on_frame: OnFrame | None = None
                  ) -> tuple[dict[Hashable, Evaluation], list[str]]:
    """:func:`evaluate_frames` over each source in turn (at most ``max_frames`` each, 0: all),
    merged, the frame numbers of ``on_frame`` running on across sources: (evaluations, what
    salvaged sources read around)."""
    from volmap_ros.progress import show_progress

    results: dict[Hashable, Evaluation] = {}
    damage: list[str] = []
    offset = 0
    for spec in specs:
        source = open_source(spec, config, options)
        frames = itertools.islice(source, max_frames or None)
        hook = None if on_frame is None else (
            lambda number, *rest, offset=offset: on_frame(number + offset, *rest))
        part = evaluate_frames(pipelines, frames, config, on_frame=hook,
                               progress=show_progress())
        for key, evaluation in part.items():
            if key in results:
                results[key].merge(evaluation)
            else:
                results[key] = evaluation
        offset += next(iter(part.values())).frames
        damage.extend(getattr(source, 'damage', ()))
    return results, damage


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
