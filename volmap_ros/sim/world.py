"""The static world: road, ground, static clutter and parked cars.

Static clutter (buildings, walls, fences, poles, trees) and parked cars are generated lazily in
40 m road segments, each from its own random stream ``(seed, segment index)``, so a scene of any
length costs the same per frame. Frame and layout: :mod:`volmap_ros.sim.ground`.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np

from volmap_ros.sim.ground import Ground, RoadLayout, RoadSide
from volmap_ros.sim.objects import add_object, IdAllocator, Objects, sample_size
from volmap_ros.sim.parts import CAR, PartBuilder, Parts, VAN
from volmap_ros.sim.scene import SceneConfig

SEGMENT_LENGTH = 40.0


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
