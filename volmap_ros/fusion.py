"""Fusion: each sensor's points into the vehicle frame by its static extrinsic, then concatenated.

Free of ROS: it works on numpy structured arrays as decoded by :mod:`volmap_ros.pointcloud`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from volmap_ros.config import SensorConfig
from volmap_ros.errors import VolmapError


class PointFieldError(VolmapError, ValueError):
    """A decoded cloud lacks a field the pipeline needs (x, y, z)."""


def rotation_from_rpy(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Rotation matrix Rz(yaw) @ Ry(pitch) @ Rx(roll) from angles in radians; shape (3, 3)."""
    cr, sr = np.cos(roll), np.sin(roll)
    cp, sp = np.cos(pitch), np.sin(pitch)
    cy, sy = np.cos(yaw), np.sin(yaw)
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ], dtype=np.float64)


def quaternion_from_rpy(roll: float, pitch: float,
                        yaw: float) -> tuple[float, float, float, float]:
    """Quaternion (x, y, z, w) of the same rotation as :func:`rotation_from_rpy`."""
    cr, sr = np.cos(roll / 2), np.sin(roll / 2)
    cp, sp = np.cos(pitch / 2), np.sin(pitch / 2)
    cy, sy = np.cos(yaw / 2), np.sin(yaw / 2)
    return (float(sr * cp * cy - cr * sp * sy), float(cr * sp * cy + sr * cp * sy),
            float(cr * cp * sy - sr * sp * cy), float(cr * cp * cy + sr * sp * sy))


@dataclass(frozen=True)
class Extrinsic:
    """Static sensor -> vehicle transform: ``p_vehicle = rotation @ p_sensor + translation``."""

    rotation: np.ndarray      # (3, 3) float64
    translation: np.ndarray   # (3,) float64

    @classmethod
    def from_sensor(cls, sensor: SensorConfig) -> 'Extrinsic':
        roll, pitch, yaw = np.deg2rad(sensor.rotation_rpy_deg)
        return cls(rotation_from_rpy(roll, pitch, yaw),
                   np.asarray(sensor.translation, dtype=np.float64))

    def apply(self, xyz: np.ndarray) -> np.ndarray:
        """Sensor-frame points (N, 3) -> vehicle-frame points (N, 3) float32."""
        xyz = xyz.astype(np.float32, copy=False)
        return self.apply_columns(xyz[:, 0], xyz[:, 1], xyz[:, 2])

    def apply_columns(self, x: np.ndarray, y: np.ndarray, z: np.ndarray) -> np.ndarray:
        """Sensor-frame coordinates, three (N,) float32 arrays -> vehicle-frame points (N, 3)
        float32, Fortran-ordered (each coordinate contiguous, as the volume encoder and the
        output cloud read them).

        Nine scaled adds per point rather than ``xyz @ R.T``: numpy hands that (N, 3) x (3, 3)
        product to its multithreaded BLAS, which is slow for an inner dimension of 3, collapses
        (~40x) when other processes load the cores, and leaves BLAS threads spinning that take a
        core from the inference engine (KITTI inference 8.3 ms instead of 4.4 ms).
        """
        rotation = self.rotation.astype(np.float32)
        translation = self.translation.astype(np.float32)
        out = np.empty((3, x.shape[0]), np.float32)
        scratch = np.empty(x.shape[0], np.float32)
        for axis in range(3):  # the three output axes, not the points
            row, value = rotation[axis], out[axis]
            np.multiply(x, row[0], out=value)
            value += np.multiply(y, row[1], out=scratch)
            value += np.multiply(z, row[2], out=scratch)
            value += translation[axis]
        return out.T

    def inverse_apply(self, xyz: np.ndarray) -> np.ndarray:
        """Vehicle-frame points (N, 3) -> sensor-frame points (N, 3) float32."""
        shifted = xyz.astype(np.float64) - self.translation
        return (shifted @ self.rotation).astype(np.float32)

    def as_matrix(self) -> np.ndarray:
        """Homogeneous (4, 4) float64."""
        matrix = np.eye(4)
        matrix[:3, :3] = self.rotation
        matrix[:3, 3] = self.translation
        return matrix


@dataclass
class Points:
    """A set of points in one frame, with what the volume needs per point.

    Attributes:
        xyz: (N, 3) float32 coordinates.
        intensity: (N,) float32, in the sensor's units (normalised by the volume encoder).
        ring: (N,) uint16 layer index, 0 = lowest vertical angle of its sensor.
        sensor: (N,) uint8 index of the sensor in the rig config.
        layers: (N,) uint16 number of layers of the point's sensor (for channel binning).
    """

    xyz: np.ndarray
    intensity: np.ndarray
    ring: np.ndarray
    sensor: np.ndarray
    layers: np.ndarray

    def __len__(self) -> int:
        return int(self.xyz.shape[0])

    @classmethod
    def empty(cls) -> 'Points':
        return cls(np.zeros((0, 3), np.float32), np.zeros(0, np.float32), np.zeros(0, np.uint16),
                   np.zeros(0, np.uint8), np.zeros(0, np.uint16))

    def select(self, mask_or_index: np.ndarray) -> 'Points':
        return Points(self.xyz[mask_or_index], self.intensity[mask_or_index],
                      self.ring[mask_or_index], self.sensor[mask_or_index],
                      self.layers[mask_or_index])


def rings_from_elevation(xyz_sensor: np.ndarray, vertical_angles_deg: Sequence[float]
                         ) -> np.ndarray:
    """Layer of each point from its elevation angle in the sensor frame: the nearest configured
    vertical angle. xyz_sensor (N, 3) -> (N,) uint16."""
    angles = np.asarray(vertical_angles_deg, dtype=np.float64)
    if angles.size == 1:
        return np.zeros(xyz_sensor.shape[0], np.uint16)
    x, y, z = (xyz_sensor[:, i].astype(np.float32) for i in range(3))
    midpoints = np.deg2rad((angles[1:] + angles[:-1]) / 2)
    # Compare slopes z / r with tan(midpoints) rather than atan2(z, r) with the midpoints: the
    # same order (tan rises over (-90, 90) degrees), without an arctan per point, in float32.
    with np.errstate(divide='ignore', invalid='ignore', over='ignore'):
        slope = z / np.hypot(x, y)
    slope[np.isnan(slope)] = 0.0  # a point at the origin: atan2(0, 0) = 0
    return np.searchsorted(np.tan(midpoints).astype(np.float32), slope).astype(np.uint16)


def _field_as(cloud: np.ndarray, name: str, dtype: type) -> np.ndarray:
    column = cloud[name]
    if column.ndim > 1:  # a field with count > 1: take its first element
        column = column[:, 0]
    return column.astype(dtype, copy=False)


@dataclass
class SensorTransformResult:
    """What :meth:`SensorFrontend.to_vehicle` made of one cloud."""

    points: Points
    dropped_nonfinite: int


class SensorFrontend:
    """Turns one sensor's decoded cloud into vehicle-frame :class:`Points` on arrival."""

    def __init__(self, sensor: SensorConfig, index: int) -> None:
        self.sensor = sensor
        self.index = index
        self.extrinsic = Extrinsic.from_sensor(sensor)

    def to_vehicle(self, cloud: np.ndarray) -> SensorTransformResult:
        """Structured array with x, y, z (and optionally intensity, ring) -> vehicle frame.

        Points with a NaN or Inf coordinate, before or after the transform (a finite float32
        near its maximum can overflow), are dropped and counted. A missing intensity is
        zero; a missing ring is derived from the elevation angle. A ring outside the sensor's
        configured layers is clipped to the top layer.
        """
        names = cloud.dtype.names or ()
        missing = [axis for axis in ('x', 'y', 'z') if axis not in names]
        if missing:
            raise PointFieldError(f'cloud has no {"/".join(missing)} field; fields: '
                                  f'{list(names)}')
        cloud = cloud.reshape(-1)
        # Contiguous copies of the coordinates (the fields are strided views of the message);
        # per column, as np.isfinite(xyz).all(axis=1) reduces over a length-3 axis, ~6x slower.
        x, y, z = (np.ascontiguousarray(_field_as(cloud, axis, np.float32)) for axis in 'xyz')
        finite = np.isfinite(x) & np.isfinite(y) & np.isfinite(z)
        dropped = int(finite.size - np.count_nonzero(finite))
        if dropped:
            cloud = cloud[finite]
            x, y, z = x[finite], y[finite], z[finite]
        n = x.shape[0]
        if 'intensity' in names:
            intensity = _field_as(cloud, 'intensity', np.float32)
            intensity = np.nan_to_num(intensity, nan=0.0, posinf=0.0, neginf=0.0)
        else:
            intensity = np.zeros(n, np.float32)
        if 'ring' in names:
            ring = _field_as(cloud, 'ring', np.int64)
            ring = np.clip(ring, 0, self.sensor.layers - 1).astype(np.uint16)
        else:
            ring = rings_from_elevation(np.vstack([x, y, z]).T, self.sensor.vertical_angles_deg)
        with np.errstate(over='ignore', invalid='ignore'):
            xyz = self.extrinsic.apply_columns(x, y, z)
        # Finite float32 input near 3e38 overflows to Inf in the transform: drop those too.
        finite = np.isfinite(xyz[:, 0]) & np.isfinite(xyz[:, 1]) & np.isfinite(xyz[:, 2])
        overflowed = int(n - np.count_nonzero(finite))
        if overflowed:
            xyz, intensity, ring = xyz[finite], intensity[finite], ring[finite]
            n -= overflowed
        points = Points(
            xyz=xyz,
            intensity=intensity,
            ring=ring,
            sensor=np.full(n, self.index, np.uint8),
            layers=np.full(n, self.sensor.layers, np.uint16),
        )
        return SensorTransformResult(points, dropped + overflowed)


def fuse(clouds: Sequence[Points | None]) -> Points:
    """Concatenate vehicle-frame point sets (None = sensor missing this cycle)."""
    present = [c for c in clouds if c is not None and len(c)]
    if not present:
        return Points.empty()
    if len(present) == 1:
        return present[0]
    return Points(
        xyz=np.concatenate([c.xyz for c in present]),
        intensity=np.concatenate([c.intensity for c in present]),
        ring=np.concatenate([c.ring for c in present]),
        sensor=np.concatenate([c.sensor for c in present]),
        layers=np.concatenate([c.layers for c in present]),
    )
