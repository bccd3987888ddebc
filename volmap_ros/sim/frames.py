"""What the simulator produces: per-sensor scans with ground truth, and frames of them.

These types are shared by the simulator (in-memory frames) and :mod:`volmap_ros.bagio` (frames
read back from a bag), so training, evaluation and replay see the same structure either way.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

POINT_DTYPE = np.dtype([
    ('x', '<f4'), ('y', '<f4'), ('z', '<f4'), ('intensity', '<f4'), ('ring', '<u2'),
    ('time', '<f4'),
])
"""A simulated LiDAR point in its sensor frame; ``time`` is seconds after the scan's stamp."""

GT_DTYPE = np.dtype([('label', 'u1'), ('instance', '<u2')])
"""Per-point ground truth as recorded in the bag: class id and instance id (0 = none)."""

BOX_DTYPE = np.dtype([
    ('class_id', 'u1'), ('instance', '<u2'), ('center', '<f4', (3,)), ('size', '<f4', (3,)),
    ('yaw', '<f4'),
])
"""A 3D box in base_link: centre xyz (m), size length, width, height (m), yaw (rad, about z)."""


@dataclass
class SensorScan:
    """One sensor's cloud of one frame.

    Attributes:
        sensor: the sensor's name in the rig config (``S1``).
        frame_id: the sensor's TF frame (``lidar_s1``); ``points`` are in this frame.
        stamp_ns: the header stamp: frame stamp + the sensor's ``stamp_offset``.
        points: (N,) structured array with at least x, y, z (POINT_DTYPE when simulated).
        labels: (N,) uint8 class id of each point (``class_names`` index), or None without GT.
        instances: (N,) uint16 instance id of each point, 0 = no object; None without GT.
        world_from_sensor: (4, 4) float64 sensor pose in the simulator's world (odom) frame at
            ``stamp_ns``; None when unknown (read back from a bag).
    """

    sensor: str
    frame_id: str
    stamp_ns: int
    points: np.ndarray
    labels: np.ndarray | None = None
    instances: np.ndarray | None = None
    world_from_sensor: np.ndarray | None = None

    def __len__(self) -> int:
        return int(self.points.shape[0])


@dataclass
class SimFrame:
    """One 10 Hz frame of the rig.

    Attributes:
        index: frame number, 0 for the first frame of a sequence.
        stamp_ns: the frame time (ns since the epoch); sensor stamps are offset from it.
        clouds: one scan per sensor in rig order (``config.sensors``).
        boxes: (M,) BOX_DTYPE, every object near the ego at ``stamp_ns``, in base_link.
        world_from_base: (4, 4) float64 ego pose in the world (odom) frame at ``stamp_ns``.
    """

    index: int
    stamp_ns: int
    clouds: list[SensorScan]
    boxes: np.ndarray = field(default_factory=lambda: np.zeros(0, BOX_DTYPE))
    world_from_base: np.ndarray = field(default_factory=lambda: np.eye(4))

    @property
    def num_points(self) -> int:
        return sum(len(c) for c in self.clouds)
