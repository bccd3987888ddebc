"""Fusion: each sensor's points into the vehicle frame by its static extrinsic, then concatenated.

Free of ROS: it works on numpy structured arrays as decoded by :mod:`volmap_ros.pointcloud`.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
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

    def apply_columns(self, x: np.ndarray, y: np.ndarray, z: np.ndarray,
                      out: np.ndarray | None = None, late: tuple[int, ...] = ()) -> np.ndarray:
        """Sensor-frame coordinates, three (N,) float32 arrays (strided views are fine) ->
        vehicle-frame points (N, 3) float32, Fortran-ordered (each coordinate contiguous, as the
        volume encoder and the output cloud read them); ``out`` (3, N) float32 is filled if given.

        Scaled adds per point rather than ``xyz @ R.T``: numpy hands that (N, 3) x (3, 3)
        product to its multithreaded BLAS, which is slow for an inner dimension of 3, collapses
        (~40x) when other processes load the cores, and leaves BLAS threads spinning that take a
        core from the inference engine (KITTI inference 8.3 ms instead of 4.4 ms). ``late``: axes
        of :meth:`unit_rows` left without their translation (the caller adds it). Each output
        axis is ``((x * r0 + y * r1) + z * r2) + t`` in float32, with the terms whose rotation
        entry is 0 left out and a factor 1 not multiplied: the same floats for every finite
        point (a left-out ``y * 0`` is a signed zero, which ``+ t`` (t normalised to +0.0 when
        0) makes irrelevant; a non-finite input still makes some axis non-finite, as every
        column of a rotation has a non-zero entry). An identity rotation is three adds.
        """
        out = np.empty((3, x.shape[0]), np.float32) if out is None else out
        columns = (x, y, z)
        for axis, terms in enumerate(self.terms):
            value = out[axis]
            (first, factor), rest = terms[0], terms[1:]
            if factor == 1.0 and not rest:
                if axis in late:
                    np.copyto(value, columns[first])
                else:
                    np.add(columns[first], self.translation32[axis], out=value)
                continue
            if factor == 1.0:
                np.copyto(value, columns[first])
            else:
                np.multiply(columns[first], factor, out=value)
            for column, factor in rest:
                value += columns[column] if factor == 1.0 else columns[column] * factor
            value += self.translation32[axis]
        return out.T

    @cached_property
    def terms(self) -> list[list[tuple[int, np.float32]]]:
        """Per output axis, the (input column, float32 factor) of its non-zero rotation
        entries."""
        rotation = self.rotation.astype(np.float32)
        return [[(j, rotation[i, j]) for j in range(3) if rotation[i, j] != 0] for i in range(3)]

    @cached_property
    def translation32(self) -> np.ndarray:
        """(3,) float32 translation, -0.0 made +0.0."""
        return self.translation.astype(np.float32) + np.float32(0.0)

    def unit_rows(self) -> tuple[int, ...]:
        """The output axes whose rotation row is a unit vector and whose translation is not 0."""
        return tuple(axis for axis, terms in enumerate(self.terms)
                     if len(terms) == 1 and terms[0][1] == 1.0
                     and self.translation32[axis] != 0)

    def passthrough(self, late: tuple[int, ...] = ()) -> tuple[int | None, ...]:
        """Per input column, an output axis that is that column bit for bit (rotation row a
        unit vector, and translation 0 (a -0.0 may come out +0.0) or in ``late``: not added
        yet), else None."""
        found: list[int | None] = [None, None, None]
        for axis, terms in enumerate(self.terms):
            if (len(terms) == 1 and terms[0][1] == 1.0
                    and (self.translation32[axis] == 0 or axis in late)):
                found[terms[0][0]] = axis
        return tuple(found)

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

    The layer boundaries are the midpoints between neighbouring vertical angles. Each point's
    signed squared slope ``key = z * |z| / (x^2 + y^2)`` (float32; monotonic in the elevation, no
    square root, no arctangent) is compared with the boundaries, as ``searchsorted(boundaries,
    key)`` would, by a table lookup: the top 20 bits of the key's float32 bit pattern (sign,
    exponent, 11 mantissa bits) index a table of 2**20 rings. A bin whose float32 values all lie
    between the same two boundaries holds that ring; the few bins that contain a boundary hold
    :data:`EXACT` and their points are resolved by a binary search. Infinities and NaN (a point at
    the origin: elevation 0) are bins like any other, so there is no clip and no NaN test: one
    shift, one gather and a handful of exceptions per point, bit for bit the binary search.
    The table is built on the first call and shared by every sensor with the same angles.
    """

    SHIFT = 12
    EXACT = np.uint16(0xFFFF)
    _tables: dict[tuple[float, ...], np.ndarray] = {}

    def __init__(self, vertical_angles_deg: Sequence[float]) -> None:
        angles = np.asarray(vertical_angles_deg, dtype=np.float64)
        self.layers = int(angles.size)
        self._key = tuple(float(a) for a in angles)
        if self.layers < 2:
            return
        tangent = np.tan(np.deg2rad((angles[1:] + angles[:-1]) / 2))
        self.boundaries = (tangent * np.abs(tangent)).astype(np.float32)  # (L - 1,) ascending

    @property
    def table(self) -> np.ndarray:
        """(2**(32 - SHIFT),) uint16: the ring of each bin of key bits, EXACT where it varies."""
        table = self._tables.get(self._key)
        if table is None:
            table = self._tables[self._key] = self._build_table()
        return table

    def _build_table(self) -> np.ndarray:
        low_bits = (1 << self.SHIFT) - 1
        start = np.arange(1 << (32 - self.SHIFT), dtype=np.uint32) << np.uint32(self.SHIFT)
        first, last = start.view(np.float32), (start | np.uint32(low_bits)).view(np.float32)
        # Positive keys grow with their bits, negative ones shrink; NaN counts as 0 (above).
        lowest = np.nan_to_num(np.where(start >> 31, last, first), nan=0.0, posinf=np.inf,
                               neginf=-np.inf)
        highest = np.nan_to_num(np.where(start >> 31, first, last), nan=0.0, posinf=np.inf,
                                neginf=-np.inf)
        ring_low = np.searchsorted(self.boundaries, lowest)
        ring_high = np.searchsorted(self.boundaries, highest)
        table = ring_low.astype(np.uint16)
        # (The +inf and -inf bins also hold NaNs, which count as 0: exact unless the rings of
        # 0 and of the infinity agree.)
        table[ring_low != ring_high] = self.EXACT
        return table

    def __call__(self, x: np.ndarray, y: np.ndarray, z: np.ndarray) -> np.ndarray:
        """Sensor-frame coordinates, three (N,) float32 arrays (strided views are fine) ->
        (N,) uint16 ring."""
        if self.layers < 2:
            return np.zeros(x.shape[0], np.uint16)
        x, y, z = (a if a.dtype == np.float32 else a.astype(np.float32) for a in (x, y, z))
        with np.errstate(over='ignore', divide='ignore', invalid='ignore', under='ignore'):
            key = np.multiply(x, x)
            scratch = np.multiply(y, y)
            key += scratch
            np.abs(z, out=scratch)
            scratch *= z
            np.divide(scratch, key, out=key)
        # The bin as an int64 index (take converts any other index type in a pass of its own).
        bits = np.right_shift(key.view(np.uint32), np.uint32(self.SHIFT),
                              out=np.empty(key.shape, np.int64))
        ring = self.table.take(bits)
        exact = np.flatnonzero(ring == self.EXACT)
        if exact.size:
            ring[exact] = self.exact(x[exact], y[exact], z[exact])
        return ring

    def exact(self, x: np.ndarray, y: np.ndarray, z: np.ndarray) -> np.ndarray:
        """The reference: (N,) float32 x, y, z -> (N,) uint16 ``searchsorted(boundaries, key)``
        with the key computed as in :meth:`__call__`, NaN as 0."""
        with np.errstate(over='ignore', divide='ignore', invalid='ignore', under='ignore'):
            x, y, z = (np.asarray(a, np.float32) for a in (x, y, z))
            key = x * x
            key += y * y
            key = (z * np.abs(z)) / key
        key[np.isnan(key)] = 0.0
        return np.searchsorted(self.boundaries, key).astype(np.uint16)


def _all_finite(values: np.ndarray) -> bool:
    """Whether a non-empty float array holds no NaN or Inf: its maximum and minimum are finite
    (two SIMD reductions, no (N,) mask; NaN propagates through both)."""
    return bool(np.isfinite(values.max()) and np.isfinite(values.min()))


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


def _field_as(cloud: np.ndarray, name: str, dtype: type | None) -> np.ndarray:
    """The (N,) field ``name`` (its first element where count > 1) as ``dtype`` (None: as it
    is); a strided view of the cloud where no conversion is needed."""
    column = cloud[name]
    if column.ndim > 1:  # a field with count > 1: take its first element
        column = column[:, 0]
    return column if dtype is None else column.astype(dtype, copy=False)


@dataclass
class SensorTransformResult:
    """What :meth:`SensorFrontend.to_vehicle` made of one cloud."""

    points: Points
    dropped_nonfinite: int
    dropped_far: int = 0


def drop_far(result: SensorTransformResult, origin: np.ndarray, limit: float
             ) -> SensorTransformResult:
    """``result`` without its points farther than ``limit`` metres from ``origin`` ((3,), the
    sensor's position in the vehicle frame), counted in ``dropped_far``. The test per point
    runs only when the points' bounding box reaches past ``limit`` (most clouds: two
    reductions)."""
    xyz = result.points.xyz
    if not len(xyz):
        return result
    corner = np.maximum(np.abs(xyz.min(axis=0) - origin), np.abs(xyz.max(axis=0) - origin))
    if float(np.sqrt(np.sum(corner.astype(np.float64) ** 2))) <= limit:
        return result
    offsets = xyz.astype(np.float64) - origin
    near = np.einsum('ij,ij->i', offsets, offsets) <= limit * limit
    far = int(near.size - np.count_nonzero(near))
    return SensorTransformResult(result.points.select(near), result.dropped_nonfinite,
                                 result.dropped_far + far)


class SensorFrontend:
    """Turns one sensor's decoded cloud into vehicle-frame :class:`Points` on arrival."""

    def __init__(self, sensor: SensorConfig, index: int) -> None:
        self.sensor = sensor
        self.index = index
        self.extrinsic = Extrinsic.from_sensor(sensor)
        self.rings = RingTable(sensor.vertical_angles_deg)
        # Rows that are a sensor column plus a translation: while the ring (of the sensor's
        # coordinates) is taken, they are that column, and get the translation after it.
        self._late_translation = self.extrinsic.unit_rows()
        self._passthrough = self.extrinsic.passthrough(self._late_translation)
        # How often each input column is read, without and with the ring from elevation (x
        # and y once, z twice, unless an output row is them): read more than once -> copied.
        reads = [sum(1 for terms in self.extrinsic.terms for j, _ in terms if j == c)
                 for c in range(3)]
        self._reads = {False: reads, True: [
            r + (extra if self._passthrough[c] is None else 0)
            for c, (r, extra) in enumerate(zip(reads, (1, 1, 2)))]}

    def to_vehicle(self, cloud: np.ndarray) -> SensorTransformResult:
        """Structured array with x, y, z (and optionally intensity, ring) -> vehicle frame.

        Points with a NaN or Inf coordinate, before or after the transform (a finite float32
        near its maximum can overflow), are dropped and counted. A missing intensity is
        zero; a missing ring is derived from the elevation angle. A ring outside the sensor's
        configured layers is clipped to the top layer.

        The coordinates are read from the cloud's fields (strided views of the message) by the
        transform itself; a column is copied to contiguous memory first only where it is read
        more than once. The finiteness test is the maximum and minimum of the transformed
        points (a non-finite input makes an output axis non-finite, so one test covers both);
        the per-point test runs only when they are not finite.
        """
        names = cloud.dtype.names or ()
        missing = [axis for axis in ('x', 'y', 'z') if axis not in names]
        if missing:
            raise PointFieldError(f'cloud has no {"/".join(missing)} field; fields: '
                                  f'{list(names)}')
        cloud = cloud.reshape(-1)
        n = cloud.shape[0]
        columns = [_field_as(cloud, axis, np.float32) for axis in 'xyz']
        derive = 'ring' not in names and self.rings.layers >= 2
        passthrough = self._passthrough if derive else (None, None, None)
        columns = [np.ascontiguousarray(c) if r > 1 else c
                   for c, r in zip(columns, self._reads[derive])]
        out = np.empty((3, n), np.float32)
        late = self._late_translation if derive else ()
        with np.errstate(over='ignore', invalid='ignore'):
            self.extrinsic.apply_columns(*columns, out=out, late=late)
        if 'intensity' in names:
            intensity = np.array(_field_as(cloud, 'intensity', np.float32), np.float32)
            if n and not _all_finite(intensity):
                intensity[~np.isfinite(intensity)] = 0.0
        else:
            intensity = np.zeros(n, np.float32)
        if 'ring' in names:
            ring = _field_as(cloud, 'ring', None)
            if ring.dtype == np.uint16:
                ring = np.minimum(ring, np.uint16(max(self.sensor.layers - 1, 0)))
            else:
                ring = np.clip(ring.astype(np.int64), 0, self.sensor.layers - 1)
                ring = ring.astype(np.uint16)
        elif derive:
            source = [columns[c] if passthrough[c] is None else out[passthrough[c]]
                      for c in range(3)]
            ring = self.rings(*source)
            for axis in late:  # the rows that were the sensor's columns until now
                out[axis] += self.extrinsic.translation32[axis]
        else:
            ring = np.zeros(n, np.uint16)
        dropped = 0
        if n and not _all_finite(out):
            finite = np.isfinite(out).all(axis=0)
            dropped = int(n - np.count_nonzero(finite))
            if dropped:
                keep = np.flatnonzero(finite)
                out = np.ascontiguousarray(out[:, keep])
                intensity, ring = intensity[keep], ring[keep]
                n -= dropped
        points = Points(
            xyz=out.T,
            intensity=intensity,
            ring=ring,
            sensor=np.full(n, self.index, np.uint8),
            layers=np.full(n, self.sensor.layers, np.uint16),
        )
        return SensorTransformResult(points, dropped)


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
