"""Reduced precision chosen by measurement (``model.precision``): the check and the decision.

``model.precision`` applies to the OpenVINO engine (``eager`` and ``onnxruntime`` run fp32):

* ``fp32``: as trained.
* ``bf16``: bf16 inference on AVX512-BF16 / AMX CPUs.
* ``int8``: the NNCF post-training quantised IR shipped beside the weights
  (``<weights>.int8.xml``; ``tools/precision_assets.py int8`` rebuilds it), on CPUs with AVX2,
  VNNI or AMX-INT8 (without VNNI OpenVINO runs int8 on its AVX2 / AVX-512 kernels: slower
  than with VNNI, often still faster than fp32, and with other rounding: the check decides).
  A CPU without AVX2 (SSE / AVX only) runs fp32 only.
* ``auto`` (default): the fastest of those that this CPU supports and that agree with fp32
  within :data:`TOLERANCE` on the check frames shipped with the weights
  (``<preset>.check.npz``: 64 encoded volumes with the true class of every occupied cell, of
  simulated drives (seeds 7000-7031) that neither training, validation nor any reported test
  uses; ``tools/precision_assets.py check`` rebuilds them). The IoU is over cells (each
  occupied cell counts once): the point IoU weighs a few dense cells near the sensor so much
  that on 64 frames it moves by more than 0.5 points when bf16 flips a handful of cells.
  Weights with a point head are checked on the final labels of the points the check frames
  carry (up to POINT_SAMPLE ROI points of each frame, drawn once when the frames are made;
  the points of a dense cell are then sampled, not all counted); check frames without points
  (made before the head) check such weights on their cells.

A reduced precision asked for by name that the CPU lacks, or that fails the check, falls back
to fp32 with a warning. The decision is cached (:func:`cache_path`) under a key of the weights,
the check frames, the int8 IR, OpenVINO's version, the CPU's flags and the thread count, so that
only the first start-up with a new combination measures.

This module is numpy only: the engines are built by :mod:`volmap_ros.inference`.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
import functools
import hashlib
import io
import json
import os
from pathlib import Path
import tempfile
import time
from typing import Any, Callable, Iterable, Mapping, Sequence

import numpy as np

from volmap_ros.config import PRECISIONS
from volmap_ros.errors import VolmapError
from volmap_ros.metrics import ConfusionMatrix

REDUCED = ('bf16', 'int8')
"""The precisions below fp32, in the order they are tried."""

CPU_FLAGS = ('avx2', 'avx512f', 'avx512_bf16', 'avx512_vnni', 'avx_vnni', 'amx_bf16',
             'amx_int8', 'amx_tile')
"""The /proc/cpuinfo flags that decide which precisions run fast (part of the cache key)."""

CACHE_ENV = 'VOLMAP_CACHE_DIR'
"""Environment variable: the folder of the precision cache (default ~/.cache/volmap_ros)."""

CACHE_VERSION = 1


class PrecisionError(VolmapError, ValueError):
    """Bad check frames or a bad precision name; the message names the file or value."""


@dataclass(frozen=True)
class Tolerance:
    """How close to fp32 a reduced precision must stay to be used.

    Attributes:
        min_agreement: share of the occupied cells where it picks fp32's class.
        max_iou_gap_points: largest |IoU - fp32's IoU| of any class against the cells'
            labels, in percentage points (classes that neither has there do not count).
    """

    min_agreement: float = 0.995
    max_iou_gap_points: float = 0.5

    def usage(self, agreement: float, iou_gap: float) -> float:
        """The share of the tolerance a candidate uses: the larger of its disagreement over
        the allowed disagreement and its IoU gap over the allowed gap (<= 1 passes)."""
        return max((1.0 - agreement) / (1.0 - self.min_agreement),
                   iou_gap / self.max_iou_gap_points)


TOLERANCE = Tolerance()
"""The tolerance of issue #15: >= 99.5 % agreement and every class IoU within 0.5 points."""


@dataclass(frozen=True)
class CheckFrames:
    """Encoded volumes with a ground-truth class per occupied cell.

    Attributes:
        volumes: (F, C, H, W) float32 encoder volumes.
        cells: (M,) int64 occupied cells, flat over frames: frame * H * W + cell.
        labels: (M,) uint8 class of each (the majority of its labelled points), UNLABELLED
            (255) where none of its points is labelled.
        source: where the frames came from (the simulator spec).
        digest: sha256 of the file (part of the cache key).
        point_features: (Q,) points of the frames (a sample of each frame's ROI points), their
            (Q, P) float32 :data:`~volmap_ros.point_head.POINT_FEATURES`; None in check frames
            made before the point head (a network with a head is then checked on its cells).
        point_cells: (Q,) int64 their cells, flat over frames as ``cells``.
        point_labels: (Q,) uint8 their true class, UNLABELLED where unlabelled.
    """

    volumes: np.ndarray
    cells: np.ndarray
    labels: np.ndarray
    source: str = ''
    digest: str = ''
    point_features: np.ndarray | None = None
    point_cells: np.ndarray | None = None
    point_labels: np.ndarray | None = None

    @property
    def has_points(self) -> bool:
        """Whether the frames carry points for the point head's check."""
        return self.point_cells is not None and self.point_cells.size > 0

    @property
    def shape(self) -> tuple[int, int, int]:
        """(C, H, W) of one volume."""
        return tuple(int(v) for v in self.volumes.shape[1:])  # type: ignore[return-value]

    def select(self, frames: Sequence[int]) -> CheckFrames:
        """These frames (indices into ``volumes``) alone, renumbered in the order given."""
        frames = np.asarray(frames, np.int64)
        per_frame = int(np.prod(self.shape[1:]))
        renumber = np.full(self.volumes.shape[0], -1, np.int64)
        renumber[frames] = np.arange(frames.size)

        def keep(cells: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            # Stable order within each new frame: frame by frame as ``frames`` lists them.
            new = renumber[cells // per_frame]
            chosen = np.flatnonzero(new >= 0)
            chosen = chosen[np.argsort(new[chosen], kind='stable')]
            return chosen, new[chosen] * per_frame + cells[chosen] % per_frame

        chosen, cells = keep(self.cells)
        points = (None, None, None)
        if self.point_cells is not None:
            point_chosen, point_cells = keep(self.point_cells)
            points = (self.point_features[point_chosen], point_cells,
                      self.point_labels[point_chosen])
        return CheckFrames(self.volumes[frames], cells, self.labels[chosen], self.source,
                           self.digest, *points)


def load_check_frames(path: str | os.PathLike) -> CheckFrames:
    """A ``.check.npz`` written by ``tools/precision_assets.py check``; PrecisionError if it
    is not one."""
    path = Path(path)
    try:
        raw = path.read_bytes()
        with np.load(io.BytesIO(raw), allow_pickle=False) as data:
            volumes = data['volumes'].astype(np.float32)
            cells = data['cells'].astype(np.int64)
            labels = data['labels'].astype(np.uint8)
            meta = json.loads(str(data['meta']))
            points = ((data['point_features'].astype(np.float32),
                       data['point_cells'].astype(np.int64),
                       data['point_labels'].astype(np.uint8))
                      if 'point_cells' in data.files else (None, None, None))
    except (OSError, KeyError, ValueError) as exc:
        raise PrecisionError(f'check frames {path}: cannot read ({exc})') from None
    frames, _c, rows, cols = volumes.shape if volumes.ndim == 4 else (0, 0, 0, 0)
    if (volumes.ndim != 4 or cells.ndim != 1 or labels.shape != cells.shape
            or (cells.size and not 0 <= cells.min() <= cells.max() < frames * rows * cols)):
        raise PrecisionError(f'check frames {path}: volumes {volumes.shape}, cells '
                             f'{cells.shape} and labels {labels.shape} do not fit')
    features, point_cells, point_labels = points
    if point_cells is not None and (
            features.ndim != 2 or features.shape[0] != point_cells.size
            or point_labels.shape != point_cells.shape
            or (point_cells.size and not 0 <= point_cells.min() <= point_cells.max()
                < frames * rows * cols)):
        raise PrecisionError(f'check frames {path}: point_features {features.shape}, '
                             f'point_cells {point_cells.shape} and point_labels '
                             f'{point_labels.shape} do not fit')
    return CheckFrames(volumes, cells, labels, str(meta.get('source', '')),
                       hashlib.sha256(raw).hexdigest(), features, point_cells, point_labels)


def check_frames_header(path: str | os.PathLike) -> tuple[str, tuple[int, ...]]:
    """(sha256 of the file, (C, H, W) of its volumes) without decompressing the volumes."""
    path = Path(path)
    try:
        raw = path.read_bytes()
        with np.load(io.BytesIO(raw), allow_pickle=False) as data:
            shape = tuple(int(v) for v in json.loads(str(data['meta']))['shape'])
    except (OSError, KeyError, ValueError, TypeError) as exc:
        raise PrecisionError(f'check frames {path}: cannot read ({exc})') from None
    return hashlib.sha256(raw).hexdigest(), shape


def class_iou(predicted: np.ndarray, truth: np.ndarray, classes: int) -> np.ndarray:
    """IoU per class over cells.

    Args:
        predicted: (M,) class per cell.
        truth: (M,) true class per cell; values >= ``classes`` (UNLABELLED) are not counted.
        classes: K.

    Returns:
        (K,) IoU in [0, 1], NaN for a class neither the truth nor the prediction has.
    """
    confusion = ConfusionMatrix(classes)
    confusion.update(truth, predicted)
    return confusion.iou()


def compare_to_fp32(predicted: np.ndarray, reference: np.ndarray, truth: np.ndarray,
                    classes: int) -> tuple[float, float]:
    """(share of cells with the reference's class, largest class IoU gap in points).

    Args:
        predicted: (M,) classes of the candidate on the occupied cells.
        reference: (M,) classes of fp32 on the same cells.
        truth: (M,) true classes of those cells (UNLABELLED: not scored).
        classes: K.
    """
    agreement = float(np.mean(predicted == reference)) if predicted.size else 1.0
    # A class without truth that only one of the two predicts scores 0 for it, NaN (no hit,
    # no miss) for the other: the same for the comparison.
    gap = 100.0 * np.abs(np.nan_to_num(class_iou(predicted, truth, classes))
                         - np.nan_to_num(class_iou(reference, truth, classes)))
    return agreement, float(gap.max()) if gap.size else 0.0


@dataclass
class Trial:
    """One precision as measured at start-up.

    Attributes:
        precision: fp32, bf16 or int8.
        ms: median inference time of the timed runs, None if it could not run.
        agreement: share of the check frames' occupied cells with fp32's class.
        iou_gap: largest class IoU gap to fp32, points.
        error: why it could not run ('' if it ran).
    """

    precision: str
    ms: float | None = None
    agreement: float | None = None
    iou_gap: float | None = None
    error: str = ''

    def passes(self, tolerance: Tolerance = TOLERANCE) -> bool:
        """Ran and (for a reduced precision) stayed within the tolerance."""
        if self.error or self.ms is None:
            return False
        if self.precision == 'fp32':
            return True
        return (self.agreement is not None and self.iou_gap is not None
                and self.agreement >= tolerance.min_agreement
                and self.iou_gap <= tolerance.max_iou_gap_points)

    def describe(self, tolerance: Tolerance = TOLERANCE) -> str:
        """``bf16 1.21 ms, 99.93 % agreement, IoU gap 0.08`` (and why it failed)."""
        if self.error:
            return f'{self.precision} unavailable ({self.error})'
        text = f'{self.precision} {self.ms:.2f} ms'
        if self.precision != 'fp32' and self.agreement is not None:
            text += (f', {100 * self.agreement:.2f} % agreement, IoU gap '
                     f'{self.iou_gap:.2f} points')
            if not self.passes(tolerance):
                text += ' (outside the tolerance)'
        return text


@dataclass
class Decision:
    """The precision to run and why (one line for the log).

    Attributes:
        precision: what runs.
        requested: ``model.precision``.
        reason: the measured figures or the cause of a fallback.
        fallback: True when a precision asked for by name could not be used.
        trials: what was measured (empty when nothing was).
        cached: the trials came from the cache.
    """

    precision: str
    requested: str
    reason: str
    fallback: bool = False
    trials: tuple[Trial, ...] = ()
    cached: bool = False

    def line(self) -> str:
        """``precision bf16 (auto): ...``, the node's start-up log line."""
        cached = ' [cached decision]' if self.cached else ''
        return f'precision {self.precision} ({self.requested}): {self.reason}{cached}'

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        return {'precision': self.precision, 'requested': self.requested,
                'reason': self.reason, 'fallback': self.fallback, 'cached': self.cached,
                'trials': [asdict(t) for t in self.trials]}


def precisions_for_flags(flags: Iterable[str]) -> tuple[str, ...]:
    """The precisions worth measuring on a CPU with these /proc/cpuinfo flags: fp32 always,
    bf16 with AVX512-BF16 or AMX-BF16 (elsewhere OpenVINO would emulate it), int8 with AVX2
    or better (VNNI and AMX-INT8 are faster; below AVX2 it has no fast int8 kernels)."""
    have = set(flags)
    found = ['fp32']
    if have & {'avx512_bf16', 'amx_bf16'}:
        found.append('bf16')
    if have & {'avx2', 'avx512_vnni', 'avx_vnni', 'amx_int8'}:
        found.append('int8')
    return tuple(found)


@functools.lru_cache(maxsize=1)
def cpu_flags() -> tuple[str, ...]:
    """The flags of :data:`CPU_FLAGS` this CPU has (from /proc/cpuinfo; empty elsewhere)."""
    try:
        text = Path('/proc/cpuinfo').read_text()
    except OSError:
        return ()
    for line in text.splitlines():
        if line.startswith('flags'):
            present = set(line.split(':', 1)[1].split())
            return tuple(f for f in CPU_FLAGS if f in present)
    return ()


def cpu_precisions() -> tuple[str, ...]:
    """What this CPU runs fast (:func:`precisions_for_flags` of :func:`cpu_flags`)."""
    return precisions_for_flags(cpu_flags())


def candidates(requested: str, supported: Sequence[str], int8_available: bool
               ) -> tuple[tuple[str, ...], list[str]]:
    """(precisions to measure, fp32 first; why a requested one is left out).

    ``auto``: every supported reduced precision (int8 only with an IR for these weights);
    a named one: fp32 and that one, if the CPU has it.
    """
    if requested not in PRECISIONS:
        raise PrecisionError(f'model.precision: expected one of {", ".join(PRECISIONS)}, got '
                             f'{requested!r}')
    wanted = REDUCED if requested == 'auto' else tuple(p for p in (requested,) if p != 'fp32')
    chosen, notes = ['fp32'], []
    for precision in wanted:
        if precision not in supported:
            isa = 'AVX512-BF16 or AMX' if precision == 'bf16' else 'AVX2, VNNI or AMX-INT8'
            notes.append(f'this CPU has no {precision} support (needs {isa})')
        elif precision == 'int8' and not int8_available:
            notes.append('no int8 IR for these weights')
        else:
            chosen.append(precision)
    return tuple(chosen), notes


def decide(requested: str, trials: Sequence[Trial], notes: Sequence[str] = (),
           tolerance: Tolerance = TOLERANCE, cached: bool = False) -> Decision:
    """The precision to run from measured ``trials`` (fp32's among them).

    ``auto``: the fastest that passes (fp32 if none does); a named one: it if it passes, else
    fp32 and ``fallback``. ``notes`` say why candidates were not measured.
    """
    passing = [t for t in trials if t.passes(tolerance)]
    measured = '; '.join([t.describe(tolerance) for t in trials] + list(notes))
    if requested == 'auto':
        best = min(passing, key=lambda t: t.ms or 0.0) if passing else None
        precision = best.precision if best else 'fp32'
        why = ('fastest within the tolerance' if len(passing) > 1
               else 'no reduced precision within the tolerance' if len(trials) > 1
               else 'no reduced precision to try')
        return Decision(precision, requested, f'{why}: {measured}', False, tuple(trials), cached)
    if requested == 'fp32':
        return Decision('fp32', requested, 'as configured', False, tuple(trials), cached)
    if any(t.precision == requested for t in passing):
        return Decision(requested, requested, f'as configured, within the tolerance: '
                        f'{measured}', False, tuple(trials), cached)
    return Decision('fp32', requested, f'{requested} not used, running fp32: {measured}', True,
                    tuple(trials), cached)


def cache_path() -> Path | None:
    """``$VOLMAP_CACHE_DIR/precision.json``, else under ``$XDG_CACHE_HOME`` or ~/.cache;
    None where ``$VOLMAP_CACHE_DIR`` is ``off`` (measure at every start)."""
    folder = os.environ.get(CACHE_ENV)
    if folder and folder.lower() == 'off':
        return None
    if not folder:
        base = os.environ.get('XDG_CACHE_HOME') or Path.home() / '.cache'
        folder = str(Path(base) / 'volmap_ros')
    return Path(folder) / 'precision.json'


def cache_key(parts: Mapping[str, Any]) -> str:
    """sha256 of the parts (weights, check frames, IR, versions, CPU flags, threads)."""
    text = json.dumps({'version': CACHE_VERSION, **parts}, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()


def read_cached(key: str, precisions: Sequence[str]) -> list[Trial] | None:
    """The cached trials of every one of ``precisions`` under ``key``, else None."""
    path = cache_path()
    if path is None:
        return None
    try:
        entry = json.loads(path.read_text()).get(key) or {}
        trials = [Trial(**entry[p]) for p in precisions]
    except (OSError, ValueError, KeyError, TypeError):
        return None
    return trials


def write_cached(key: str, trials: Sequence[Trial]) -> None:
    """Add ``trials`` under ``key`` (atomically; an unwritable cache is skipped)."""
    path = cache_path()
    if path is None:
        return
    try:
        try:
            data = json.loads(path.read_text())
        except (OSError, ValueError):
            data = {}
        entry = data.setdefault(key, {})
        entry.update({t.precision: asdict(t) for t in trials})
        path.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile('w', dir=path.parent, delete=False,
                                         suffix='.tmp') as handle:
            json.dump(data, handle, indent=1)
        os.replace(handle.name, path)
    except OSError:
        pass


def point_labels(engine: Any, frames: CheckFrames) -> np.ndarray:
    """The labels of an engine with a point head (its ``point_head`` and ``point_inputs``) on
    the check frames' points, (Q,) uint8, frame by frame."""
    from volmap_ros.point_head import evaluate_head

    cells_per_frame = int(np.prod(frames.shape[1:]))
    frame_of = frames.point_cells // cells_per_frame
    labels = np.empty(frames.point_cells.size, np.uint8)
    for number, volume in enumerate(frames.volumes):
        chosen = np.flatnonzero(frame_of == number)
        if chosen.size == 0:
            continue
        cell_term = engine.point_inputs(volume)[2]
        labels[chosen] = evaluate_head(cell_term, frames.point_cells[chosen] % cells_per_frame,
                                       frames.point_features[chosen], engine.point_head)[0]
    return labels


def checked_labels(engine: Any, frames: CheckFrames, per_point: bool | None = None
                   ) -> tuple[np.ndarray, np.ndarray]:
    """(what ``engine`` labels, the truth) on what the check compares: the final labels of the
    frames' points for an engine with a point head (``per_point`` None: if the frames carry
    points), else the classes of the occupied cells; (M,) uint8 each."""
    if per_point is None:
        per_point = frames.has_points and getattr(engine, 'point_head', None) is not None
    if per_point:
        return point_labels(engine, frames), frames.point_labels
    labels = np.stack([engine(volume)[0].reshape(-1) for volume in frames.volumes])
    return labels.reshape(-1)[frames.cells], frames.labels


def measure(engines: Mapping[str, Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]],
            frames: CheckFrames, classes: int, rounds: int = 3, runs: int = 3) -> list[Trial]:
    """Run every engine (fp32's among them) on the check frames and time it.

    Agreement and IoU gap against the fp32 engine's classes on the occupied cells; for
    engines with a point head (``point_head``) and check frames with points, on the final
    labels of those points instead. Time: the median of ``rounds`` x ``runs`` calls on the
    first volume, the engines taking turns.
    """
    per_point = frames.has_points and all(
        getattr(engine, 'point_head', None) is not None for engine in engines.values())
    predictions = {name: checked_labels(engine, frames, per_point)[0]
                   for name, engine in engines.items()}
    truth = frames.point_labels if per_point else frames.labels
    samples: dict[str, list[float]] = {name: [] for name in engines}
    volume = frames.volumes[0]
    for _ in range(rounds):
        for name, engine in engines.items():
            for _ in range(runs):
                start = time.perf_counter()
                engine(volume)
                samples[name].append((time.perf_counter() - start) * 1000.0)
    trials = []
    for name in engines:
        agreement, gap = compare_to_fp32(predictions[name], predictions['fp32'], truth,
                                         classes)
        trials.append(Trial(name, float(np.median(samples[name])), agreement, gap))
    return trials
