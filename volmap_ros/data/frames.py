"""Labelled frames: one cycle's fused points with a class per point, and how sources build them.

Every data source (:mod:`volmap_ros.data`) yields :class:`LabelledFrame` objects: the fused
vehicle-frame points of one cycle with a ground-truth class per point, in the order
:func:`volmap_ros.fusion.fuse` gives.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

from volmap_ros.config import VolMapConfig
from volmap_ros.errors import VolmapError
from volmap_ros.fusion import Points, SensorFrontend
from volmap_ros.volume import UNLABELLED


class DataSourceError(VolmapError, ValueError):
    """A data source spec or file is malformed or missing; the message names it."""


@dataclass
class LabelledFrame:
    """One cycle's fused points with ground truth, in the order :func:`fusion.fuse` gives.

    Attributes:
        points: (N) vehicle-frame points, grouped by sensor index in rig order.
        labels: (N,) uint8 class per point, UNLABELLED for ignored or unknown points.
        name: where the frame came from (for logs), e.g. ``sim:1003/7``.
    """

    points: Points
    labels: np.ndarray
    name: str = ''

    def __len__(self) -> int:
        return len(self.points)


def sort_by_sensor(points: Points, labels: np.ndarray) -> tuple[Points, np.ndarray]:
    """Stable-sort points (N) and labels (N,) by sensor index, the order fuse() produces."""
    if len(points) and np.any(np.diff(points.sensor.astype(np.int16)) < 0):
        order = np.argsort(points.sensor, kind='stable')
        return points.select(order), labels[order]
    return points, labels


def frame_from_clouds(config: VolMapConfig, clouds: Mapping[str, np.ndarray | None],
                      labels: Mapping[str, np.ndarray | None], name: str = '') -> LabelledFrame:
    """Sensor-frame clouds and their per-point labels -> one fused :class:`LabelledFrame`.

    Args:
        config: the rig; sensors not in it are left out (the sensor ablation).
        clouds: sensor name -> (n,) structured cloud with x, y, z (intensity, ring optional).
        labels: sensor name -> (n,) integer class per point of that cloud.
        name: label of the frame for logs.
    """
    parts: list[Points] = []
    part_labels: list[np.ndarray] = []
    for index, sensor in enumerate(config.sensors):
        cloud = clouds.get(sensor.name)
        if cloud is None:
            continue
        cloud = cloud.reshape(-1)
        truth = np.asarray(labels[sensor.name]).reshape(-1)
        if truth.shape[0] != cloud.shape[0]:
            raise DataSourceError(f'{name}: sensor {sensor.name} has {cloud.shape[0]} points '
                                  f'but {truth.shape[0]} labels')
        finite = np.isfinite(cloud['x']) & np.isfinite(cloud['y']) & np.isfinite(cloud['z'])
        if not finite.all():
            cloud, truth = cloud[finite], truth[finite]
        parts.append(SensorFrontend(sensor, index).to_vehicle(cloud).points)
        part_labels.append(np.where(truth < 256, truth, UNLABELLED).astype(np.uint8))
    if not parts:
        return LabelledFrame(Points.empty(), np.zeros(0, np.uint8), name)
    points = Points(*(np.concatenate([getattr(p, f) for p in parts])
                      for f in ('xyz', 'intensity', 'ring', 'sensor', 'layers')))
    return LabelledFrame(points, np.concatenate(part_labels), name)


def select_sensors(frame: LabelledFrame, full: VolMapConfig, names: Sequence[str]
                   ) -> LabelledFrame:
    """The points of the named sensors only, re-indexed to ``full.with_sensors(names)``."""
    new_index = np.full(256, 255, np.uint8)
    for i, name in enumerate(names):
        new_index[full.sensor_names.index(full.sensor(name).name)] = i
    remapped = new_index[frame.points.sensor]
    keep = remapped != 255
    points = frame.points.select(keep)
    points.sensor = remapped[keep]
    sorted_points, labels = sort_by_sensor(points, frame.labels[keep])
    return LabelledFrame(sorted_points, labels, frame.name)


def split_by_sensor(frame: LabelledFrame, config: VolMapConfig) -> dict[str, Points]:
    """Points per sensor name (the input of :meth:`VolMapPipeline.segment`)."""
    return {name: frame.points.select(frame.points.sensor == i)
            for i, name in enumerate(config.sensor_names)
            if np.any(frame.points.sensor == i)}


def parse_ids(text: str) -> list[int]:
    """``'1000-1003,1010'`` -> [1000, 1001, 1002, 1003, 1010] (non-negative ids)."""
    ids: list[int] = []
    for part in text.split(','):
        part = part.strip()
        if not part:
            continue
        start, _, stop = part.partition('-')
        try:
            ids.extend(range(int(start), int(stop) + 1) if stop else [int(start)])
        except ValueError:
            raise DataSourceError(f'bad id list {text!r}: {part!r} is not N or A-B') from None
    if not ids:
        raise DataSourceError(f'bad id list {text!r}: no ids')
    return ids


def frame_from_scans(config: VolMapConfig, frame, name: str = '') -> LabelledFrame:
    """A simulator :class:`~volmap_ros.sim.frames.SimFrame` (or one read from a bag) -> fused
    :class:`LabelledFrame`; scans without ground truth are an error."""
    scans = [scan for scan in frame.clouds if scan is not None]  # None: sensor missing
    clouds = {scan.sensor: scan.points for scan in scans}
    labels = {scan.sensor: scan.labels for scan in scans}
    unlabelled = [sensor for sensor, value in labels.items() if value is None]
    if unlabelled:
        raise DataSourceError(f'{name}: sensor {unlabelled[0]} has no ground-truth labels')
    return frame_from_clouds(config, clouds, labels, name)
