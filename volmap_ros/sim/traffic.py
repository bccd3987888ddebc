"""Moving agents: the ego vehicle, traffic in lanes, cyclists and pedestrians.

Vehicles and cyclists follow their leader in the lane (a gap-keeping speed law with bounded
acceleration and braking); pedestrians walk along the sidewalks or stand. Agents live in a window
around the ego that reaches ``half_window`` metres (beyond every sensor's range) each way; one that
drops out of it is reborn as a new object (new instance id, class, size and colour) at the far
end, so the density stays constant and nothing pops into view within sensor range.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np

from volmap_ros.fusion import rotation_from_rpy
from volmap_ros.sim.ground import Ground, RoadLayout
from volmap_ros.sim.objects import add_object, IdAllocator, Objects, sample_size
from volmap_ros.sim.parts import CAR, CYCLIST, PartBuilder, Parts, PEDESTRIAN, TRUCK, VAN
from volmap_ros.sim.scene import SceneConfig

ROAD, BIKE, WALK = 0, 1, 2
WHEELBASE = 2.7
TRACK = 1.55
MIN_GAP = 2.0
HEADWAY = 1.3
ACCEL = 2.0
BRAKE = 6.0


@dataclass(frozen=True)
class Lane:
    """Where agents move: y of the lane centre, travel direction (+1 / -1), kind."""

    y: float
    direction: int
    kind: int
    side: int
    width: float


class Traffic:
    """All moving agents; agent 0 is the ego (it has no parts: see the ego body occluder)."""

    def __init__(self, scene: SceneConfig, layout: RoadLayout, ground: Ground,
                 rng: np.random.Generator, ids: IdAllocator, half_window: float) -> None:
        self.scene = scene
        self.layout = layout
        self.ground = ground
        self.rng = rng
        self.ids = ids
        self.half_window = half_window
        self.lanes: list[Lane] = []
        for side in layout.sides:
            for y in side.lanes:
                self.lanes.append(Lane(y, side.direction, ROAD, side.sign, layout.lane_width))
            if side.bike is not None:
                self.lanes.append(Lane(side.bike, side.direction, BIKE, side.sign, 1.5))
            self.lanes.append(Lane(side.curb + side.sign * side.sidewalk / 2, 0, WALK,
                                   side.sign, side.sidewalk))
        right_lanes = [i for i, lane in enumerate(self.lanes)
                       if lane.kind == ROAD and lane.direction > 0]
        self.ego_lane = int(rng.choice(right_lanes))
        self.ego_speed = scene.ego_speed or float(rng.uniform(7.0, 13.0))
        self.ego_sway = (float(rng.uniform(0.05, 0.25)), float(rng.uniform(60, 150)),
                         float(rng.uniform(0, 2 * np.pi)))
        self.time = 0.0
        self._rows: list[dict] = []
        self._agent_parts: list[Parts] = []
        self._add_ego()
        self._populate()
        self._finish()

    # ------------------------------------------------------------------ setup

    def _add_ego(self) -> None:
        lane = self.lanes[self.ego_lane]
        self._rows.append({'lane': self.ego_lane, 'cls': CAR, 'x': 0.0, 'y': lane.y,
                           'direction': 1, 'v': self.ego_speed, 'v0': self.ego_speed,
                           'jitter': 0.0, 'size': (4.7, 1.8, 1.5), 'instance': 0,
                           'active': True})
        self._agent_parts.append(Parts.empty())

    def _rates(self, lane: Lane) -> list[tuple[int, float]]:
        """(class, agents per km) spawned into ``lane`` at the scene's density."""
        d = self.scene.density
        if lane.kind == ROAD:
            rate = self.scene.vehicles_per_km * d
            mix = [(CAR, 0.75 * rate), (VAN, 0.15 * rate), (TRUCK, 0.10 * rate)]
            outer = max((la.y * la.side for la in self.lanes
                         if la.kind == ROAD and la.side == lane.side))
            has_bike = any(la.kind == BIKE and la.side == lane.side for la in self.lanes)
            if lane.y * lane.side == outer and not has_bike:
                mix.append((CYCLIST, self.scene.cyclists_per_km * d))
            return mix
        if lane.kind == BIKE:
            return [(CYCLIST, self.scene.cyclists_per_km * d)]
        return [(PEDESTRIAN, self.scene.pedestrians_per_km * d)]

    def _new_agent(self, lane_index: int, x: float) -> tuple[dict, Parts]:
        lane = self.lanes[lane_index]
        rng = self.rng
        classes, rates = zip(*self._rates(lane))
        weights = np.asarray(rates) / sum(rates)
        cls = int(classes[int(rng.choice(len(classes), p=weights))])
        size = sample_size(rng, cls)
        direction = lane.direction
        offset = 0.0
        jitter = float(rng.normal(0, 0.01))
        if cls == PEDESTRIAN:
            direction = 1 if rng.random() < 0.5 else -1
            v0 = 0.0 if rng.random() < 0.25 else float(rng.uniform(0.9, 1.6))
            usable = max(lane.width - 1.8, 0.2)
            offset = lane.side * (float(rng.uniform(-usable / 2, usable / 2)) + 0.5)
            jitter = float(rng.normal(0, 0.15)) if v0 else float(rng.uniform(-np.pi, np.pi))
        elif cls == CYCLIST:
            v0 = float(rng.uniform(3.0, 7.0))
            if lane.kind == ROAD:
                offset = lane.side * (lane.width / 2 - 0.7)
            jitter = float(rng.normal(0, 0.03))
        else:
            v0 = float(rng.uniform(0.75, 1.1)) * 13.9
            room = max((lane.width - size[1]) / 2 - 0.15, 0.0)   # stay inside the lane
            offset = float(np.clip(rng.normal(0, 0.15), -room, room))
        instance = self.ids.take()
        builder = PartBuilder()
        builder.set_frame(0.0, 0.0, 0.0, 0.0, owner=0)
        add_object(builder, cls, size, instance, rng)
        row = {'lane': lane_index, 'cls': cls, 'x': x, 'y': lane.y + offset,
               'direction': direction, 'v': v0, 'v0': v0, 'jitter': jitter, 'size': size,
               'instance': instance, 'active': True}
        return row, builder.build()

    def _populate(self) -> None:
        """Fill every lane of the window with agents at the density's spacing."""
        w = self.half_window
        for index, lane in enumerate(self.lanes):
            rate = sum(r for _, r in self._rates(lane))
            if rate <= 0:
                continue
            spacing = 1000.0 / rate
            edge = -w + float(self.rng.uniform(0, spacing))   # rear edge of the next agent
            while True:
                row, parts = self._new_agent(index, 0.0)
                length = row['size'][0]
                x = edge + length / 2
                if x > w:
                    break
                row['x'] = x
                clear = lane.kind == WALK or index != self.ego_lane or abs(x) > 6 + length
                if clear:
                    self._rows.append(row)
                    self._agent_parts.append(parts)
                if lane.kind == WALK:
                    edge = x + float(self.rng.exponential(spacing))
                else:
                    edge = x + length / 2 + MIN_GAP + 1 + float(
                        self.rng.exponential(max(spacing - 7.0, 1.0)))

    def _finish(self) -> None:
        """Row dicts -> the agent arrays and the local parts table."""
        rows = self._rows
        self.lane = np.array([r['lane'] for r in rows], np.int32)
        self.kind = np.array([self.lanes[r['lane']].kind for r in rows], np.int32)
        self.cls = np.array([r['cls'] for r in rows], np.uint8)
        self.x = np.array([r['x'] for r in rows], np.float64)
        self.y = np.array([r['y'] for r in rows], np.float64)
        self.direction = np.array([r['direction'] for r in rows], np.float64)
        self.v = np.array([r['v'] for r in rows], np.float64)
        self.v0 = np.array([r['v0'] for r in rows], np.float64)
        self.jitter = np.array([r['jitter'] for r in rows], np.float64)
        self.size = np.array([r['size'] for r in rows], np.float64).reshape(-1, 3)
        self.instance = np.array([r['instance'] for r in rows], np.uint16)
        self.active = np.array([r['active'] for r in rows], bool)
        self._rebuild_parts()
        self._initial_speeds()

    def _rebuild_parts(self) -> None:
        tables = []
        for index, parts in enumerate(self._agent_parts):
            if len(parts):
                parts.owner[:] = index
                tables.append(parts)
        self.parts_local = Parts.concat(tables)

    def _initial_speeds(self) -> None:
        for _ in range(3):
            self.v = np.minimum(self.v0, self._safe_speed())

    # ------------------------------------------------------------------ motion

    def _safe_speed(self) -> np.ndarray:
        """(A,) the speed each agent may drive given its leader in the lane (inf: none)."""
        safe = np.full(self.x.shape, np.inf)
        for index, lane in enumerate(self.lanes):
            if lane.kind == WALK:
                continue
            members = np.flatnonzero((self.lane == index) & self.active)
            if members.size < 2:
                continue
            s = self.x[members] * lane.direction
            order = members[np.argsort(s)]
            s_sorted = self.x[order] * lane.direction
            gap = (s_sorted[1:] - s_sorted[:-1]
                   - (self.size[order[1:], 0] + self.size[order[:-1], 0]) / 2)
            safe[order[:-1]] = np.maximum(gap - MIN_GAP, 0.0) / HEADWAY
        return safe

    def step(self, dt: float) -> None:
        """Advance every agent by ``dt`` seconds, then recycle those that left the window."""
        target = np.minimum(self.v0, self._safe_speed())
        self.v = np.clip(target, self.v - BRAKE * dt, self.v + ACCEL * dt)
        self.v = np.maximum(self.v, 0.0)
        self.x = self.x + self.direction * self.v * dt
        self.time += dt
        self._recycle()

    def _recycle(self) -> None:
        ego_x = self.x[0]
        w = self.half_window
        out = np.flatnonzero((np.abs(self.x - ego_x) > w) | ~self.active)
        out = out[out != 0]
        if out.size == 0:
            return
        for index in out:   # a handful per frame at most
            lane = int(self.lane[index])
            ahead = self.x[index] < ego_x if self.active[index] else self.rng.random() < 0.5
            placed = False
            for _ in range(3):
                band = float(self.rng.uniform(0.0, 12.0))
                x = ego_x + (w - band if ahead else -w + band)
                row, parts = self._new_agent(lane, x)
                if self.lanes[lane].kind == WALK or self._clear(lane, x, row['size'][0]):
                    placed = True
                    break
            self._agent_parts[index] = parts
            self.cls[index] = row['cls']
            self.x[index] = x
            self.y[index] = row['y']
            self.direction[index] = row['direction']
            self.v0[index] = row['v0']
            self.v[index] = row['v0'] * 0.8
            self.jitter[index] = row['jitter']
            self.size[index] = row['size']
            self.instance[index] = row['instance']
            self.active[index] = placed
        self._rebuild_parts()

    def _clear(self, lane: int, x: float, length: float) -> bool:
        members = (self.lane == lane) & self.active
        gaps = np.abs(self.x[members] - x) - (self.size[members, 0] + length) / 2
        return bool(np.all(gaps > MIN_GAP + 4.0))

    # ------------------------------------------------------------------ state at a time

    def positions(self, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """Agent ground positions (A, 3) and headings (A,) ``dt`` s after the current state."""
        x = self.x + self.direction * self.v * dt
        z = self.ground.height(x, self.y)
        heading = np.where(self.direction > 0, 0.0, np.pi) + self.jitter
        return np.stack([x, self.y, z], axis=1), heading

    def agent_parts(self, dt: float) -> Parts:
        """World parts of the active agents ``dt`` s ahead (the ego has none)."""
        position, heading = self.positions(dt)
        parts = self.parts_local.placed(position, heading)
        keep = self.active[self.parts_local.owner]
        return parts if keep.all() else parts.select(keep)

    def objects(self, dt: float = 0.0) -> Objects:
        """The active agents other than the ego as labelled boxes (world frame)."""
        position, heading = self.positions(dt)
        keep = self.active.copy()
        keep[0] = False
        center = position[keep].copy()
        center[:, 2] += self.size[keep, 2] / 2
        return Objects(self.cls[keep], self.instance[keep], center, self.size[keep],
                       heading[keep], self.v[keep])

    def ego_pose(self, dt: float) -> np.ndarray:
        """(4, 4) world_from_base of the ego ``dt`` s after the current state.

        The ego sways gently in its lane (yaw follows the sway), and its base (on the ground below
        the rear axle) takes height, pitch and roll from the ground under its four wheels.
        """
        amplitude, wavelength, phase = self.ego_sway
        x = self.x[0] + self.v[0] * dt
        k = 2 * np.pi / wavelength
        y = self.lanes[self.ego_lane].y + amplitude * math.sin(k * x + phase)
        yaw = math.atan(amplitude * k * math.cos(k * x + phase))
        c, s = math.cos(yaw), math.sin(yaw)
        local = np.array([[0.0, TRACK / 2], [0.0, -TRACK / 2], [WHEELBASE, TRACK / 2],
                          [WHEELBASE, -TRACK / 2]])
        wx = x + c * local[:, 0] - s * local[:, 1]
        wy = y + s * local[:, 0] + c * local[:, 1]
        rl, rr, fl, fr = self.ground.height(wx, wy)
        pitch = -math.atan2((fl + fr - rl - rr) / 2, WHEELBASE)
        roll = math.atan2((rl + fl - rr - fr) / 2, TRACK)
        pose = np.eye(4)
        pose[:3, :3] = rotation_from_rpy(roll, pitch, yaw)
        pose[:3, 3] = (x, y, (rl + rr) / 2)
        return pose
