"""``labelled:PATH``: bags with a labelled PointCloud2 in the vehicle frame."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Iterator, Sequence

import numpy as np

from volmap_ros.config import OutputConfig, VolMapConfig
from volmap_ros.data.frames import DataSourceError, LabelledFrame, sort_by_sensor
from volmap_ros.errors import VolmapError
from volmap_ros.fusion import Extrinsic, Points, rings_from_elevation
from volmap_ros.volume import UNLABELLED


class LabelledCloudBag:
    """Bags that carry a labelled ``sensor_msgs/PointCloud2`` in the vehicle frame.

    Each message on ``topic`` is one frame. Fields: x, y, z (vehicle frame), ``label_field``
    (class index into the config's class_names; values >= K are ignored), and optionally
    intensity (else 0), sensor (uint8 index into the rig's sensors; else 0) and ring (the layer
    within that sensor; else derived from the elevation seen from that sensor). The segmenter's
    own ``/volmap/labels`` output has exactly this layout, so a cloud whose labels were
    corrected by hand can be trained on directly.
    """

    def __init__(self, config: VolMapConfig, paths: Sequence[str | os.PathLike],
                 topic: str = OutputConfig.topic, label_field: str = 'label') -> None:
        self.config = config
        self.paths = [Path(p) for p in paths]
        self.topic = topic
        self.label_field = label_field

    def __iter__(self) -> Iterator[LabelledFrame]:
        from rosbags.highlevel import AnyReader
        from rosbags.typesys import get_typestore, Stores

        from volmap_ros.pointcloud import read_points
        typestore = get_typestore(Stores.ROS2_JAZZY)
        for path in self.paths:
            try:
                with AnyReader([path], default_typestore=typestore) as reader:
                    connections = [c for c in reader.connections if c.topic == self.topic]
                    if not connections:
                        topics = sorted({c.topic for c in reader.connections})
                        raise DataSourceError(f'{path}: no topic {self.topic}; it has {topics}')
                    for number, (connection, _stamp, raw) in enumerate(
                            reader.messages(connections=connections)):
                        cloud = read_points(reader.deserialize(raw, connection.msgtype))
                        yield self.frame(cloud, f'labelled:{path.name}/{number}')
            except VolmapError:
                raise
            except Exception as error:  # noqa: BLE001 - rosbags raises many types for a bad bag
                text = ' '.join(str(error).split())[:300] or type(error).__name__
                raise DataSourceError(f'{path}: unreadable bag ({text}); volmap check-bag '
                                      'says where') from None

    def frame(self, cloud: np.ndarray, name: str = '') -> LabelledFrame:
        """One decoded vehicle-frame cloud (N,) structured -> :class:`LabelledFrame`."""
        names = cloud.dtype.names or ()
        for needed in ('x', 'y', 'z', self.label_field):
            if needed not in names:
                raise DataSourceError(f'{name}: labelled cloud has no {needed!r} field; '
                                      f'fields: {list(names)}')
        cloud = cloud.reshape(-1)
        xyz = np.stack([cloud[a] for a in 'xyz'], axis=1).astype(np.float32)
        finite = np.isfinite(xyz).all(axis=1)
        cloud, xyz = cloud[finite], xyz[finite]
        count = len(self.config.sensors)
        sensor = (cloud['sensor'].astype(np.int64) if 'sensor' in names
                  else np.zeros(len(cloud), np.int64))
        if (sensor >= count).any():
            raise DataSourceError(f'{name}: sensor index {int(sensor.max())} but the rig has '
                                  f'{count} sensors')
        layers = np.array([s.layers for s in self.config.sensors], np.uint16)[sensor]
        if 'ring' in names:
            ring = np.minimum(cloud['ring'].astype(np.int64), layers - 1).astype(np.uint16)
        else:
            ring = np.zeros(len(cloud), np.uint16)
            for index, s in enumerate(self.config.sensors):
                mine = sensor == index
                local = Extrinsic.from_sensor(s).inverse_apply(xyz[mine])
                ring[mine] = rings_from_elevation(local, s.vertical_angles_deg)
        intensity = (np.nan_to_num(cloud['intensity'].astype(np.float32))
                     if 'intensity' in names else np.zeros(len(cloud), np.float32))
        raw = cloud[self.label_field].astype(np.int64)
        labels = np.where((raw >= 0) & (raw < len(self.config.class_names)), raw,
                          UNLABELLED).astype(np.uint8)
        points = Points(xyz, intensity, ring, sensor.astype(np.uint8), layers)
        points, labels = sort_by_sensor(points, labels)
        return LabelledFrame(points, labels, name)
