"""The simulator: a seeded drive through a generated scene, frame by frame at 10 Hz."""

from __future__ import annotations

import math
from typing import Iterator

import numpy as np

from volmap_ros.config import VolMapConfig
from volmap_ros.sim.frames import BOX_DTYPE, SensorScan, SimFrame
from volmap_ros.sim.ground import Ground, RoadLayout
from volmap_ros.sim.lidar import RigScanner
from volmap_ros.sim.objects import IdAllocator, Objects
from volmap_ros.sim.parts import PartBuilder, Parts, SELF, SIM_CLASS_NAMES
from volmap_ros.sim.scene import SceneConfig
from volmap_ros.sim.traffic import Traffic
from volmap_ros.sim.world import StaticWorld

WINDOW_MARGIN = 20.0
"""Objects and clutter exist this far (m) beyond the longest sensor range around the ego."""


def class_lookup(class_names: tuple[str, ...]) -> np.ndarray:
    """(256,) uint8 map internal class id -> index in ``class_names`` (0 where absent)."""
    lut = np.zeros(256, np.uint8)
    for internal, name in enumerate(SIM_CLASS_NAMES):
        if name in class_names:
            lut[internal] = class_names.index(name)
    return lut


def ego_box(config: VolMapConfig) -> tuple[float, float, float, float, float, float]:
    """The ego's bounding box (x_min, x_max, y_min, y_max, z_min, z_max) in base_link.

    Lengthwise it spans the sensor mounts (at least 4.7 m: for the cocoon -1.0 to 3.7 m, its
    bumpers), 1.7 m wide, from 0.25 m to 1.45 m above the ground. The body in it (see
    :func:`ego_body_parts`) occludes rays; sensors on its surface or inside it see out of it.
    """
    xs = [s.translation[0] for s in config.sensors]
    x_min, x_max = min(xs), max(xs) + 0.1
    if x_max - x_min < 4.7:
        centre = (x_min + x_max) / 2
        x_min, x_max = centre - 2.35, centre + 2.35
    return (x_min, x_max, -0.85, 0.85, 0.25, 1.45)


def ego_body_parts(box: tuple[float, ...], world_from_base: np.ndarray) -> Parts:
    """The ego body in the world: a lower body over the whole box up to 0.95 m and a cabin
    over its middle half, 1.5 m wide, up to the box's top; label SELF (no points)."""
    x0, x1, y0, y1, z0, z1 = box
    yaw = math.atan2(world_from_base[1, 0], world_from_base[0, 0])
    belt = min(0.95, z1)
    length = x1 - x0
    builder = PartBuilder()
    for centre, size in ((((x0 + x1) / 2, (y0 + y1) / 2, (z0 + belt) / 2),
                          (length, y1 - y0, belt - z0)),
                         (((x0 + x1) / 2, (y0 + y1) / 2, (belt + z1) / 2),
                          (length / 2, y1 - y0 - 0.2, z1 - belt))):
        world = world_from_base @ np.array([*centre, 1.0])
        builder.box(world[:3], size, 0.0, SELF, 0, yaw=yaw)
    return builder.build()


def boxes_in_base(objects: Objects, world_from_base: np.ndarray, lut: np.ndarray,
                  max_distance: float) -> np.ndarray:
    """World objects -> (M,) BOX_DTYPE in base_link, those within ``max_distance`` (m)."""
    rotation = world_from_base[:3, :3]
    center = (objects.center - world_from_base[:3, 3]) @ rotation
    near = np.hypot(center[:, 0], center[:, 1]) <= max_distance
    ego_yaw = math.atan2(rotation[1, 0], rotation[0, 0])
    boxes = np.zeros(int(near.sum()), BOX_DTYPE)
    boxes['class_id'] = lut[objects.class_id[near]]
    boxes['instance'] = objects.instance[near]
    boxes['center'] = center[near]
    boxes['size'] = objects.size[near]
    boxes['yaw'] = (objects.yaw[near] - ego_yaw + np.pi) % (2 * np.pi) - np.pi
    return boxes


class Simulator:
    """A drive of the rig ``config`` through a scene drawn from ``seed``.

    ``frames(n)`` yields the next ``n`` frames; the simulator keeps its state between calls (a
    new Simulator with the same config, scene and seed replays the same frames, bit for bit).
    """

    def __init__(self, config: VolMapConfig, scene: SceneConfig | None = None,
                 seed: int = 0) -> None:
        scene = scene or SceneConfig()
        scene.validate()
        if seed < 0:
            raise ValueError(f'seed: must be >= 0, got {seed}')
        self.config = config
        self.scene = scene
        self.seed = seed
        reach = max(s.max_range + math.hypot(*s.translation[:2]) for s in config.sensors)
        self.half_window = reach + WINDOW_MARGIN
        layout_rng = np.random.default_rng([seed, 1])
        self.layout = RoadLayout.sample(layout_rng, scene.sidewalk_scale)
        self.ground = (Ground.sample(layout_rng, self.layout) if scene.terrain
                       else Ground.flat(self.layout))
        ids = IdAllocator()
        self.world = StaticWorld(scene, seed, ids, self.layout, self.ground)
        self.traffic = Traffic(scene, self.layout, self.ground, np.random.default_rng([seed, 2]),
                               ids, self.half_window)
        self.scanner = RigScanner(config, scene.lidar)
        self.rng = np.random.default_rng([seed, 3])
        self.lut = class_lookup(config.class_names)
        self.ego_box = ego_box(config)
        self.index = 0

    def frames(self, n: int | None = None) -> Iterator[SimFrame]:
        """The next ``n`` frames (forever if None)."""
        produced = 0
        while n is None or produced < n:
            yield self.step()
            produced += 1

    def _ego_body(self, world_from_base: np.ndarray) -> Parts:
        body = (ego_body_parts(self.ego_box, world_from_base) if self.scene.ego_body
                else Parts.empty())
        if not self.scene.ego_hood:
            return body
        x0, x1, y0, y1, z0, z1 = self.scene.ego_hood
        centre = world_from_base @ np.array([(x0 + x1) / 2, (y0 + y1) / 2, (z0 + z1) / 2, 1.0])
        builder = PartBuilder()
        builder.box(centre[:3], (x1 - x0, y1 - y0, z1 - z0), 0.0, SELF, 0,
                    yaw=math.atan2(world_from_base[1, 0], world_from_base[0, 0]))
        return Parts.concat([body, builder.build()])

    def step(self) -> SimFrame:
        """Simulate the next frame, then advance the world by one frame period."""
        traffic = self.traffic
        ego_x = float(traffic.x[0])
        self.world.update(ego_x - self.half_window, ego_x + self.half_window)
        period = self.scene.frame_period
        stamp_ns = self.scene.start_time_ns + int(round(self.index * period * 1e9))
        offsets_ns = [int(round(s.stamp_offset * 1e9)) for s in self.config.sensors]
        poses, parts = [], []
        for offset_ns in offsets_ns:
            dt = offset_ns * 1e-9
            pose = traffic.ego_pose(dt)
            poses.append(pose)
            parts.append(Parts.concat([self.world.parts, traffic.agent_parts(dt),
                                       self._ego_body(pose)]))
        results = self.scanner.scan(parts, poses, self.ground, self.rng)
        clouds = [SensorScan(sensor.name, sensor.frame_id, stamp_ns + offset_ns, r.points,
                             self.lut[r.labels], r.instances, r.world_from_sensor)
                  for sensor, offset_ns, r in zip(self.config.sensors, offsets_ns, results)]
        base = traffic.ego_pose(0.0)
        objects = Objects.concat([self.world.objects, traffic.objects(0.0)])
        boxes = boxes_in_base(objects, base, self.lut, self.half_window)
        frame = SimFrame(self.index, stamp_ns, clouds, boxes, base)
        traffic.step(period)
        self.index += 1
        return frame
