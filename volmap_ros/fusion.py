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


class RingTable:
    """Ring from elevation for one sensor: the nearest configured vertical angle, by a lookup.

    The layer boundaries are the midpoints between neighbouring vertical angles. Instead of an
    angle (or a binary search) per point, each point's signed squared slope
    ``z * |z| / (x^2 + y^2)`` (monotonic in the elevation, no square root, no arctangent) is
    quantised into BINS bins whose ring is precomputed. The few bins that contain a boundary are
    resolved exactly by a binary search over the points that fall in them, so the result is the
    same as comparing each point's slope with the boundaries: one multiply-add, one gather and a
    handful of exceptions per point (about 4 x faster than ``searchsorted`` on 120k points).
    """

    BINS = 1 << 14

    def __init__(self, vertical_angles_deg: Sequence[float]) -> None:
        angles = np.asarray(vertical_angles_deg, dtype=np.float64)
        self.layers = int(angles.size)
        if self.layers < 2:
            return
        tangent = np.tan(np.deg2rad((angles[1:] + angles[:-1]) / 2))
        self.boundaries = (tangent * np.abs(tangent)).astype(np.float32)  # (L - 1,) ascending
        low, high = float(self.boundaries[0]), float(self.boundaries[-1])
        margin = 0.05 * (high - low) + 1e-6
        self.origin = np.float32(low - margin)
        self.scale = np.float32((self.BINS - 1) / (high - low + 2 * margin))
        # Bin b holds the keys k with floor((k - origin) * scale) = b, clipped to [0, BINS - 1].
        edges = (np.arange(self.BINS + 1, dtype=np.float64) / float(self.scale)
                 + float(self.origin)).astype(np.float32)
        first = np.searchsorted(self.boundaries, edges[:-1]).astype(np.uint16)
        last = np.searchsorted(self.boundaries, edges[1:]).astype(np.uint16)
        first[0], last[-1] = 0, self.layers - 1  # the clipped end bins hold everything beyond
        self.ring_of_bin = first
        self.exact_bins = first != last

    def __call__(self, x: np.ndarray, y: np.ndarray, z: np.ndarray) -> np.ndarray:
        """Sensor-frame coordinates, three (N,) float32 arrays -> (N,) uint16 ring."""
        if self.layers < 2:
            return np.zeros(x.shape[0], np.uint16)
        with np.errstate(over='ignore', divide='ignore', invalid='ignore'):
            key = x * x
            key += y * y
            np.divide(z * np.abs(z), key, out=key)
        key[np.isnan(key)] = 0.0  # a point at the origin: elevation 0
        position = key - self.origin
        position *= self.scale
        np.clip(position, 0, self.BINS - 1, out=position)
        bins = position.astype(np.int32)
        ring = self.ring_of_bin[bins]
        exact = np.flatnonzero(self.exact_bins[bins])
        if exact.size:
            ring[exact] = np.searchsorted(self.boundaries, key[exact])
        return ring


def rings_from_elevation(xyz_sensor: np.ndarray, vertical_angles_deg: Sequence[float]
                         ) -> np.ndarray:
    """Layer of each point from its elevation angle in the sensor frame: the nearest configured
    vertical angle. xyz_sensor (N, 3) -> (N,) uint16 (see :class:`RingTable`)."""
    x, y, z = (np.ascontiguousarray(xyz_sensor[:, i], dtype=np.float32) for i in range(3))
    return RingTable(vertical_angles_deg)(x, y, z)


def rings_from_elevation_and_offsets(xyz: np.ndarray, angles_deg: Sequence[float],
                                     offsets_m: Sequence[float]) -> np.ndarray:
    """Ring of each point (N, 3), sensor frame, for lasers at elevation ``angles_deg`` (L,)
    emitting from ``offsets_m`` (L,) above the origin: the laser whose line
    z = offset + range * tan(elevation) passes nearest at the point's range; -> (N,) int64.

    The lines must be ordered at every range (true of the HDL-64E: a higher laser has a larger
    elevation and an offset at least as large), so a bisection over the L lasers (log2 L
    vectorised steps) finds the ring without an (N, L) table.
    """
    angles = np.asarray(angles_deg, np.float64)
    offsets = np.asarray(offsets_m, np.float64)
    if angles.shape != offsets.shape:
        raise ValueError(f'offsets_m: needs {angles.size} values, got {offsets.size}')
    n = xyz.shape[0]
    if angles.size == 1 or n == 0:
        return np.zeros(n, np.int64)
    reach = np.hypot(xyz[:, 0], xyz[:, 1]).astype(np.float64)
    z = xyz[:, 2].astype(np.float64)
    mid_offset = (offsets[1:] + offsets[:-1]) / 2
    mid_slope = (np.tan(np.deg2rad(angles[1:])) + np.tan(np.deg2rad(angles[:-1]))) / 2
    low = np.zeros(n, np.int64)                    # ring >= low
    high = np.full(n, angles.size - 1, np.int64)   # ring <= high
    while True:
        active = low < high
        if not active.any():
            return low
        mid = (low + high) // 2
        above = z > mid_offset[mid] + reach * mid_slope[mid]   # above boundary mid | mid + 1
        low = np.where(active & above, mid + 1, low)
        high = np.where(active & ~above, mid, high)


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
        self.rings = RingTable(sensor.vertical_angles_deg)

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
            ring = self.rings(x, y, z)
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
