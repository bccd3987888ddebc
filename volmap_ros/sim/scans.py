"""Scans to time the cycle on: full-rate synthetic scans of a rig's sensors, where the real
KITTI scans lie, and the sensor messages a driver would publish of either.

``volmap bench``, ``volmap compare`` and the tools under ``tools/`` take their inputs from here.
A synthetic scan is the worst case for a latency budget: every ray of the sensor returns (minus
its dropout), from the ground or an obstacle, with the x, y, z, intensity, ring, time fields of
a live driver (cocoon ~11.4k points over five sensors, KITTI HDL-64 ~127k with ~1/4 in the front
90 degrees). The full simulator (:class:`~volmap_ros.sim.Simulator`) gives fewer points: no
return from the sky.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from volmap_ros.config import SensorConfig, VolMapConfig
from volmap_ros.fusion import Extrinsic

CLOUD_DTYPE = np.dtype([
    ('x', '<f4'), ('y', '<f4'), ('z', '<f4'), ('intensity', '<f4'), ('ring', '<u2'),
    ('time', '<f4'),
])
"""Fields of a synthetic cloud: a typical driver's (and the simulator's) point layout."""

REAL_SCANS = ('kitti_object/training/velodyne/*.bin', 'semantickitti/sequences/*/velodyne/*.bin')
"""Where the real HDL-64E scans (KITTI ``.bin``: x, y, z, intensity; no ring) lie under the real
data folder."""

OBSTACLE_SHARE = 0.6
"""Share of the rays of a synthetic scan that hit an obstacle 2 to 60 m away."""


def synthetic_scan(sensor: SensorConfig, rng: np.random.Generator) -> np.ndarray:
    """One full scan of ``sensor`` in its own frame: (N,) CLOUD_DTYPE.

    Every ray (layers x horizontal FOV / resolution) returns, from the ground plane z = 0 of the
    vehicle frame or from an obstacle 2 to 60 m away (OBSTACLE_SHARE of the rays), else from 20 m
    up to max_range; rays are dropped with the sensor's dropout probability.
    """
    half = sensor.horizontal_fov_deg / 2.0
    azimuth = np.deg2rad(np.arange(-half, half, sensor.horizontal_resolution_deg))
    elevation = np.deg2rad(np.asarray(sensor.vertical_angles_deg, np.float64))
    az, el = np.meshgrid(azimuth, elevation)  # (layers, columns)
    ring = np.broadcast_to(np.arange(elevation.size, dtype=np.uint16)[:, None], az.shape)
    direction = np.stack([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)], -1)
    extrinsic = Extrinsic.from_sensor(sensor)
    down = direction @ extrinsic.rotation[2]  # z component of the ray in the vehicle frame
    with np.errstate(divide='ignore', invalid='ignore'):
        ground = np.where(down < -1e-6, -extrinsic.translation[2] / down, np.inf)
    obstacle = np.where(rng.random(az.shape) < OBSTACLE_SHARE, rng.uniform(2.0, 60.0, az.shape),
                        rng.uniform(20.0, sensor.max_range, az.shape))
    distance = np.minimum(ground, obstacle)
    distance = distance + rng.normal(0.0, sensor.range_noise_std, az.shape)
    keep = ((distance > sensor.min_range) & (distance < sensor.max_range)
            & (rng.random(az.shape) >= sensor.dropout))
    points = np.zeros(int(np.count_nonzero(keep)), CLOUD_DTYPE)
    xyz = direction[keep] * distance[keep][:, None]
    points['x'], points['y'], points['z'] = xyz[:, 0], xyz[:, 1], xyz[:, 2]
    points['intensity'] = rng.beta(2.0, 5.0, points.size)
    points['ring'] = ring[keep]
    points['time'] = ((az[keep] + np.deg2rad(half)) / (2 * np.pi) * 0.1).astype(np.float32)
    return points


def synthetic_clouds(config: VolMapConfig, count: int, seed: int
                     ) -> list[dict[str, np.ndarray]]:
    """``count`` frames of the rig, each {sensor name: :func:`synthetic_scan`} (seeded)."""
    rng = np.random.default_rng(seed)
    return [{s.name: synthetic_scan(s, rng) for s in config.sensors} for _ in range(count)]


def simulated_clouds(config: VolMapConfig, count: int, seed: int
                     ) -> list[dict[str, np.ndarray]]:
    """``count`` frames of a simulated drive (the default scene), {sensor name: points}."""
    from volmap_ros.sim import SceneConfig, Simulator

    simulator = Simulator(config, SceneConfig(), seed=seed)
    return [{scan.sensor: scan.points for scan in frame.clouds}
            for frame in simulator.frames(count)]


def real_scan_paths(folder: str | os.PathLike) -> list[Path]:
    """The real KITTI scans (REAL_SCANS) under ``folder``, sorted; empty where there are none."""
    return sorted(p for pattern in REAL_SCANS for p in Path(folder).glob(pattern))


def scan_messages(config: VolMapConfig, clouds: Sequence[Mapping[str, np.ndarray]]
                  ) -> list[dict[str, Any]]:
    """Per frame, {sensor name: rclpy PointCloud2 in the sensor's frame}, ten frames a second.

    Args:
        config: the rig; every sensor of it must have a cloud in every frame.
        clouds: per frame, {sensor name: (N,) structured cloud with x, y, z}.
    """
    from builtin_interfaces.msg import Time
    from std_msgs.msg import Header

    from volmap_ros.pointcloud import rclpy_cloud

    frames = []
    for number, frame in enumerate(clouds):
        stamp = Time(sec=1_700_000_000 + number // 10, nanosec=(number % 10) * 100_000_000)
        frames.append({s.name: rclpy_cloud(frame[s.name], Header(stamp=stamp,
                                                                 frame_id=s.frame_id))
                       for s in config.sensors})
    return frames
