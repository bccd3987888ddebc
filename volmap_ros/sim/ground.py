"""The road layout and the ground height field of the world.

World frame (``odom``): x along the road, y to the left, z up, the road centre line at y = 0.
Right-hand traffic: lanes at y < 0 drive towards +x, lanes at y > 0 towards -x. The ground is a
height field (a slow grade, gentle undulations, the road's camber, raised sidewalks behind a
curb).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

SIDEWALK_RISE = 4.0
"""Beyond the curb the ground rises at the sidewalk slope for this many metres, then levels."""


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
