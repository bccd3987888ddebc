"""The simulated world: scene knobs, primitive tables, object shapes, road, ground and clutter.

Everything that can be hit is a *part*: an oriented box, an upright cylinder or an ellipsoid,
each with a yaw about z, a surface reflectivity, an optional porosity (vegetation, fences, bicycle
wheels: a ray entering the part is stopped after an exponentially distributed depth, or passes)
and the class and instance of the object it belongs to. Objects are made of several parts (a car
is wheels, body, cabin and plates; a pedestrian legs, arms, torso and head).

World frame (``odom``): x along the road, y to the left, z up, the road centre line at y = 0.
Right-hand traffic: lanes at y < 0 drive towards +x, lanes at y > 0 towards -x. The ground is a
height field (a slow grade, gentle undulations, the road's camber, raised sidewalks behind a
curb); static clutter is generated lazily in 40 m road segments, each from its own random stream
``(seed, segment index)``, so a scene of any length costs the same per frame.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
from typing import Sequence

import numpy as np

from volmap_ros.config import DEFAULT_CLASS_NAMES
from volmap_ros.errors import VolmapError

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

# (mean, std) of length, width, height (m): the KITTI class means; sizes are clipped to 2.5 std.
SIZE_STATS: dict[int, tuple[tuple[float, float, float], tuple[float, float, float]]] = {
    CAR: ((3.9, 1.6, 1.5), (0.35, 0.10, 0.12)),
    VAN: ((5.1, 1.9, 2.2), (0.40, 0.12, 0.20)),
    TRUCK: ((10.1, 2.6, 3.3), (2.00, 0.15, 0.35)),
    PEDESTRIAN: ((0.8, 0.6, 1.8), (0.15, 0.07, 0.10)),
    CYCLIST: ((1.8, 0.6, 1.7), (0.15, 0.07, 0.10)),
}
SEGMENT_LENGTH = 40.0
SIDEWALK_RISE = 4.0
"""Beyond the curb the ground rises at the sidewalk slope for this many metres, then levels."""


class SceneConfigError(VolmapError, ValueError):
    """A scene knob is out of its range; the message names it."""


@dataclass(frozen=True)
class LidarModel:
    """Sensor physics shared by every LiDAR of the rig (the per-sensor part is the rig config).

    Intensity of a return at range r from a surface of reflectivity rho hit at incidence angle
    theta: ``rho * (diffuse + (1 - diffuse) * cos(theta)) / (1 + (r / falloff_range) ** 2)``,
    times ``1 + N(0, intensity_noise)`` plus ``N(0, intensity_offset_noise)``, clipped to [0, 1].
    A return weaker than ``detection_threshold`` (before noise) is lost. The sensor spins once
    per ``spin_period``: a column's ``time`` is its azimuth's share of the sweep.

    Opt-in realism (the defaults leave the simulation as it always was, bit for bit):
    ``ground_gain``, ``clutter_gain`` and ``object_gain`` scale the reported intensity of
    returns from the ground, from background parts and from labelled objects (not the
    detection), ``layer_gains`` (one per layer, for sensors with that many layers) that of each
    laser (the HDL-64E's lower block reads darker); a reported intensity below ``zero_below``
    reads 0 (the point is kept), as weak far returns of a real HDL-64E do.
    ``vertical_angles_deg`` replaces the elevations of every sensor with that many layers
    (measured lasers instead of the nominal table) and
    ``vertical_offsets_m`` gives each of those layers' emitter height over the sensor origin
    (a real HDL-64E's lasers sit 0.12 to 0.21 m above it: a point is offset + range * direction).
    See :func:`kitti_hdl64e` for the values measured on real KITTI scans.
    """

    diffuse: float = 0.25
    falloff_range: float = 60.0
    detection_threshold: float = 0.004
    intensity_noise: float = 0.06
    intensity_offset_noise: float = 0.004
    spin_period: float = 0.1
    ground_gain: float = 1.0
    clutter_gain: float = 1.0
    object_gain: float = 1.0
    zero_below: float = 0.0
    layer_gains: tuple[float, ...] = ()
    vertical_angles_deg: tuple[float, ...] = ()
    vertical_offsets_m: tuple[float, ...] = ()

    @property
    def default_intensity(self) -> bool:
        """True when no intensity realism option is set (the original model)."""
        return (self.ground_gain == 1.0 and self.clutter_gain == 1.0
                and self.object_gain == 1.0 and self.zero_below == 0.0 and not self.layer_gains)


@dataclass(frozen=True)
class SceneConfig:
    """Seed-independent knobs of the simulated drive (the seed draws everything else).

    Attributes:
        density: traffic density, 0 (empty road: no vehicles, parked cars, pedestrians or
            cyclists; clutter stays) to 1 (dense urban, about one vehicle per 14 m of lane).
        ego_speed: the ego's desired speed (m/s); 0 draws it from the seed (7 to 13 m/s).
        clutter: buildings, walls, fences, poles, trees and the rest of the static clutter.
        terrain: a non-flat ground (grade, undulation, camber, curbs); False is the plane z = 0.
        ego_body: the ego's own body occludes its sensors' rays (no points on it).
        segment_mix: weights of urban (façades), suburban (fences, hedges, houses) and rural
            (guard rails, vegetation) road segments.
        vehicles_per_km: moving vehicles per km of traffic lane at density 1.
        pedestrians_per_km: pedestrians per km of sidewalk at density 1.
        cyclists_per_km: cyclists per km of road side at density 1.
        parking_occupancy: share of parking slots taken at density 1.
        frame_period: seconds between frames (10 Hz).
        start_time_ns: stamp of frame 0.
        lidar: the sensor physics.
        street_clutter: near-road structure: trunks, poles, posts and bushes on the sidewalks
            near the curb, per 10 m of road side, and (if > 0) a hedge, low wall or fence
            right behind the curb in 60 % of segments (0: none, the default scene); drawn from
            their own random stream, so the rest of the scene is the same with or without.
        sidewalk_scale: sidewalk widths (2.5 to 5 m) times this, so façades, fences and
            gardens stand nearer the road (1: the default scene).
        ego_hood: () or a box (x_min, x_max, y_min, y_max, z_min, z_max) in base_link that
            occludes rays and gives no points, whatever ``ego_body`` says (KITTI's bonnet in
            front of its roof LiDAR: :data:`KITTI_HOOD`).
    """

    density: float = 0.5
    ego_speed: float = 0.0
    clutter: bool = True
    terrain: bool = True
    ego_body: bool = True
    segment_mix: tuple[float, float, float] = (0.55, 0.30, 0.15)
    vehicles_per_km: float = 70.0
    pedestrians_per_km: float = 120.0
    cyclists_per_km: float = 15.0
    parking_occupancy: float = 0.85
    frame_period: float = 0.1
    start_time_ns: int = 1_700_000_000 * 10**9
    lidar: LidarModel = field(default_factory=LidarModel)
    ego_hood: tuple[float, ...] = ()
    street_clutter: float = 0.0
    sidewalk_scale: float = 1.0

    def validate(self) -> None:
        """Raise SceneConfigError naming the first knob out of range."""
        if not 0.0 <= self.density <= 1.0:
            raise SceneConfigError(f'density: must be in [0, 1], got {self.density}')
        if not 0.0 <= self.ego_speed <= 40.0:
            raise SceneConfigError(f'ego_speed: must be in [0, 40] m/s, got {self.ego_speed}')
        if len(self.segment_mix) != 3 or min(self.segment_mix) < 0 or sum(self.segment_mix) <= 0:
            raise SceneConfigError(f'segment_mix: expected 3 non-negative weights, got '
                                   f'{self.segment_mix}')
        for name in ('vehicles_per_km', 'pedestrians_per_km', 'cyclists_per_km'):
            if getattr(self, name) < 0:
                raise SceneConfigError(f'{name}: must be >= 0, got {getattr(self, name)}')
        if not 0.0 <= self.parking_occupancy <= 1.0:
            raise SceneConfigError(f'parking_occupancy: must be in [0, 1], got '
                                   f'{self.parking_occupancy}')
        if self.frame_period <= 0:
            raise SceneConfigError(f'frame_period: must be > 0, got {self.frame_period}')
        if self.start_time_ns < 0:
            raise SceneConfigError(f'start_time_ns: must be >= 0, got {self.start_time_ns}')
        lidar = self.lidar
        if not 0.0 <= lidar.diffuse <= 1.0:
            raise SceneConfigError(f'lidar.diffuse: must be in [0, 1], got {lidar.diffuse}')
        if lidar.falloff_range <= 0 or lidar.spin_period <= 0:
            raise SceneConfigError('lidar.falloff_range and lidar.spin_period must be > 0')
        if min(lidar.detection_threshold, lidar.intensity_noise,
               lidar.intensity_offset_noise) < 0:
            raise SceneConfigError('lidar.detection_threshold and the intensity noises must be '
                                   '>= 0')
        for name in ('ground_gain', 'clutter_gain', 'object_gain', 'zero_below'):
            if getattr(lidar, name) < 0:
                raise SceneConfigError(f'lidar.{name}: must be >= 0, got {getattr(lidar, name)}')
        if lidar.layer_gains and min(lidar.layer_gains) < 0:
            raise SceneConfigError(f'lidar.layer_gains: must be >= 0, got {lidar.layer_gains}')
        angles, offsets = lidar.vertical_angles_deg, lidar.vertical_offsets_m
        if list(angles) != sorted(angles):
            raise SceneConfigError('lidar.vertical_angles_deg: must be ascending (ring 0 lowest)')
        if offsets and len(offsets) != len(angles):
            raise SceneConfigError(f'lidar.vertical_offsets_m: needs one value per entry of '
                                   f'lidar.vertical_angles_deg ({len(angles)}), got '
                                   f'{len(offsets)}')
        if not 0.0 <= self.street_clutter <= 10.0:
            raise SceneConfigError(f'street_clutter: must be in [0, 10] per 10 m, got '
                                   f'{self.street_clutter}')
        if not 0.1 <= self.sidewalk_scale <= 2.0:
            raise SceneConfigError(f'sidewalk_scale: must be in [0.1, 2], got '
                                   f'{self.sidewalk_scale}')
        hood = self.ego_hood
        if hood and (len(hood) != 6 or hood[0] >= hood[1] or hood[2] >= hood[3]
                     or hood[4] >= hood[5]):
            raise SceneConfigError(f'ego_hood: expected () or (x_min, x_max, y_min, y_max, '
                                   f'z_min, z_max) with each min < max, got {hood}')


KITTI_VERTICAL_ANGLES_DEG = (
    -25.000, -24.507, -23.971, -23.323, -22.857, -22.438, -21.934, -21.317, -20.787, -20.222,
    -19.735, -19.321, -18.797, -18.324, -17.730, -17.187, -16.553, -16.177, -15.656, -15.189,
    -14.599, -14.048, -13.484, -13.040, -12.562, -12.115, -11.599, -10.957, -10.471, -10.063,
    -9.573, -9.026, -8.711, -8.310, -8.058, -7.679, -7.287, -6.999, -6.676, -6.329, -5.959,
    -5.611, -5.251, -4.914, -4.588, -4.216, -3.936, -3.540, -3.236, -2.874, -2.547, -2.208,
    -1.833, -1.494, -1.201, -0.803, -0.452, -0.089, 0.180, 0.579, 0.871, 1.305, 1.574, 1.937)
"""Elevations (deg) of the 64 lasers of KITTI's HDL-64E, ring 0 lowest, fitted to real scans
(``volmap sim-vs-real``: z = offset + range * tan(elevation) per laser, the laser found from the
scan order) over 20 KITTI tracking, object and SemanticKITTI scans."""

KITTI_VERTICAL_OFFSETS_M = tuple(
    [round(0.116 + 0.010 * k / 31, 3) for k in range(32)]
    + [round(0.198 + 0.011 * k / 31, 3) for k in range(32)])
"""Emitter height over the sensor origin (m) of each laser, fitted with the elevations: 0.116
to 0.126 m for the lower block, 0.198 to 0.209 m for the upper one (the HDL-64E's vertical
offset corrections)."""

KITTI_HOOD = (0.3, 2.05, -0.75, 0.75, 0.3, 0.92)
"""KITTI's bonnet seen from its LiDAR (base_link below the LiDAR): in the real scans the lasers
below -21.5 degrees return nothing within about +-20 degrees of straight ahead."""


def kitti_hdl64e() -> LidarModel:
    """The sensor physics that brings the simulated HDL-64E close to KITTI's real one (see
    docs/simulator.md, "Sim vs real"): measured laser elevations and offsets; intensity on
    KITTI's scale (asphalt about 0.25, walls and vegetation about 0.3, cars darker than the
    road), falling with range, a darker lower block, a broad spread, weak returns reading 0."""
    return LidarModel(diffuse=0.3, falloff_range=40.0, intensity_noise=0.3, ground_gain=4.8,
                      clutter_gain=1.25, object_gain=1.2, zero_below=0.09,
                      layer_gains=(0.76,) * 32 + (1.0,) * 32,
                      vertical_angles_deg=KITTI_VERTICAL_ANGLES_DEG,
                      vertical_offsets_m=KITTI_VERTICAL_OFFSETS_M)


def kitti_scene(**options) -> 'SceneConfig':
    """SceneConfig for a KITTI-like simulation: :func:`kitti_hdl64e`, no ego body but the
    bonnet (:data:`KITTI_HOOD`), trunks, poles, bushes, hedges and walls near the curb and
    half-width sidewalks (real KITTI streets have ~20 times the default scene's background
    structure within 10 m); ``options`` override any field."""
    values = {'ego_body': False, 'ego_hood': KITTI_HOOD, 'lidar': kitti_hdl64e(),
              'street_clutter': 1.5, 'sidewalk_scale': 0.5}
    values.update(options)
    return SceneConfig(**values)


# --------------------------------------------------------------------------- parts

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


# --------------------------------------------------------------------------- objects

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


# --------------------------------------------------------------------------- road and ground

@dataclass(frozen=True)
class RoadSide:
    """One side of the road: ``sign`` -1 right (traffic towards +x), +1 left (towards -x)."""

    sign: int
    lanes: tuple[float, ...]   # centre y of the traffic lanes, innermost first
    bike: float | None         # centre y of the bike lane
    parking: float | None      # centre y of the parking lane
    curb: float                # y of the curb (the road edge)
    sidewalk: float            # sidewalk width (m)

    @property
    def direction(self) -> int:
        return -self.sign


@dataclass(frozen=True)
class RoadLayout:
    lane_width: float
    sides: tuple[RoadSide, RoadSide]   # right, left
    markings: tuple[tuple[float, bool], ...]   # (y, solid) of the painted lines

    @classmethod
    def sample(cls, rng: np.random.Generator, sidewalk_scale: float = 1.0) -> 'RoadLayout':
        """A random layout; sidewalks 2.5 to 5 m wide times ``sidewalk_scale`` (the same
        draws whatever the scale)."""
        lane_width = float(rng.uniform(3.2, 3.6))
        sides = []
        markings: list[tuple[float, bool]] = [(-0.1, True), (0.1, True)]
        lane_counts = rng.choice([1, 2, 3], size=2, p=(0.4, 0.45, 0.15))
        for sign, count in zip((-1, 1), lane_counts):
            lanes = tuple(sign * (i + 0.5) * lane_width for i in range(count))
            markings += [(sign * i * lane_width, False) for i in range(1, count)]
            edge = count * lane_width
            markings.append((sign * edge, True))
            bike = parking = None
            if rng.random() < 0.3:
                bike = sign * (edge + 0.75)
                edge += 1.5
                markings.append((sign * edge, True))
            if rng.random() < 0.65:
                parking = sign * (edge + 1.1)
                edge += 2.2
            sides.append(RoadSide(sign, lanes, bike, parking, sign * edge,
                                  float(rng.uniform(2.5, 5.0)) * sidewalk_scale))
        return cls(lane_width, (sides[0], sides[1]), tuple(markings))

    @classmethod
    def simple(cls) -> 'RoadLayout':
        """Two lanes each way, no bike or parking lanes, 3.5 m lanes, 3 m sidewalks."""
        sides = tuple(RoadSide(s, (s * 1.75, s * 5.25), None, None, s * 7.0, 3.0)
                      for s in (-1, 1))
        return cls(3.5, sides, ((-0.1, True), (0.1, True), (-3.5, False), (3.5, False),
                                (-7.0, True), (7.0, True)))


@dataclass(frozen=True)
class Ground:
    """The ground height field z = g(x, y) of the world, its gradient and reflectivity.

    g = grade amplitude * sin(grade_k * x + phase) (hills, up to about 3 % slope)
      + sum of four small plane waves (undulation, 3 to 12 mm each, 10 to 60 m long)
      - camber * y^2 / (2 * half width) on the road (crown, ``camber`` slope at the edge)
      + curb height * smoothstep(distance beyond the road edge / curb width)
      + sidewalk slope * distance beyond the curb (up to SIDEWALK_RISE m).
    """

    edge_right: float = -7.0
    edge_left: float = 7.0
    grade_amplitude: float = 0.0
    grade_k: float = 0.0
    grade_phase: float = 0.0
    wave_amplitude: tuple[float, ...] = ()
    wave_kx: tuple[float, ...] = ()
    wave_ky: tuple[float, ...] = ()
    wave_phase: tuple[float, ...] = ()
    camber: float = 0.0
    curb_height: float = 0.0
    curb_width: float = 0.06
    sidewalk_slope: float = 0.0
    markings: tuple[tuple[float, bool], ...] = ()
    asphalt: float = 0.11
    concrete: float = 0.25
    paint: float = 0.55

    @classmethod
    def flat(cls, layout: RoadLayout | None = None) -> 'Ground':
        """The plane z = 0 (markings of ``layout`` kept for the intensity)."""
        if layout is None:
            return cls()
        return cls(layout.sides[0].curb, layout.sides[1].curb, markings=layout.markings)

    @classmethod
    def sample(cls, rng: np.random.Generator, layout: RoadLayout) -> 'Ground':
        waves = 4
        wavelength = rng.uniform(10.0, 60.0, waves)
        angle = rng.uniform(0.0, 2 * np.pi, waves)
        k = 2 * np.pi / wavelength
        grade_wavelength = float(rng.uniform(300.0, 700.0))
        max_slope = float(rng.uniform(0.0, 0.03))
        return cls(
            edge_right=layout.sides[0].curb, edge_left=layout.sides[1].curb,
            grade_amplitude=max_slope * grade_wavelength / (2 * np.pi),
            grade_k=2 * np.pi / grade_wavelength, grade_phase=float(rng.uniform(0, 2 * np.pi)),
            wave_amplitude=tuple(rng.uniform(0.003, 0.012, waves)),
            wave_kx=tuple(k * np.cos(angle)), wave_ky=tuple(k * np.sin(angle)),
            wave_phase=tuple(rng.uniform(0, 2 * np.pi, waves)),
            camber=float(rng.uniform(0.01, 0.025)), curb_height=float(rng.uniform(0.10, 0.16)),
            sidewalk_slope=0.015, markings=layout.markings,
            asphalt=float(rng.uniform(0.08, 0.14)))

    def _beyond(self, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Distance beyond the road edge (0 on the road) and its sign of d/dy."""
        right = self.edge_right - y
        left = y - self.edge_left
        over = np.maximum(np.maximum(right, left), 0.0)
        return over, np.where(left > right, 1.0, -1.0)

    def height(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Ground height at (x, y); broadcast shape, float32 if both are float32 (a quick
        estimate for sampling), else float64."""
        x = np.asarray(x)
        y = np.asarray(y)
        dtype = np.float32 if x.dtype == y.dtype == np.float32 else np.float64
        x = x.astype(dtype, copy=False)
        y = y.astype(dtype, copy=False)
        z = np.zeros(np.broadcast_shapes(x.shape, y.shape), dtype)
        if self.grade_amplitude:
            z = z + self.grade_amplitude * np.sin(self.grade_k * x + self.grade_phase)
        for a, kx, ky, phase in zip(self.wave_amplitude, self.wave_kx, self.wave_ky,
                                    self.wave_phase):
            z = z + a * np.sin(kx * x + ky * y + phase)
        if self.camber:
            yc = np.clip(y, self.edge_right, self.edge_left)
            half = np.where(yc < 0, -self.edge_right, self.edge_left)
            z = z - self.camber * yc * yc / (2 * half)
        if self.curb_height or self.sidewalk_slope:
            over, _ = self._beyond(y)
            u = np.minimum(over / self.curb_width, 1.0)
            z = z + self.curb_height * u * u * (3 - 2 * u)
            z = z + self.sidewalk_slope * np.clip(over - self.curb_width, 0.0, SIDEWALK_RISE)
        return z

    def gradient(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(dg/dx, dg/dy) at (x, y), each of the broadcast shape."""
        x = np.asarray(x, dtype=np.float64)
        y = np.asarray(y, dtype=np.float64)
        shape = np.broadcast_shapes(x.shape, y.shape)
        gx = np.zeros(shape)
        gy = np.zeros(shape)
        if self.grade_amplitude:
            gx = gx + self.grade_amplitude * self.grade_k * np.cos(self.grade_k * x
                                                                   + self.grade_phase)
        for a, kx, ky, phase in zip(self.wave_amplitude, self.wave_kx, self.wave_ky,
                                    self.wave_phase):
            c = a * np.cos(kx * x + ky * y + phase)
            gx = gx + kx * c
            gy = gy + ky * c
        if self.camber:
            inside = (y > self.edge_right) & (y < self.edge_left)
            half = np.where(y < 0, -self.edge_right, self.edge_left)
            gy = gy - np.where(inside, self.camber * y / half, 0.0)
        if self.curb_height or self.sidewalk_slope:
            over, sign = self._beyond(y)
            u = np.minimum(over / self.curb_width, 1.0)
            slope = (self.curb_height * 6 * u * (1 - u) / self.curb_width
                     + self.sidewalk_slope * ((over > self.curb_width)
                                              & (over < self.curb_width + SIDEWALK_RISE)))
            gy = gy + sign * slope
        return gx, gy

    def curvature_bound(self) -> float:
        """An upper bound of |second derivative| of g along any horizontal line, curb aside."""
        waves = sum(a * (kx * kx + ky * ky) for a, kx, ky in zip(
            self.wave_amplitude, self.wave_kx, self.wave_ky))
        half = min(-self.edge_right, self.edge_left)
        return float(self.grade_amplitude * self.grade_k ** 2 + waves
                     + (self.camber / half if half > 0 else 0.0))

    def reflectivity(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Surface reflectivity at (x, y): asphalt, painted lines (dashes 3 m on, 9 m off),
        concrete sidewalk."""
        over, _ = self._beyond(y)
        refl = np.where(over > self.curb_width / 2, self.concrete, self.asphalt)
        if self.markings:
            line_y = np.array([m[0] for m in self.markings])
            solid = np.array([m[1] for m in self.markings])
            near = np.abs(y[..., None] - line_y) < 0.075
            dash = np.mod(x, 12.0)[..., None] < 3.0
            painted = (near & (solid | dash)).any(axis=-1)
            refl = np.where(painted & (over <= 0), self.paint, refl)
        return refl


# --------------------------------------------------------------------------- static world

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


@dataclass
class Segment:
    parts: Parts
    objects: Objects


class StaticWorld:
    """Road, ground and the static clutter and parked cars, generated per 40 m segment."""

    def __init__(self, scene: SceneConfig, seed: int, ids: IdAllocator,
                 layout: RoadLayout, ground: Ground) -> None:
        self.scene = scene
        self.seed = seed
        self.ids = ids
        self.layout = layout
        self.ground = ground
        self._segments: dict[int, Segment] = {}
        self._span: tuple[int, int] | None = None
        self.parts = Parts.empty()
        self.objects = Objects.empty()

    def update(self, x_min: float, x_max: float) -> None:
        """Keep exactly the segments overlapping [x_min, x_max] (generate new ones in order)."""
        span = (math.floor(x_min / SEGMENT_LENGTH), math.floor(x_max / SEGMENT_LENGTH))
        if span == self._span:
            return
        self._span = span
        for index in list(self._segments):
            if not span[0] <= index <= span[1]:
                del self._segments[index]
        for index in range(span[0], span[1] + 1):
            if index not in self._segments:
                self._segments[index] = self._generate(index)
        ordered = [self._segments[i] for i in sorted(self._segments)]
        self.parts = Parts.concat([s.parts for s in ordered])
        self.objects = Objects.concat([s.objects for s in ordered])

    def _generate(self, index: int) -> Segment:
        rng = np.random.default_rng([self.seed, 7, index + 2**20])
        builder = PartBuilder()
        objects: list[tuple[float, ...]] = []
        x0 = index * SEGMENT_LENGTH
        for side in self.layout.sides:
            mix = np.asarray(self.scene.segment_mix)
            kind = rng.choice(3, p=mix / mix.sum())
            if side.parking is not None:
                self._parked(builder, objects, rng, side, x0)
            if self.scene.clutter:
                (self._urban, self._suburban, self._rural)[kind](builder, rng, side, x0)
        if self.scene.street_clutter > 0:
            street_rng = np.random.default_rng([self.seed, 8, index + 2**20])
            for side in self.layout.sides:
                self._street_clutter(builder, street_rng, side, x0)
        return Segment(builder.build(), Objects.from_rows(objects))

    def _street_clutter(self, b: PartBuilder, rng: np.random.Generator, side: RoadSide,
                        x0: float) -> None:
        """Opt-in near-road structure: in 60 % of segments a hedge, low wall or fence right
        behind the curb, and trunks, poles, posts and bushes on the sidewalk."""
        s = side.sign
        if rng.random() < 0.6:
            y = side.curb + s * float(rng.uniform(0.2, 1.0))
            z = self._z(x0 + SEGMENT_LENGTH / 2, y)
            h = float(rng.uniform(0.5, 1.8))
            kind = rng.choice(3)
            if kind == 0:   # hedge
                b.box((x0 + SEGMENT_LENGTH / 2, y + s * 0.4, z + h / 2),
                      (SEGMENT_LENGTH - 1.0, 0.8, h + 0.1), 0.45,
                      porosity=float(rng.uniform(0.15, 0.4)))
            elif kind == 1:   # low wall
                b.box((x0 + SEGMENT_LENGTH / 2, y, z + h / 2 - 0.1),
                      (SEGMENT_LENGTH - 0.5, 0.25, h + 0.2), float(rng.uniform(0.2, 0.5)))
            else:   # fence, porous chain link
                b.box((x0 + SEGMENT_LENGTH / 2, y, z + h / 2), (SEGMENT_LENGTH, 0.04, h), 0.3,
                      porosity=0.07)
        count = int(rng.poisson(self.scene.street_clutter * SEGMENT_LENGTH / 10))
        for _ in range(count):
            x = x0 + float(rng.uniform(0, SEGMENT_LENGTH))
            y = side.curb + s * float(rng.uniform(0.3, min(2.5, side.sidewalk)))
            z = self._z(x, y)
            roll = rng.random()
            if roll < 0.35:
                self._tree(b, rng, x, y)
            elif roll < 0.6:   # a pole: lamp, sign or utility pole without its top
                b.cylinder(x, y, z - 0.1, z + float(rng.uniform(1.0, 4.5)),
                           float(rng.uniform(0.05, 0.15)), float(rng.uniform(0.3, 0.6)))
            elif roll < 0.85:   # a bush
                r = float(rng.uniform(0.4, 1.2))
                b.ellipsoid((x, y, z + 0.6 * r), (r, r * 0.9, r * 0.8), 0.45,
                            yaw=float(rng.uniform(0, np.pi)),
                            porosity=float(rng.uniform(0.2, 0.6)))
            else:   # a bollard or a utility box
                if rng.random() < 0.5:
                    b.cylinder(x, y, z - 0.1, z + float(rng.uniform(0.8, 1.2)),
                               float(rng.uniform(0.05, 0.1)), float(rng.uniform(0.3, 0.7)))
                else:
                    b.box((x, y, z + 0.6), (float(rng.uniform(0.4, 1.0)), 0.5, 1.2),
                          float(rng.uniform(0.2, 0.5)))

    def _z(self, x: float, y: float) -> float:
        return float(self.ground.height(np.float64(x), np.float64(y)))

    def _parked(self, b: PartBuilder, objects: list, rng: np.random.Generator,
                side: RoadSide, x0: float) -> None:
        occupancy = self.scene.parking_occupancy * self.scene.density
        slot = 6.2
        for k in range(int(SEGMENT_LENGTH // slot)):   # cars and vans (trucks are too wide)
            if rng.random() >= occupancy:
                continue
            class_id = CAR if rng.random() < 0.85 else VAN
            length, width, height = sample_size(rng, class_id)
            size = (min(length, slot - 0.6), width, height)
            x = x0 + (k + 0.5) * slot + float(rng.uniform(-0.2, 0.2))
            y = side.curb - side.sign * (width / 2 + float(rng.uniform(0.1, 0.3)))
            yaw = (0.0 if side.direction > 0 else math.pi) + float(rng.normal(0, 0.03))
            z = self._z(x, y)
            instance = self.ids.take()
            b.set_frame(x, y, z, yaw)
            add_object(b, class_id, size, instance, rng)
            objects.append((class_id, instance, x, y, z + size[2] / 2, *size, yaw, 0.0))
        b.set_frame(0, 0, 0, 0)

    def _furniture(self, b: PartBuilder, rng: np.random.Generator, side: RoadSide, x0: float,
                   trees: float) -> None:
        """Street lights, signs, trees and bins along the curb."""
        s = side.sign
        x = x0 + float(rng.uniform(0, 25))
        while x < x0 + SEGMENT_LENGTH:
            y = side.curb + s * 0.45
            z = self._z(x, y)
            height = float(rng.uniform(6.0, 9.0))
            b.cylinder(x, y, z - 0.2, z + height, float(rng.uniform(0.07, 0.12)), 0.35)
            b.box((x, y - s * 0.8, z + height - 0.1), (0.12, 1.6, 0.12), 0.35)
            b.box((x, y - s * 1.5, z + height - 0.25), (0.5, 0.3, 0.18), 0.5)
            x += float(rng.uniform(22, 35))
        x = x0 + float(rng.uniform(0, 12))
        while x < x0 + SEGMENT_LENGTH:
            y = side.curb + s * float(rng.uniform(0.8, 1.3))
            roll = rng.random()
            if roll < trees:
                self._tree(b, rng, x, y)
            elif roll < trees + 0.12:
                z = self._z(x, y)
                b.cylinder(x, y, z - 0.1, z + 2.6, 0.035, 0.35)
                b.box((x, y, z + 2.3), (0.04, 0.65, 0.65), 0.92, yaw=float(rng.normal(0, 0.1)))
            elif roll < trees + 0.2:
                z = self._z(x, y)
                b.box((x, y, z + 0.5), (0.6, 0.6, 1.0), float(rng.uniform(0.1, 0.4)))
            x += float(rng.uniform(8, 16))

    def _tree(self, b: PartBuilder, rng: np.random.Generator, x: float, y: float) -> None:
        z = self._z(x, y)
        trunk = float(rng.uniform(1.8, 3.5))
        b.cylinder(x, y, z - 0.2, z + trunk + 0.5, float(rng.uniform(0.1, 0.25)), 0.2)
        radii = (float(rng.uniform(1.2, 2.8)), float(rng.uniform(1.2, 2.8)),
                 float(rng.uniform(1.2, 2.5)))
        b.ellipsoid((x, y, z + trunk + 0.75 * radii[2]), radii, float(rng.uniform(0.35, 0.55)),
                    yaw=float(rng.uniform(0, np.pi)), porosity=float(rng.uniform(0.35, 1.0)))

    def _urban(self, b: PartBuilder, rng: np.random.Generator, side: RoadSide,
               x0: float) -> None:
        s = side.sign
        front = side.curb + s * side.sidewalk
        x = x0 + float(rng.uniform(-2, 4))
        while x < x0 + SEGMENT_LENGTH:
            width = float(rng.uniform(8, 25))
            width = min(width, x0 + SEGMENT_LENGTH - x)
            if width < 3:
                break
            if rng.random() < 0.08:   # a side street or a gateway
                x += float(rng.uniform(8, 14))
                continue
            depth = float(rng.uniform(8, 15))
            height = float(rng.uniform(6, 25))
            setback = float(rng.uniform(0.0, 1.5))
            yc = front + s * (setback + depth / 2)
            z = self._z(x + width / 2, front)
            refl = float(rng.uniform(0.2, 0.6))
            b.box((x + width / 2, yc, z - 0.5 + height / 2), (width, depth, height + 1.0), refl)
            for _ in range(int(rng.integers(0, 4))):   # awnings, balconies, pillars, signs
                w = float(rng.uniform(0.5, min(6.0, width)))
                px = x + float(rng.uniform(0, width - w)) + w / 2
                pd = float(rng.uniform(0.3, 1.2))
                ph = float(rng.uniform(0.3, 3.0))
                pz = float(rng.uniform(2.5, max(2.6, min(height - 1, 10))))
                b.box((px, front + s * (setback - pd / 2), z + pz), (w, pd, ph),
                      float(rng.uniform(0.15, 0.7)))
            x += width + (float(rng.uniform(0.5, 6)) if rng.random() < 0.3 else 0.0)
        self._furniture(b, rng, side, x0, trees=0.35)

    def _suburban(self, b: PartBuilder, rng: np.random.Generator, side: RoadSide,
                  x0: float) -> None:
        s = side.sign
        front = side.curb + s * side.sidewalk
        x = x0
        while x < x0 + SEGMENT_LENGTH - 2:
            plot = min(float(rng.uniform(14, 28)), x0 + SEGMENT_LENGTH - x)
            z = self._z(x + plot / 2, front)
            boundary = rng.choice(4, p=(0.35, 0.3, 0.2, 0.15))
            yb = front + s * 0.2
            if boundary == 0:   # fence: chain link (porous) on posts
                h = float(rng.uniform(1.0, 2.0))
                b.box((x + plot / 2, yb, z + h / 2), (plot, 0.04, h), 0.3, porosity=0.07)
                for px in np.arange(x + 0.2, x + plot, 2.5):
                    b.cylinder(float(px), yb, z - 0.1, z + h, 0.04, 0.4)
            elif boundary == 1:   # hedge
                h = float(rng.uniform(0.8, 1.8))
                d = float(rng.uniform(0.6, 1.2))
                b.box((x + plot / 2, yb + s * d / 2, z + h / 2), (plot - 0.5, d, h + 0.1), 0.45,
                      porosity=float(rng.uniform(0.15, 0.4)))
            elif boundary == 2:   # low wall
                h = float(rng.uniform(0.5, 1.4))
                b.box((x + plot / 2, yb, z + h / 2 - 0.1), (plot, 0.25, h + 0.2),
                      float(rng.uniform(0.2, 0.5)))
            setback = float(rng.uniform(4, 10))
            hw = float(rng.uniform(0.6, 0.9)) * min(plot, 14.0)
            hd = float(rng.uniform(8, 12))
            hh = float(rng.uniform(5, 9))
            b.box((x + plot / 2, front + s * (setback + hd / 2), z + hh / 2 - 0.3),
                  (hw, hd, hh + 0.6), float(rng.uniform(0.25, 0.6)))
            for _ in range(int(rng.integers(0, 3))):
                bx = x + float(rng.uniform(0, plot))
                by = front + s * float(rng.uniform(1.0, setback))
                if rng.random() < 0.5:
                    self._tree(b, rng, bx, by)
                else:
                    r = float(rng.uniform(0.4, 1.2))
                    b.ellipsoid((bx, by, self._z(bx, by) + 0.6 * r), (r, r * 0.9, r * 0.8), 0.45,
                                porosity=float(rng.uniform(0.2, 0.6)))
            x += plot
        self._furniture(b, rng, side, x0, trees=0.5)

    def _rural(self, b: PartBuilder, rng: np.random.Generator, side: RoadSide,
               x0: float) -> None:
        s = side.sign
        y = side.curb + s * 0.3
        if rng.random() < 0.6:   # guard rail on posts
            z = self._z(x0 + SEGMENT_LENGTH / 2, y)
            b.box((x0 + SEGMENT_LENGTH / 2, y, z + 0.62), (SEGMENT_LENGTH, 0.1, 0.34), 0.55)
            for px in np.arange(x0 + 1.0, x0 + SEGMENT_LENGTH, 4.0):
                b.cylinder(float(px), y + s * 0.1, z - 0.1, z + 0.75, 0.06, 0.4)
        for _ in range(int(rng.integers(3, 10))):
            bx = x0 + float(rng.uniform(0, SEGMENT_LENGTH))
            by = side.curb + s * float(rng.uniform(2.0, 14.0))
            if rng.random() < 0.4:
                self._tree(b, rng, bx, by)
            else:
                r = float(rng.uniform(0.5, 2.0))
                b.ellipsoid((bx, by, self._z(bx, by) + 0.5 * r), (r * 1.5, r, r * 0.8), 0.45,
                            yaw=float(rng.uniform(0, np.pi)),
                            porosity=float(rng.uniform(0.2, 0.8)))
        if rng.random() < 0.5:   # a hedgerow or wood edge further out
            yb = side.curb + s * float(rng.uniform(6, 15))
            h = float(rng.uniform(2, 6))
            b.box((x0 + SEGMENT_LENGTH / 2, yb, self._z(x0, yb) + h / 2),
                  (SEGMENT_LENGTH, float(rng.uniform(1.5, 4)), h), 0.45,
                  porosity=float(rng.uniform(0.3, 0.9)))
        if rng.random() < 0.5:
            self._furniture(b, rng, side, x0, trees=0.2)
