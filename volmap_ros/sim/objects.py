"""Objects: their shapes made of parts (a car is wheels, body, cabin and plates; a pedestrian
legs, arms, torso and head), their KITTI sizes, their instance ids, and the table of labelled
objects (the ground-truth boxes).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from volmap_ros.sim.parts import CAR, CYCLIST, PartBuilder, PEDESTRIAN, TRUCK, VAN

# (mean, std) of length, width, height (m): the KITTI class means; sizes are clipped to 2.5 std.
SIZE_STATS: dict[int, tuple[tuple[float, float, float], tuple[float, float, float]]] = {
    CAR: ((3.9, 1.6, 1.5), (0.35, 0.10, 0.12)),
    VAN: ((5.1, 1.9, 2.2), (0.40, 0.12, 0.20)),
    TRUCK: ((10.1, 2.6, 3.3), (2.00, 0.15, 0.35)),
    PEDESTRIAN: ((0.8, 0.6, 1.8), (0.15, 0.07, 0.10)),
    CYCLIST: ((1.8, 0.6, 1.7), (0.15, 0.07, 0.10)),
}


def sample_size(rng: np.random.Generator, class_id: int) -> tuple[float, float, float]:
    """Length, width, height of a new object of ``class_id`` (KITTI means, clipped spread)."""
    mean, std = (np.asarray(v) for v in SIZE_STATS[class_id])
    size = mean + std * np.clip(rng.standard_normal(3), -2.5, 2.5)
    return tuple(float(v) for v in size)


def paint_reflectivity(rng: np.random.Generator) -> float:
    """Car paint: dark, mid-tone or white/silver."""
    tone = rng.choice(3, p=(0.35, 0.35, 0.30))
    low, high = ((0.06, 0.18), (0.18, 0.45), (0.45, 0.80))[tone]
    return float(rng.uniform(low, high))


def _wheels(b: PartBuilder, xs: Sequence[float], width: float, radius: float, wheel_w: float,
            label: int, instance: int) -> None:
    for x in xs:
        for side in (-1.0, 1.0):
            b.box((x, side * (width / 2 - wheel_w / 2), radius), (2 * radius, wheel_w, 2 * radius),
                  0.05, label, instance)


def _plates(b: PartBuilder, length: float, z: float, label: int, instance: int) -> None:
    """Retro-reflective number plates front and back."""
    for side in (-1.0, 1.0):
        b.box((side * (length / 2 - 0.01), 0.0, z), (0.02, 0.52, 0.12), 0.95, label, instance)


def add_object(b: PartBuilder, class_id: int, size: Sequence[float], instance: int,
               rng: np.random.Generator) -> None:
    """The parts of one object of ``size`` (l, w, h) in the builder's current frame."""
    length, width, height = size
    label = class_id
    if class_id == CAR:
        paint = paint_reflectivity(rng)
        belt = 0.58 * height
        _wheels(b, (length / 2 - 0.8, -length / 2 + 0.8), width, 0.32, 0.22, label, instance)
        b.box((0.0, 0.0, (0.28 + belt) / 2), (length, width, belt - 0.28), paint, label, instance)
        b.box((-0.06 * length, 0.0, (belt + height) / 2),
              (0.5 * length, 0.88 * width, height - belt), 0.5 * paint + 0.03, label, instance)
        _plates(b, length, 0.45, label, instance)
    elif class_id == VAN:
        paint = paint_reflectivity(rng)
        _wheels(b, (length / 2 - 0.85, -length / 2 + 0.9), width, 0.34, 0.24, label, instance)
        hood = 0.16 * length
        b.box((length / 2 - hood / 2, 0.0, 0.3 + 0.25 * height - 0.15),
              (hood, width * 0.96, 0.5 * height - 0.3), paint, label, instance)
        b.box((-hood / 2, 0.0, (0.32 + height) / 2), (length - hood, width, height - 0.32),
              paint, label, instance)
        _plates(b, length, 0.5, label, instance)
    elif class_id == TRUCK:
        paint = paint_reflectivity(rng)
        cab = 2.3
        _wheels(b, (length / 2 - 1.2, -length / 2 + 1.3, -length / 2 + 2.5), width, 0.5, 0.5,
                label, instance)
        b.box((length / 2 - cab / 2, 0.0, (0.55 + 0.92 * height) / 2),
              (cab, width, 0.92 * height - 0.55), paint, label, instance)
        trailer = length - cab - 0.4
        b.box((-length / 2 + trailer / 2, 0.0, (1.1 + height) / 2),
              (trailer, width, height - 1.1), float(rng.uniform(0.2, 0.7)), label, instance)
        b.box((-length / 2 + trailer / 2, 0.0, 0.8), (trailer, 0.6 * width, 0.6), 0.15, label,
              instance)
        _plates(b, length, 0.6, label, instance)
    elif class_id == PEDESTRIAN:
        cloth = float(rng.uniform(0.08, 0.6))
        stride = max(length / 2 - 0.2, 0.0) * float(rng.uniform(-1.0, 1.0))
        leg_top = 0.47 * height
        for side in (-1.0, 1.0):
            b.cylinder(side * stride, side * 0.09, 0.0, leg_top, 0.075, cloth, label, instance)
            b.cylinder(-0.5 * side * stride, side * (width / 2 - 0.05), 0.42 * height,
                       0.80 * height, 0.045, cloth, label, instance)
        b.ellipsoid((0.0, 0.0, 0.64 * height), (0.14, width / 2 - 0.1, 0.17 * height), cloth,
                    label, instance)
        b.ellipsoid((0.02, 0.0, height - 0.115), (0.1, 0.085, 0.115), 0.3, label, instance)
    elif class_id == CYCLIST:
        cloth = float(rng.uniform(0.08, 0.6))
        wheel = 0.34
        for x in (length / 2 - wheel, -length / 2 + wheel):
            b.box((x, 0.0, wheel), (2 * wheel, 0.05, 2 * wheel), 0.3, label, instance,
                  porosity=0.15)
        b.box((0.0, 0.0, 0.62), (length - 4 * wheel + 0.5, 0.05, 0.3), 0.4, label, instance)
        b.cylinder(-0.05, 0.0, 0.35, 0.55 * height, 0.08, cloth, label, instance)
        b.ellipsoid((0.08, 0.0, 0.72 * height), (0.28, width / 2 - 0.12, 0.15 * height), cloth,
                    label, instance, yaw=0.0)
        b.ellipsoid((0.25, 0.0, height - 0.12), (0.11, 0.09, 0.12), 0.3, label, instance)
    else:
        raise ValueError(f'no shape for class id {class_id}')


class IdAllocator:
    """Instance ids 1..65535 in order of creation (wrapping)."""

    def __init__(self) -> None:
        self._next = 0

    def take(self) -> int:
        value = self._next % 65535 + 1
        self._next += 1
        return value


@dataclass
class Objects:
    """K labelled objects (the ground-truth boxes) in the world frame.

    Attributes:
        class_id: (K,) uint8 internal class id.
        instance: (K,) uint16.
        center: (K, 3) float64 box centre.
        size: (K, 3) float64 length, width, height.
        yaw: (K,) float64 heading.
        speed: (K,) float64 m/s along the heading.
    """

    class_id: np.ndarray
    instance: np.ndarray
    center: np.ndarray
    size: np.ndarray
    yaw: np.ndarray
    speed: np.ndarray

    def __len__(self) -> int:
        return int(self.class_id.shape[0])

    @classmethod
    def empty(cls) -> 'Objects':
        return cls(np.zeros(0, np.uint8), np.zeros(0, np.uint16), np.zeros((0, 3)),
                   np.zeros((0, 3)), np.zeros(0), np.zeros(0))

    @classmethod
    def from_rows(cls, rows: Sequence[tuple[float, ...]]) -> 'Objects':
        """Rows of (class, instance, cx, cy, cz, l, w, h, yaw, speed)."""
        if not rows:
            return cls.empty()
        a = np.array(rows, dtype=np.float64)
        return cls(a[:, 0].astype(np.uint8), a[:, 1].astype(np.uint16), a[:, 2:5].copy(),
                   a[:, 5:8].copy(), a[:, 8].copy(), a[:, 9].copy())

    @classmethod
    def concat(cls, tables: Sequence['Objects']) -> 'Objects':
        tables = [t for t in tables if len(t)]
        if not tables:
            return cls.empty()
        return cls(*(np.concatenate([getattr(t, n) for t in tables])
                     for n in ('class_id', 'instance', 'center', 'size', 'yaw', 'speed')))
