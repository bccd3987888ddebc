"""One pipeline object, free of rclpy: sensor clouds in, fused points + labels out.

The segmenter node, the bag tools, training evaluation and the benchmark all call this.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import time
from typing import Any, Mapping

import numpy as np

from volmap_ros.config import VolMapConfig
from volmap_ros.fusion import drop_far, fuse, Points, SensorFrontend, SensorTransformResult
from volmap_ros.inference import (InferenceEngine, make_engine, precision_assets,
                                  set_threads)
from volmap_ros.kernels import KernelChoice, select as select_kernels
from volmap_ros.model import load_weights, VolMapNet
from volmap_ros.point_head import cell_ground, evaluate_head, HeadWeights, point_features
from volmap_ros.pointcloud import aligned_dtype, cloud_buffer, read_points
from volmap_ros.volume import (GROUND_WINDOW_M, labels_to_points, low_points, roi_to_points,
                               UNLABELLED, VolumeEncoder)

OUTPUT_DTYPE = aligned_dtype([
    ('x', '<f4'), ('y', '<f4'), ('z', '<f4'), ('intensity', '<f4'), ('confidence', '<f4'),
    ('label', 'u1'), ('sensor', 'u1'), ('ring', '<u2'),
])
"""Fields of the labelled output cloud on /volmap/labels (label indexes class_names), naturally
aligned: the float32s at bytes 0-19, label 20, sensor 21, ring 22-23, point_step 24."""

STAGES = ('decode', 'fusion', 'volume', 'inference', 'backproject')
"""Stages timed per cycle (``ground_filter`` too where ``model.ground_filter`` is on); with a
point head ``point_head`` (its local ground, features, MLP and the ground filter's test) in
place of ``backproject`` and ``ground_filter``."""


@dataclass
class SegmentationResult:
    """One cycle's output.

    Attributes:
        points: fused vehicle-frame points (N).
        labels: (N,) uint8 class index, UNLABELLED (255) outside the ROI.
        confidence: (N,) float32 softmax probability of the label, 0 outside the ROI.
        cell_index: (N,) int64 flat cell of each point, OUTSIDE_ROI (-1) outside.
        cell_classes: (H * W,) uint8 predicted class of every cell.
        timings_ms: milliseconds per stage (keys of STAGES present for what ran).
        missing_sensors: names of the rig's sensors that had no cloud this cycle.
        dropped_nonfinite: points dropped for a NaN or Inf coordinate.
        kernels: the compiled kernels that made it (None: numpy), for :func:`output_points`.
    """

    points: Points
    labels: np.ndarray
    confidence: np.ndarray
    cell_index: np.ndarray
    cell_classes: np.ndarray
    timings_ms: dict[str, float] = field(default_factory=dict)
    missing_sensors: tuple[str, ...] = ()
    dropped_nonfinite: int = 0
    kernels: Any = field(default=None, repr=False, compare=False)


def _ms(start: float) -> float:
    return (time.perf_counter() - start) * 1000.0


class VolMapPipeline:
    """Fusion -> volume -> network -> back-projection for one rig."""

    def __init__(self, config: VolMapConfig, engine: InferenceEngine) -> None:
        self.config = config
        self.engine = engine
        self.encoder = VolumeEncoder(config.grid)
        self.frontends = {s.name: SensorFrontend(s, i) for i, s in enumerate(config.sensors)}

    @classmethod
    def from_model(cls, config: VolMapConfig, model: VolMapNet,
                   backend: str | None = None, weights: str | None = None) -> 'VolMapPipeline':
        """``model`` on the engine of ``backend`` (default ``model.backend``) at
        ``model.precision``, checked on the assets beside ``weights`` (default: the
        configuration's weights; :func:`~volmap_ros.inference.precision_assets`)."""
        return cls(config, make_engine(model, backend or config.model.backend,
                                       config.grid.shape, precision=config.model.precision,
                                       assets=precision_assets(config, weights)))

    @classmethod
    def from_config(cls, config: VolMapConfig, weights: str | None = None) -> 'VolMapPipeline':
        """Load the weights named by ``weights`` / ``config.model.weights`` (empty: shipped)."""
        model, _checkpoint, path = load_weights(config, weights)
        set_threads(config.model.threads)
        return cls.from_model(config, model, weights=str(path))

    def decode(self, sensor_name: str, msg: Any) -> SensorTransformResult:
        """A PointCloud2 (rclpy or rosbags) of ``sensor_name`` -> its vehicle-frame points."""
        return self.transform(sensor_name, read_points(msg))

    def transform(self, sensor_name: str, cloud: np.ndarray) -> SensorTransformResult:
        """A decoded structured cloud of ``sensor_name`` -> its vehicle-frame points."""
        try:
            frontend = self.frontends[sensor_name]
        except KeyError:
            raise KeyError(f'no sensor {sensor_name!r} in the rig '
                           f'{list(self.frontends)}') from None
        kernels = self.kernel_choice.kernels
        result = kernels.to_vehicle(frontend, cloud) if kernels is not None else None
        result = frontend.to_vehicle(cloud) if result is None else result
        return drop_far(result, frontend.extrinsic.translation32, frontend.sensor.range_limit)

    @property
    def kernel_choice(self) -> KernelChoice:
        """What ``pipeline.kernels`` resolved to (numba imported on the first access)."""
        choice = self.__dict__.get('_kernel_choice')
        if choice is None:
            choice = self.__dict__['_kernel_choice'] = select_kernels(
                self.config.pipeline.kernels)
        return choice

    def fuse(self, clouds: Mapping[str, Points | None], timings: dict[str, float]
             ) -> tuple[Points, tuple[str, ...]]:
        """The rig's clouds in sensor order, concatenated (timed as ``fusion``), and the names
        of the sensors without one."""
        start = time.perf_counter()
        ordered = [clouds.get(name) for name in self.config.sensor_names]
        missing = tuple(name for name, c in zip(self.config.sensor_names, ordered) if c is None)
        points = fuse(ordered)
        timings['fusion'] = _ms(start)
        return points, missing

    def segment(self, clouds: Mapping[str, Points | None]) -> SegmentationResult:
        """Vehicle-frame points per sensor name (None or absent: missing) -> labels."""
        timings: dict[str, float] = {}
        points, missing = self.fuse(clouds, timings)

        start = time.perf_counter()
        kernels = self.kernel_choice.kernels
        head = getattr(self.engine, 'point_head', None)
        ground = self.config.model.ground_filter > 0
        compiled = (None if kernels is None
                    else kernels.encode(self.encoder, points,
                                        want_lowest=ground or head is not None))
        encoded = self.encoder.encode(points) if compiled is None else compiled[0]
        timings['volume'] = _ms(start)

        start = time.perf_counter()
        if head is not None:
            cell_classes, cell_confidence, cell_term = self.engine.point_inputs(encoded.volume)
            timings['inference'] = _ms(start)
            labels, confidence = self._point_head(kernels, points, encoded,
                                                  None if compiled is None else compiled[1],
                                                  cell_term, head, timings)
            return SegmentationResult(points, labels, confidence, encoded.cell_index,
                                      cell_classes.reshape(-1), timings, missing,
                                      kernels=kernels)
        cell_classes, cell_confidence = self.engine(encoded.volume)
        timings['inference'] = _ms(start)

        if compiled is not None:
            done = self._backproject_compiled(kernels, points, encoded, compiled[1],
                                              cell_classes, cell_confidence, timings)
            if done is not None:
                return SegmentationResult(points, *done, encoded.cell_index,
                                          cell_classes.reshape(-1), timings, missing,
                                          kernels=kernels)
        start = time.perf_counter()
        cell_classes = cell_classes.reshape(-1)
        n = len(points)
        if 3 * encoded.roi_index.size < n:  # most points outside (KITTI): over the ROI only
            labels = roi_to_points(cell_classes, encoded.roi_index, encoded.roi_cell, n,
                                   UNLABELLED)
            confidence = roi_to_points(cell_confidence.reshape(-1), encoded.roi_index,
                                       encoded.roi_cell, n, 0.0)
        else:  # one gather over all points
            labels = labels_to_points(cell_classes, encoded.cell_index, UNLABELLED)
            confidence = labels_to_points(cell_confidence.reshape(-1), encoded.cell_index, 0.0)
        timings['backproject'] = _ms(start)
        if self.config.model.ground_filter > 0:
            start = time.perf_counter()
            self._filter_ground(points, encoded.cell_index, labels,
                                (encoded.roi_index, encoded.roi_cell))
            timings['ground_filter'] = _ms(start)
        return SegmentationResult(points, labels, confidence, encoded.cell_index, cell_classes,
                                  timings, missing, kernels=kernels)

    def _backproject_compiled(self, kernels: Any, points: Points, encoded: Any,
                              lowest: np.ndarray | None, cell_classes: np.ndarray,
                              cell_confidence: np.ndarray, timings: dict[str, float]
                              ) -> tuple[np.ndarray, np.ndarray] | None:
        """Back-projection and ground filter in one compiled pass: (labels, confidence), or
        None where the kernel does not cover the engine's output dtypes."""
        ground = None
        start = time.perf_counter()
        if lowest is not None:
            ground = kernels.ground(self.encoder, lowest, GROUND_WINDOW_M)
        ground_ms = _ms(start)
        start = time.perf_counter()
        done = kernels.backproject(encoded, cell_classes.reshape(-1),
                                   cell_confidence.reshape(-1), points.xyz[:, 2], ground,
                                   self.config.model.ground_filter)
        timings['backproject'] = _ms(start)
        if lowest is not None:
            timings['ground_filter'] = ground_ms
        return done

    def _point_head(self, kernels: Any, points: Points, encoded: Any, lowest: np.ndarray | None,
                    cell_term: np.ndarray, head: HeadWeights, timings: dict[str, float]
                    ) -> tuple[np.ndarray, np.ndarray]:
        """Labels and confidence (N,) from the point head (compiled where the kernels cover
        it, else :mod:`volmap_ros.point_head` in numpy: the same bytes), with the ground filter
        on its labels where ``model.ground_filter`` is on; timed as ``point_head`` with the
        local ground it needs (the ground filter's test is in the same pass: no stage of its
        own)."""
        threshold = self.config.model.ground_filter
        start = time.perf_counter()
        if lowest is not None:
            ground = kernels.ground(self.encoder, lowest, GROUND_WINDOW_M)
        else:
            lowest, ground = cell_ground(points.xyz[:, 2].take(encoded.roi_index),
                                         encoded.roi_cell, self.config.grid)
        done = None if kernels is None else kernels.point_head(
            encoded, points, lowest, ground, cell_term, head, self.config.grid, threshold)
        if done is None:
            done = self._point_head_numpy(points, encoded, lowest, ground, cell_term, head,
                                          threshold)
        timings['point_head'] = _ms(start)
        return done

    def _point_head_numpy(self, points: Points, encoded: Any, lowest: np.ndarray,
                          ground: np.ndarray, cell_term: np.ndarray, head: HeadWeights,
                          threshold: float) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`_point_head`'s numpy stage."""
        index, cell = encoded.roi_index, encoded.roi_cell
        features = point_features(points.xyz.take(index, axis=0), points.intensity.take(index),
                                  points.ring.take(index), points.layers.take(index), cell,
                                  lowest, ground, self.config.grid)
        roi_labels, roi_confidence = evaluate_head(cell_term, cell, features, head)
        if threshold > 0:
            height = points.xyz[:, 2].take(index).astype(np.float64) - ground.take(cell)
            roi_labels[height < threshold] = 0
        n = len(points)
        labels = np.full(n, UNLABELLED, np.uint8)
        confidence = np.zeros(n, np.float32)
        labels[index] = roi_labels
        confidence[index] = roi_confidence
        return labels, confidence

    def _filter_ground(self, points: Points, cell_index: np.ndarray, labels: np.ndarray,
                       roi: tuple[np.ndarray, np.ndarray] | None = None) -> None:
        """Labels (N,) of points lower than ``model.ground_filter`` above their cell's local
        ground -> background (0), in place; their confidence stays the cell's. ``roi``: the
        encoder's (roi_index, roi_cell), else derived from ``cell_index``."""
        grid = self.config.grid
        if roi is None:
            index = np.flatnonzero(cell_index >= 0)
            roi = (index, cell_index[index])
        index, cell = roi
        low = low_points(points.xyz[:, 2].take(index), cell, self.encoder.rows,
                         self.encoder.cols, grid.cell_size, GROUND_WINDOW_M,
                         self.config.model.ground_filter)
        labels[index[low]] = 0

    def segment_arrays(self, clouds: Mapping[str, np.ndarray | None]) -> SegmentationResult:
        """Decoded sensor-frame structured clouds per sensor name -> labels."""
        start = time.perf_counter()
        transformed = {name: self.transform(name, cloud) for name, cloud in clouds.items()
                       if cloud is not None}
        decode_ms = _ms(start)
        result = self.segment({name: t.points for name, t in transformed.items()})
        result.timings_ms = {'decode': decode_ms, **result.timings_ms}
        result.dropped_nonfinite = sum(t.dropped_nonfinite for t in transformed.values())
        return result

    def segment_messages(self, messages: Mapping[str, Any]) -> SegmentationResult:
        """PointCloud2 messages per sensor name (rclpy or rosbags) -> labels."""
        start = time.perf_counter()
        arrays = {name: read_points(msg) for name, msg in messages.items() if msg is not None}
        decode_ms = _ms(start)
        result = self.segment_arrays(arrays)
        result.timings_ms['decode'] += decode_ms
        return result


OUTPUT_CHUNK = 16384
"""Points written per block by :func:`output_points`: 384 KiB of output, which stays in the
core's cache while each of the eight fields is written into it."""


def output_points(result: SegmentationResult) -> np.ndarray:
    """The labelled cloud as a structured array of OUTPUT_DTYPE, shape (N,).

    Its memory is an ``array.array('B')`` (:func:`~volmap_ros.pointcloud.cloud_buffer`), so
    ``rclpy_cloud`` publishes it without a copy. The fields are written block by block
    (OUTPUT_CHUNK points), so that the 24-byte records are fetched into the cache once rather
    than once per field; a sensor index of 0 everywhere is the buffer's zero fill.
    """
    points = result.points
    n = len(points)
    out = cloud_buffer(n, OUTPUT_DTYPE)
    if result.kernels is not None and result.kernels.output_points(
            points, result.labels, result.confidence, out):
        return out
    columns = [('x', points.xyz[:, 0]), ('y', points.xyz[:, 1]), ('z', points.xyz[:, 2]),
               ('intensity', points.intensity), ('label', result.labels),
               ('confidence', result.confidence), ('ring', points.ring)]
    if points.sensor.any():
        columns.append(('sensor', points.sensor))
    for start in range(0, n, OUTPUT_CHUNK):  # blocks of points, not points
        block = out[start:start + OUTPUT_CHUNK]
        for name, column in columns:
            block[name] = column[start:start + OUTPUT_CHUNK]
    return out
