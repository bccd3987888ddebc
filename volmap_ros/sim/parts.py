"""The tables of what can be hit: parts, their kinds and the class ids they carry.

Everything that can be hit is a *part*: an oriented box, an upright cylinder or an ellipsoid,
each with a yaw about z, a surface reflectivity, an optional porosity (vegetation, fences, bicycle
wheels: a ray entering the part is stopped after an exponentially distributed depth, or passes)
and the class and instance of the object it belongs to. Objects are made of several parts
(:mod:`volmap_ros.sim.objects`).
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Sequence

import numpy as np

from volmap_ros.config import DEFAULT_CLASS_NAMES

# Part kinds.
BOX = 0
CYLINDER = 1
ELLIPSOID = 2

# Internal class ids (config.DEFAULT_CLASS_NAMES order); remapped by name to the rig's classes.
BACKGROUND = 0
CAR = 1
VAN = 2
TRUCK = 3
PEDESTRIAN = 4
CYCLIST = 5
SIM_CLASS_NAMES = DEFAULT_CLASS_NAMES
SELF = 254
"""Label of the ego vehicle's own body: it absorbs rays (self-occlusion) and yields no points."""


@dataclass
class Parts:
    """A table of P primitives, in the world frame unless said otherwise.

    Attributes:
        kind: (P,) uint8 BOX, CYLINDER or ELLIPSOID.
        center: (P, 3) float64 centre.
        half: (P, 3) float64 half extents (box), radii (ellipsoid) or (r, r, half height)
            (cylinder).
        yaw: (P,) float64 rotation about z (rad).
        reflectivity: (P,) float64 surface reflectivity in [0, 1].
        porosity: (P,) float64 mean free path (m) inside a porous part; 0 = solid.
        label: (P,) uint8 internal class id (SELF for the ego body).
        instance: (P,) uint16 object instance id, 0 = none.
        owner: (P,) int32 index of the owning agent for agent parts in local coordinates,
            -1 otherwise.
    """

    kind: np.ndarray
    center: np.ndarray
    half: np.ndarray
    yaw: np.ndarray
    reflectivity: np.ndarray
    porosity: np.ndarray
    label: np.ndarray
    instance: np.ndarray
    owner: np.ndarray

    def __len__(self) -> int:
        return int(self.kind.shape[0])

    @classmethod
    def empty(cls) -> 'Parts':
        return cls(np.zeros(0, np.uint8), np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0),
                   np.zeros(0), np.zeros(0), np.zeros(0, np.uint8), np.zeros(0, np.uint16),
                   np.zeros(0, np.int32))

    @classmethod
    def concat(cls, tables: Sequence['Parts']) -> 'Parts':
        tables = [t for t in tables if len(t)]
        if not tables:
            return cls.empty()
        if len(tables) == 1:
            return tables[0]
        return cls(*(np.concatenate([getattr(t, name) for t in tables])
                     for name in PART_FIELDS))

    def select(self, index: np.ndarray) -> 'Parts':
        return Parts(*(getattr(self, name)[index] for name in PART_FIELDS))

    def bounding_radius(self) -> np.ndarray:
        """(P,) radius of a sphere about ``center`` that holds each part."""
        radius = np.linalg.norm(self.half, axis=1)
        round_part = self.kind != BOX
        radius[round_part] = np.where(
            self.kind[round_part] == CYLINDER,
            np.hypot(self.half[round_part, 0], self.half[round_part, 2]),
            self.half[round_part].max(axis=1))
        return radius

    def placed(self, position: np.ndarray, heading: np.ndarray) -> 'Parts':
        """Local agent parts -> world: agent ``owner`` stands at ``position`` (A, 3) with yaw
        ``heading`` (A,); returns a table with owner -1."""
        pos = position[self.owner]
        cos, sin = np.cos(heading[self.owner]), np.sin(heading[self.owner])
        x, y = self.center[:, 0], self.center[:, 1]
        center = np.stack([pos[:, 0] + cos * x - sin * y, pos[:, 1] + sin * x + cos * y,
                           pos[:, 2] + self.center[:, 2]], axis=1)
        return Parts(self.kind, center, self.half, self.yaw + heading[self.owner],
                     self.reflectivity, self.porosity, self.label, self.instance,
                     np.full(len(self), -1, np.int32))


PART_FIELDS = ('kind', 'center', 'half', 'yaw', 'reflectivity', 'porosity', 'label', 'instance',
               'owner')


class PartBuilder:
    """Collects parts one at a time (a few dozen per object or segment) into a :class:`Parts`.

    Coordinates are given in a current frame (``set_frame``): a position on the ground and a
    heading, so object shapes can be written in their own coordinates (x forward, z up from the
    ground, origin at the box's bottom centre).
    """

    def __init__(self) -> None:
        self._rows: list[tuple[float, ...]] = []
        self.set_frame(0.0, 0.0, 0.0, 0.0)

    def set_frame(self, x: float, y: float, z: float, yaw: float, owner: int = -1) -> None:
        self._origin = (float(x), float(y), float(z))
        self._yaw = float(yaw)
        self._cos, self._sin = math.cos(yaw), math.sin(yaw)
        self._owner = owner

    def _add(self, kind: int, center: Sequence[float], half: Sequence[float], yaw: float,
             reflectivity: float, porosity: float, label: int, instance: int) -> None:
        lx, ly, lz = center
        ox, oy, oz = self._origin
        self._rows.append((kind, ox + self._cos * lx - self._sin * ly,
                           oy + self._sin * lx + self._cos * ly, oz + lz, half[0], half[1],
                           half[2], self._yaw + yaw, min(max(reflectivity, 0.0), 1.0),
                           porosity, label, instance, self._owner))

    def box(self, center: Sequence[float], size: Sequence[float], reflectivity: float,
            label: int = BACKGROUND, instance: int = 0, yaw: float = 0.0,
            porosity: float = 0.0) -> None:
        """A box of ``size`` (length, width, height) centred at ``center``."""
        self._add(BOX, center, [s / 2 for s in size], yaw, reflectivity, porosity, label,
                  instance)

    def cylinder(self, x: float, y: float, z0: float, z1: float, radius: float,
                 reflectivity: float, label: int = BACKGROUND, instance: int = 0,
                 porosity: float = 0.0) -> None:
        """An upright cylinder from height ``z0`` to ``z1``."""
        self._add(CYLINDER, (x, y, (z0 + z1) / 2), (radius, radius, (z1 - z0) / 2), 0.0,
                  reflectivity, porosity, label, instance)

    def ellipsoid(self, center: Sequence[float], radii: Sequence[float], reflectivity: float,
                  label: int = BACKGROUND, instance: int = 0, yaw: float = 0.0,
                  porosity: float = 0.0) -> None:
        self._add(ELLIPSOID, center, radii, yaw, reflectivity, porosity, label, instance)

    def build(self) -> Parts:
        if not self._rows:
            return Parts.empty()
        rows = np.array(self._rows, dtype=np.float64)
        return Parts(rows[:, 0].astype(np.uint8), rows[:, 1:4].copy(), rows[:, 4:7].copy(),
                     rows[:, 7].copy(), rows[:, 8].copy(), rows[:, 9].copy(),
                     rows[:, 10].astype(np.uint8), rows[:, 11].astype(np.uint16),
                     rows[:, 12].astype(np.int32))
