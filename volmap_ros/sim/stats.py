"""Statistics of simulated frames: points per frame and class, multi-sensor coverage, ranges.

Used by the statistics test and by ``volmap simulate --stats``; all bounds the physics sets
(nothing beyond a sensor's range, nothing below the ground) can be checked from the summary.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from volmap_ros.config import VolMapConfig
from volmap_ros.sim.frames import SimFrame
from volmap_ros.sim.ground import Ground

RANGE_BINS = np.arange(0.0, 125.0, 5.0)


@dataclass
class SequenceStats:
    """Accumulates statistics over frames (:meth:`add`), then :meth:`summary` / :meth:`format`.

    ``ground`` (the simulator's) enables the height-above-ground check of every point.
    """

    config: VolMapConfig
    ground: Ground | None = None
    frames: int = 0
    points: list[int] = field(default_factory=list)
    class_points: np.ndarray | None = None
    sensor_points: np.ndarray | None = None
    range_histogram: np.ndarray = field(
        default_factory=lambda: np.zeros(RANGE_BINS.size, np.int64))
    max_range_excess: float = -np.inf
    min_range_margin: float = np.inf
    min_height_above_ground: float = np.inf
    below_ground_points: int = 0
    visible_objects: int = 0
    multi_sensor_objects: int = 0
    near_boxes: int = 0
    near_boxes_seen: int = 0
    points_per_object: dict[int, list[int]] = field(default_factory=dict)
    intensity_sum: np.ndarray | None = None

    def add(self, frame: SimFrame) -> None:
        classes = len(self.config.class_names)
        if self.class_points is None:
            self.class_points = np.zeros(classes, np.int64)
            self.sensor_points = np.zeros(len(self.config.sensors), np.int64)
            self.intensity_sum = np.zeros(classes)
        self.frames += 1
        self.points.append(frame.num_points)
        seen_by: list[np.ndarray] = []
        instance_counts: list[np.ndarray] = []
        for index, (sensor, scan) in enumerate(zip(self.config.sensors, frame.clouds)):
            p = scan.points
            xyz = np.stack([p['x'], p['y'], p['z']], axis=1).astype(np.float64)
            rng = np.linalg.norm(xyz, axis=1)
            self.sensor_points[index] += rng.size
            self.class_points += np.bincount(scan.labels, minlength=classes)[:classes]
            self.intensity_sum += np.bincount(scan.labels, weights=p['intensity'],
                                              minlength=classes)[:classes]
            self.range_histogram += np.histogram(
                rng, bins=np.append(RANGE_BINS, np.inf))[0]
            if rng.size:
                self.max_range_excess = max(self.max_range_excess,
                                            float(rng.max() - sensor.max_range))
                self.min_range_margin = min(self.min_range_margin,
                                            float(rng.min() - sensor.min_range))
            if self.ground is not None and scan.world_from_sensor is not None and rng.size:
                pose = scan.world_from_sensor
                world = xyz @ pose[:3, :3].T + pose[:3, 3]
                gx, gy = self.ground.gradient(world[:, 0], world[:, 1])
                height = ((world[:, 2] - self.ground.height(world[:, 0], world[:, 1]))
                          / np.sqrt(1 + gx * gx + gy * gy))
                self.min_height_above_ground = min(self.min_height_above_ground,
                                                   float(height.min()))
                # Range noise may push a return into the surface it hit; backed off along its
                # ray by 5 sigma, every point must lie above the ground.
                back = np.maximum(rng - 5 * sensor.range_noise_std, 0.0) / np.maximum(rng, 1e-9)
                world = (xyz * back[:, None]) @ pose[:3, :3].T + pose[:3, 3]
                below = world[:, 2] - self.ground.height(world[:, 0], world[:, 1]) < -1e-3
                self.below_ground_points += int(below.sum())
            objects = np.unique(scan.instances[scan.instances > 0])
            seen_by.append(objects)
            instance_counts.append(scan.instances[scan.instances > 0])
        all_seen = np.concatenate(seen_by)
        if all_seen.size:
            ids, sensors = np.unique(all_seen, return_counts=True)
            self.visible_objects += ids.size
            self.multi_sensor_objects += int((sensors > 1).sum())
            ids_all, counts = np.unique(np.concatenate(instance_counts), return_counts=True)
            box_class = dict(zip(frame.boxes['instance'].tolist(),
                                 frame.boxes['class_id'].tolist()))
            for ident, count in zip(ids_all.tolist(), counts.tolist()):   # tens per frame
                self.points_per_object.setdefault(box_class.get(ident, 0), []).append(count)
        else:
            ids = np.zeros(0, np.uint16)
        near = np.hypot(frame.boxes['center'][:, 0], frame.boxes['center'][:, 1]) < 20.0
        self.near_boxes += int(near.sum())
        self.near_boxes_seen += int(np.isin(frame.boxes['instance'][near], ids).sum())

    def summary(self) -> dict[str, object]:
        names = self.config.class_names
        frames = max(self.frames, 1)
        points = np.asarray(self.points, dtype=np.float64)
        class_points = self.class_points if self.class_points is not None else np.zeros(
            len(names))
        sensor_points = self.sensor_points if self.sensor_points is not None else np.zeros(
            len(self.config.sensors))
        intensity = (self.intensity_sum / np.maximum(class_points, 1)
                     if self.intensity_sum is not None else np.zeros(len(names)))
        return {
            'frames': self.frames,
            'points_per_frame': float(points.mean()) if points.size else 0.0,
            'points_per_frame_std': float(points.std()) if points.size else 0.0,
            'points_per_frame_min': int(points.min()) if points.size else 0,
            'points_per_frame_max': int(points.max()) if points.size else 0,
            'class_points_per_frame': {n: float(c) / frames
                                       for n, c in zip(names, class_points)},
            'sensor_points_per_frame': {s.name: float(c) / frames
                                        for s, c in zip(self.config.sensors, sensor_points)},
            'mean_intensity': {n: float(v) for n, v in zip(names, intensity)},
            'visible_objects_per_frame': self.visible_objects / frames,
            'multi_sensor_fraction': self.multi_sensor_objects / max(self.visible_objects, 1),
            'near_boxes_seen_fraction': self.near_boxes_seen / max(self.near_boxes, 1),
            'points_per_object': {names[c]: float(np.mean(v))
                                  for c, v in sorted(self.points_per_object.items())},
            'range_histogram': {f'{lo:.0f}-{lo + 5:.0f}': int(c)
                                for lo, c in zip(RANGE_BINS, self.range_histogram)},
            'max_range_excess': self.max_range_excess,
            'min_range_margin': self.min_range_margin,
            'min_height_above_ground': self.min_height_above_ground,
            'below_ground_points': self.below_ground_points,
        }

    def format(self) -> str:  # noqa: A003 - the report's natural name
        s = self.summary()
        lines = [
            f'frames: {s["frames"]}',
            f'points/frame: {s["points_per_frame"]:.0f} +- {s["points_per_frame_std"]:.0f} '
            f'(min {s["points_per_frame_min"]}, max {s["points_per_frame_max"]})',
            'points/frame by class: ' + ', '.join(
                f'{k} {v:.0f}' for k, v in s['class_points_per_frame'].items()),
            'points/frame by sensor: ' + ', '.join(
                f'{k} {v:.0f}' for k, v in s['sensor_points_per_frame'].items()),
            'mean intensity by class: ' + ', '.join(
                f'{k} {v:.3f}' for k, v in s['mean_intensity'].items()),
            'points per visible object: ' + ', '.join(
                f'{k} {v:.0f}' for k, v in s['points_per_object'].items()),
            f'visible objects/frame: {s["visible_objects_per_frame"]:.1f}, seen by more than '
            f'one sensor: {100 * s["multi_sensor_fraction"]:.1f} %, boxes within 20 m seen: '
            f'{100 * s["near_boxes_seen_fraction"]:.1f} %',
            'range histogram (m: points): ' + ', '.join(
                f'{k}: {v}' for k, v in s['range_histogram'].items() if v),
            f'max range - sensor max_range: {s["max_range_excess"]:.3f} m; '
            f'min range - sensor min_range: {s["min_range_margin"]:.3f} m; '
            f'lowest point above the ground: {s["min_height_above_ground"]:.3f} m; points below '
            f'the ground even 5 sigma back along their ray: {s["below_ground_points"]}',
        ]
        return '\n'.join(lines)
