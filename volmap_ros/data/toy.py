"""``toy:SEED[:FRAMES]``: box-world frames for smoke tests (no simulator, no ray casting)."""

from __future__ import annotations

import numpy as np

from volmap_ros.config import VolMapConfig
from volmap_ros.data.frames import LabelledFrame, sort_by_sensor
from volmap_ros.fusion import Points


def toy_frames(config: VolMapConfig, count: int, seed: int = 0, ground_points: int = 3000,
               objects: int = 4) -> list[LabelledFrame]:
    """Box-world frames for smoke tests and examples (no simulator, no ray casting).

    Each frame: ``ground_points`` background points per sensor spread over the ROI, and
    ``objects`` cars (4 x 1.8 x 1.5 m) or trucks (10 x 2.5 x 3 m) filled with 400 points each;
    the sensor of a point is its azimuth sector, its ring its height share. Brighter objects.
    """
    rng = np.random.default_rng(seed)
    g = config.grid
    n_sensors = len(config.sensors)
    car, truck = (config.class_names.index(n) if n in config.class_names else 1
                  for n in ('car', 'truck'))
    frames = []
    for number in range(count):
        n = ground_points * n_sensors
        xyz = [np.stack([rng.uniform(g.x_min, g.x_max, n), rng.uniform(g.y_min, g.y_max, n),
                         rng.normal(0.0, 0.03, n)], axis=1)]
        labels = [np.zeros(n, np.uint8)]
        kinds = rng.choice([car, truck], size=objects)
        for kind in kinds:
            length, width, height = (4.0, 1.8, 1.5) if kind == car else (10.0, 2.5, 3.0)
            cx = rng.uniform(g.x_min + length, g.x_max - length)
            cy = rng.uniform(g.y_min + width, g.y_max - width)
            xyz.append(np.stack([cx + rng.uniform(-length / 2, length / 2, 400),
                                 cy + rng.uniform(-width / 2, width / 2, 400),
                                 rng.uniform(0.2, height, 400)], axis=1))
            labels.append(np.full(400, kind, np.uint8))
        xyz_all = np.concatenate(xyz).astype(np.float32)
        label_all = np.concatenate(labels)
        azimuth = np.arctan2(xyz_all[:, 1], xyz_all[:, 0])
        sensor = np.minimum((azimuth + np.pi) / (2 * np.pi) * n_sensors,
                            n_sensors - 1).astype(np.uint8)
        layers = np.array([s.layers for s in config.sensors], np.uint16)[sensor]
        ring = np.minimum(np.clip(xyz_all[:, 2], 0, 3) / 3 * layers, layers - 1).astype(np.uint16)
        intensity = (np.where(label_all > 0, 0.6, 0.2)
                     * rng.uniform(0.8, 1.2, label_all.size)).astype(np.float32)
        points, label_all = sort_by_sensor(Points(xyz_all, intensity, ring, sensor, layers),
                                           label_all)
        frames.append(LabelledFrame(points, label_all, f'toy:{seed}/{number}'))
    return frames
