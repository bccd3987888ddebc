"""The paper's comparison (``volmap compare``): VolMap against its peers, one table of per-class
IoU on raw points and of the full-cycle latency, from checkpoints (nothing is trained here).

Accuracy: each model (and the geometric floor) segments the same frames of each data source
through its own pipeline (:func:`volmap_ros.peers.pipeline.make_pipeline`, eager engine) and is
scored on the same points, those in the rig grid's ROI, by
:mod:`volmap_ros.learning.evaluation` (a point a peer does not cover counts as a miss).

Budget: each row carries the training samples its checkpoint records
(``extra.training.samples_seen``, :class:`~volmap_ros.learning.training.SamplesSeen`): ``unknown``
for a file without the field, ``<=`` before a backfilled upper bound.

Latency: the full cycle of each model on this CPU, decode -> the model's own projection (the
VolMap volume, the peer's range image or point sample) -> network -> labels on points, timed on
the same sensor messages per engine. The models take turns within every cycle (round-robin,
the first one rotating from cycle to cycle), so that a change in the machine's load hits them
alike; each is timed the same number of cycles. Reported: median, p95 and the ratio of the
median to VolMap's fp32 row on the same engine. VolMapNet on OpenVINO gets a row per
``--precisions`` value (``auto``, the node's default, decided on the check frames beside its
checkpoint as the node decides; fp32), the peers fp32 (they have no reduced-precision path).
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Any, Callable, Mapping, Sequence

import numpy as np
from torch import nn

from volmap_ros.benchmark import latency_summary, time_interleaved
from volmap_ros.config import VolMapConfig
from volmap_ros.data.frames import LabelledFrame
from volmap_ros.errors import VolmapError
from volmap_ros.fusion import Points, SensorFrontend
from volmap_ros.inference import EngineUnavailable
from volmap_ros.learning.evaluation import evaluate_frames, Evaluation
from volmap_ros.learning.training import SamplesSeen
from volmap_ros.peers.pipeline import make_pipeline
from volmap_ros.pipeline import SegmentationResult, VolMapPipeline

PAPER_KITTI = {
    'source': 'the paper, KITTI (its CPU; IoU %)',
    'classes': ('car', 'van', 'truck', 'pedestrian', 'cyclist'),
    'rows': (
        ('VolMap', (79.7, 60.4, 67.8, 33.6, 53.3), '25.7 ms'),
        ('SqueezeSeg-mod', (84.0, 52.0, 70.0, 26.0, 41.0), '45.5 ms'),
        ('PointNet++', (64.3, 37.6, 52.3, 15.3, 23.0), 'about 500 ms'),
    ),
}
"""The paper's KITTI table (issue #13), shown as its own labelled block, never mixed with ours."""

GEOMETRIC = 'geometric'


class ComparisonError(VolmapError, ValueError):
    """A comparison that cannot run (no model, no frame, a bad engine); the message names it."""


@dataclass
class Contender:
    """One row of the table.

    Attributes:
        name: the row's label (``--checkpoint NAME=PATH``; default the kind).
        kind: volmap, a peer kind, or geometric.
        model: the network in eval mode (None for geometric).
        path: the checkpoint it came from ('' for geometric).
        samples: the training samples its checkpoint records (``extra.training.samples_seen``;
            unknown for older files and for geometric, which trains on nothing).
    """

    name: str
    kind: str
    model: nn.Module | None
    path: str = ''
    samples: SamplesSeen = SamplesSeen(None)


def contender_pipeline(config: VolMapConfig, contender: Contender, engine: str = 'eager',
                       strict: bool = True, precision: str = 'fp32') -> Any:
    """The pipeline of a contender on ``engine``; EngineUnavailable (``strict``) where the
    model cannot run on it. The geometric floor has no engine.

    ``precision`` other than fp32 (one of ``model.precision``'s values) applies to VolMapNet on
    OpenVINO only, decided on the check frames beside its checkpoint as the node decides
    (:func:`~volmap_ros.inference.precision_assets`); the engine carries its ``decision``.
    """
    if contender.model is None:
        return GeometricCycle(config)
    if precision != 'fp32' and not has_precisions(contender, engine):
        raise ComparisonError(f'{contender.name} on {engine}: precision {precision} is '
                              'VolMapNet on openvino only')
    return make_pipeline(config, contender.model, engine, strict, precision,
                         contender.path or None)


def has_precisions(contender: Contender, engine: str) -> bool:
    """Whether ``model.precision`` means anything for ``contender`` on ``engine``: VolMapNet on
    OpenVINO (the peers' engines and eager PyTorch run fp32)."""
    return contender.kind == 'volmap' and engine == 'openvino'


class GeometricCycle(VolMapPipeline):
    """The geometric floor with the pipelines' decode (``segment_arrays``,
    ``segment_messages``), for timing it on the same messages."""

    def __init__(self, config: VolMapConfig) -> None:
        from volmap_ros.geometric import GeometricPipeline

        self.config = config
        self.floor = GeometricPipeline(config)
        self.frontends = {s.name: SensorFrontend(s, i) for i, s in enumerate(config.sensors)}

    def segment(self, clouds: Mapping[str, Points | None]) -> SegmentationResult:
        return self.floor.segment(clouds)


def score(contenders: Sequence[Contender], sources: Mapping[str, Sequence[LabelledFrame]],
          config: VolMapConfig, progress: Callable[[str], None] | None = None
          ) -> dict[str, dict[str, Evaluation]]:
    """{source: {contender name: Evaluation}}: every contender on the same frames, eager."""
    pipelines = {c.name: contender_pipeline(config, c, 'eager', strict=False)
                 for c in contenders}
    results: dict[str, dict[str, Evaluation]] = {}
    for source, frames in sources.items():
        if progress:
            progress(f'{source}: scoring {len(contenders)} models on {len(frames)} frames')
        results[source] = evaluate_frames(pipelines, frames, config)
    return results


def time_contenders(contenders: Sequence[Contender], config: VolMapConfig,
                    inputs: Sequence[Mapping[str, Any]], engines: Sequence[str], cycles: int,
                    warmup: int, call: str = 'segment_messages', pause_s: float = 0.05,
                    progress: Callable[[str], None] | None = None,
                    precisions: Sequence[str] = ('fp32',)) -> list[dict[str, Any]]:
    """One row per (contender, engine, precision): the engine that ran, median, p95, ratio to
    VolMap's fp32 row on the same engine, per-stage medians; a model that cannot run on an
    engine gets a row with ``unavailable`` (the reason) instead of numbers.

    ``precisions`` (``model.precision`` values) give VolMapNet on OpenVINO a row each, with the
    precision that ran and why (``decision``); every other row is fp32, once.
    """
    if not inputs:
        raise ComparisonError('no timing inputs')
    pipelines: dict[str, Any] = {}
    rows: dict[str, dict[str, Any]] = {}
    for engine in engines:
        for contender in contenders:
            if contender.model is None and engine != engines[0]:
                continue  # the geometric floor has no engine: timed once
            wanted = (list(dict.fromkeys(precisions)) if has_precisions(contender, engine)
                      else ['fp32'])
            for precision in wanted:
                key = (f'{contender.name}@{engine}:{precision}' if contender.model is not None
                       else contender.name)
                backend = engine if contender.model is not None else 'numpy'
                row = {'model': contender.name, 'kind': contender.kind, 'engine': backend,
                       'backend': backend, 'precision': precision}
                try:
                    pipeline = contender_pipeline(config, contender, engine, strict=True,
                                                  precision=precision)
                    getattr(pipeline, call)(inputs[0])  # a peer's engine builds on its 1st frame
                    pipelines[key] = pipeline
                except EngineUnavailable as exc:
                    row['unavailable'] = str(exc)
                rows[key] = row
    if progress:
        progress(f'timing {len(pipelines)} pipelines, {cycles} cycles each, interleaved')
    samples = time_interleaved(pipelines, inputs, cycles, warmup, call, pause_s)
    for key, values in samples.items():
        pipeline = pipelines[key]
        engine = getattr(pipeline, 'engine', None)
        if engine is not None:
            rows[key]['engine'] = engine.name  # what ran (a peer's is built on the first frame)
            decision = getattr(engine, 'decision', None)
            if decision is not None and rows[key]['precision'] != 'fp32':
                rows[key]['decision'] = decision.line()
        rows[key].update(latency_summary(values['total']))
        rows[key]['stages_ms'] = {stage: float(np.median(v)) for stage, v in values.items()
                                  if stage != 'total'}
    for row in rows.values():
        timed = [r for r in rows.values() if r['kind'] == 'volmap'
                 and r['backend'] == row['backend'] and 'median_ms' in r]
        base = next((r for r in timed if r['precision'] == 'fp32'), timed[0] if timed else None)
        row['ratio_to_volmap'] = (row['median_ms'] / base['median_ms']
                                  if base and 'median_ms' in row else None)
    return list(rows.values())


def _iou_percent(value: float | None) -> float | None:
    return None if value is None or math.isnan(value) else round(100.0 * value, 1)


def comparison_document(config: VolMapConfig, contenders: Sequence[Contender],
                        scores: Mapping[str, Mapping[str, Evaluation]],
                        latency: Sequence[Mapping[str, Any]],
                        meta: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """The JSON-ready table: IoU % per class per model per source, latency rows, the paper's
    block, and what produced them."""
    names = list(config.class_names)
    budgets = samples_columns(contenders)
    accuracy: dict[str, list[dict[str, Any]]] = {}
    for source, part in scores.items():
        rows = []
        for contender in contenders:
            evaluation = part[contender.name]
            iou = evaluation.confusion.iou()
            rows.append({
                'model': contender.name, 'kind': contender.kind, 'checkpoint': contender.path,
                'iou': {n: _iou_percent(v) for n, v in zip(names, iou)},
                'miou_objects': _iou_percent(evaluation.confusion.miou(range(1, len(names)))),
                'points': evaluation.confusion.points, 'frames': evaluation.frames,
                **budgets[contender.name]})
        accuracy[source] = rows
    return {'preset': config.model.preset, 'class_names': names,
            'ground_filter': config.model.ground_filter, 'accuracy': accuracy,
            'latency': [dict(r) for r in latency],
            'paper': {'source': PAPER_KITTI['source'], 'classes': list(PAPER_KITTI['classes']),
                      'rows': [{'model': m, 'iou': dict(zip(PAPER_KITTI['classes'], v)),
                                'runtime': t} for m, v, t in PAPER_KITTI['rows']]},
            **dict(meta or {})}


def samples_columns(contenders: Sequence[Contender]) -> dict[str, dict[str, Any]]:
    """Per contender: its training samples (:meth:`SamplesSeen.to_dict`), their ratio to the
    first VolMap row's (None where either is unknown, or for the geometric floor) and what the
    ratio is where a count is an upper bound (``samples_ratio_bound``: '' exact, '<=', '>=',
    '~' both bounds)."""
    base = next((c.samples for c in contenders if c.kind == 'volmap'), SamplesSeen(None))
    columns = {}
    for contender in contenders:
        seen = contender.samples
        known = seen.count is not None and bool(base.count)
        columns[contender.name] = {
            **seen.to_dict(),
            'samples_ratio_to_volmap': seen.count / base.count if known else None,
            'samples_ratio_bound': RATIO_BOUNDS[seen.exact, base.exact] if known else ''}
    return columns


RATIO_BOUNDS = {(True, True): '', (False, True): '<=', (True, False): '>=', (False, False): '~'}
"""The ratio of an upper bound to an exact count is an upper bound, and so on."""


def _samples_cells(row: Mapping[str, Any]) -> list[str]:
    """(samples seen, ratio to VolMap's) as printed: ``<=`` marks an upper bound, ``unknown`` a
    checkpoint that does not record them, ``n/a`` the geometric floor."""
    if row['kind'] == GEOMETRIC:
        return ['n/a', 'n/a']
    seen = SamplesSeen.from_fields(row)
    ratio, bound = row.get('samples_ratio_to_volmap'), row.get('samples_ratio_bound', '')
    return [seen.text(), 'n/a' if ratio is None else f'{bound} {ratio:.2f}x'.lstrip()]


def _cell(value: float | None, fmt: str = '.1f') -> str:
    return 'n/a' if value is None else format(value, fmt)


def _engine_cell(row: Mapping[str, Any]) -> str:
    """The engine that ran, with the precision asked for where it was not fp32
    (``openvino-bf16 (auto)``)."""
    precision = row.get('precision', 'fp32')
    return row['engine'] if precision == 'fp32' else f'{row["engine"]} ({precision})'


def _latency_cells(row: Mapping[str, Any]) -> list[str]:
    if 'median_ms' not in row:
        return [row['model'], _engine_cell(row), 'n/a', 'n/a', 'n/a', 'unavailable']
    ratio = row.get('ratio_to_volmap')
    return [row['model'], _engine_cell(row), f'{row["median_ms"]:.1f}', f'{row["p95_ms"]:.1f}',
            'n/a' if ratio is None else f'{ratio:.2f}x', str(row['cycles'])]


def format_markdown(document: Mapping[str, Any]) -> str:
    """The table as Markdown: one IoU table per source, the latency table, the paper's."""
    classes = document['class_names'][1:]
    lines = []
    for source, rows in document['accuracy'].items():
        lines += [f'**IoU % on raw points, {source}** ({rows[0]["frames"] if rows else 0} '
                  f'frames, {rows[0]["points"] if rows else 0} points in the ROI)', '',
                  '| model | ' + ' | '.join(classes)
                  + ' | mIoU objects | samples seen | vs VolMap |',
                  '|---' * (len(classes) + 4) + '|']
        for row in rows:
            cells = ([_cell(row['iou'][c]) for c in classes] + [_cell(row['miou_objects'])]
                     + _samples_cells(row))
            lines.append(f'| {row["model"]} | ' + ' | '.join(cells) + ' |')
        lines.append('')
    latency = document['latency']
    if latency:
        lines += ['**Full cycle on this CPU** (decode -> projection -> network -> labels on '
                  'points; interleaved; ms)', '',
                  '| model | engine | median | p95 | vs VolMap | cycles |', '|---' * 6 + '|']
        lines += ['| ' + ' | '.join(_latency_cells(row)) + ' |' for row in latency]
        lines.append('')
        lines += [f'* {row["model"]} on {row["engine"]}: {row["unavailable"]}'
                  for row in latency if 'unavailable' in row]
        lines += [f'* {row["model"]} on {_engine_cell(row)}: {row["decision"]}'
                  for row in latency if 'decision' in row]
        lines.append('')
    paper = document['paper']
    lines += [f'**{paper["source"]}**', '',
              '| model | ' + ' | '.join(paper['classes']) + ' | runtime |',
              '|---' * (len(paper['classes']) + 2) + '|']
    for row in paper['rows']:
        lines.append(f'| {row["model"]} | '
                     + ' | '.join(f'{row["iou"][c]:.1f}' for c in paper['classes'])
                     + f' | {row["runtime"]} |')
    return '\n'.join(lines) + '\n'


def format_text(document: Mapping[str, Any]) -> str:
    """The same tables as plain columns for a terminal."""
    classes = document['class_names'][1:]
    width = max([14] + [len(r['model']) + 2 for rows in document['accuracy'].values()
                        for r in rows])
    lines = []
    for source, rows in document['accuracy'].items():
        lines.append(f'IoU % on raw points, {source}:')
        lines.append(f'{"model":<{width}}' + ''.join(f'{c[:10]:>11}' for c in classes)
                     + f'{"mIoU obj":>10}{"samples seen":>15}{"vs VolMap":>11}')
        for row in rows:
            seen, ratio = _samples_cells(row)
            lines.append(f'{row["model"]:<{width}}'
                         + ''.join(f'{_cell(row["iou"][c]):>11}' for c in classes)
                         + f'{_cell(row["miou_objects"]):>10}{seen:>15}{ratio:>11}')
        lines.append('')
    if document['latency']:
        lines.append('full cycle (decode -> projection -> network -> labels; interleaved):')
        lines.append(f'{"model":<{width}}{"engine":>22}{"median ms":>11}{"p95 ms":>9}'
                     f'{"vs VolMap":>11}{"cycles":>8}')
        for row in document['latency']:
            cells = _latency_cells(row)
            lines.append(f'{cells[0]:<{width}}{cells[1]:>22}{cells[2]:>11}{cells[3]:>9}'
                         f'{cells[4]:>11}{cells[5]:>12}')
        lines += [f'  {row["model"]} on {row["engine"]}: {row["unavailable"]}'
                  for row in document['latency'] if 'unavailable' in row]
        lines += [f'  {row["model"]} on {_engine_cell(row)}: {row["decision"]}'
                  for row in document['latency'] if 'decision' in row]
        lines.append('')
    paper = document['paper']
    lines.append(f'{paper["source"]}:')
    lines.append(f'{"model":<{width}}' + ''.join(f'{c[:10]:>11}' for c in paper['classes'])
                 + '    runtime')
    for row in paper['rows']:
        lines.append(f'{row["model"]:<{width}}'
                     + ''.join(f'{row["iou"][c]:11.1f}' for c in paper['classes'])
                     + f'    {row["runtime"]}')
    return '\n'.join(lines)
