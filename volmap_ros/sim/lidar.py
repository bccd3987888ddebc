"""LiDAR models: the sensor physics, the KITTI HDL-64E's laser table, and the scanning of a rig
(scan pattern from the rig config, ray casting, range noise, dropout, intensity).

Each sensor of ``VolMapConfig.sensors`` scans ``horizontal_fov_deg`` in steps of
``horizontal_resolution_deg`` (centred on its x axis) at each of its ``vertical_angles_deg``. A
scan starts at a random sub-step phase, so consecutive scans sample different azimuths. The
rays of all sensors of a frame are cast together (one batch), each sensor at its own pose and
seeing the scene at its own stamp.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from volmap_ros.config import SensorConfig, VolMapConfig
from volmap_ros.fusion import Extrinsic
from volmap_ros.sim.frames import POINT_DTYPE
from volmap_ros.sim.ground import Ground
from volmap_ros.sim.parts import Parts, SELF
from volmap_ros.sim.raycast import cast, ground_normals, part_normals, ScanGrid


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


@dataclass
class SensorModel:
    """One LiDAR: its config, mount and scan pattern."""

    config: SensorConfig
    base_from_sensor: np.ndarray   # (4, 4)
    elevations: np.ndarray         # (L,) rad, ascending
    columns: int
    step: float                    # rad

    offsets: np.ndarray | None = None   # (L,) emitter height over the origin (m), or None

    @classmethod
    def from_config(cls, sensor: SensorConfig, model: LidarModel | None = None
                    ) -> 'SensorModel':
        """The sensor's scan; ``model``'s measured elevations and offsets replace the config's
        for a sensor with as many layers."""
        columns = max(1, int(round(sensor.horizontal_fov_deg / sensor.horizontal_resolution_deg)))
        angles = sensor.vertical_angles_deg
        offsets = None
        if model is not None and len(model.vertical_angles_deg) == sensor.layers:
            angles = model.vertical_angles_deg
            if model.vertical_offsets_m:
                offsets = np.asarray(model.vertical_offsets_m, dtype=np.float64)
        return cls(sensor, Extrinsic.from_sensor(sensor).as_matrix(),
                   np.deg2rad(np.asarray(angles, dtype=np.float64)), columns,
                   float(np.deg2rad(sensor.horizontal_resolution_deg)), offsets)

    @property
    def rays(self) -> int:
        return self.columns * int(self.elevations.size)

    def grid(self, offset: int, phase: float) -> ScanGrid:
        """The scan's rays; ``phase`` in [-0.5, 0.5) shifts every azimuth by that many steps."""
        azimuth0 = (self.columns - 1) / 2 * self.step + phase * self.step
        return ScanGrid(offset, self.columns, self.elevations, azimuth0, self.step,
                        self.config.min_range, self.config.max_range)


@dataclass
class ScanResult:
    """One sensor's simulated cloud: points (N,) POINT_DTYPE in the sensor frame, internal
    labels (N,) uint8 and instances (N,) uint16, world_from_sensor (4, 4)."""

    points: np.ndarray
    labels: np.ndarray
    instances: np.ndarray
    world_from_sensor: np.ndarray


class RigScanner:
    """Casts the scans of every sensor of a rig and turns the hits into LiDAR points."""

    def __init__(self, config: VolMapConfig, model: LidarModel | None = None) -> None:
        self.config = config
        self.model = model or LidarModel()
        self.sensors = [SensorModel.from_config(s, self.model) for s in config.sensors]

    def scan(self, parts: Sequence[Parts], world_from_base: Sequence[np.ndarray],
             ground: Ground | None, rng: np.random.Generator) -> list[ScanResult]:
        """Scan the world once with every sensor.

        Args:
            parts: per sensor, the world-frame parts at that sensor's stamp.
            world_from_base: per sensor, the (4, 4) ego pose at that sensor's stamp.
            ground: the ground height field (None: no ground).
            rng: noise, dropout, scan phase and porous-return draws.

        Returns:
            One ScanResult per sensor, in rig order; points ordered by column (time), then ring.
        """
        sensors = self.sensors
        count = len(sensors)
        if len(parts) != count or len(world_from_base) != count:
            raise ValueError(f'need parts and poses for {count} sensors, got {len(parts)} and '
                             f'{len(world_from_base)}')
        poses = np.stack([np.asarray(p) @ s.base_from_sensor
                          for p, s in zip(world_from_base, sensors)])
        phases = rng.uniform(-0.5, 0.5, count)
        grids, local_dirs = [], []
        offset = 0
        for sensor, phase in zip(sensors, phases):
            grid = sensor.grid(offset, float(phase))
            grids.append(grid)
            local_dirs.append(grid.directions())
            offset += grid.size
        world_dirs = np.concatenate([d @ pose[:3, :3].T for d, pose in zip(local_dirs, poses)])
        part_offsets = np.concatenate([[0], np.cumsum([len(p) for p in parts])])
        all_parts = Parts.concat(list(parts))
        ray_offsets = None   # (N, 3) world offset of each ray's emitter from its sensor origin
        if any(sensor.offsets is not None for sensor in sensors):
            ray_offsets = np.concatenate([
                np.zeros((g.size, 3)) if sensor.offsets is None
                else np.tile(sensor.offsets, g.columns)[:, None] * pose[None, :3, 2]
                for sensor, g, pose in zip(sensors, grids, poses)])
        hits = cast(all_parts, part_offsets, poses[:, :3, 3], poses[:, :3, :3], grids,
                    world_dirs, ground, rng, ray_offsets)

        ray = np.flatnonzero(hits.part > -2)
        part = hits.part[ray]
        t = hits.t[ray]
        on_part = part >= 0
        safe_part = np.where(on_part, part, 0)
        if len(all_parts):
            label = np.where(on_part, all_parts.label[safe_part], 0).astype(np.uint8)
            instance = np.where(on_part, all_parts.instance[safe_part], 0).astype(np.uint16)
            refl = np.where(on_part, all_parts.reflectivity[safe_part], 0.0)
        else:
            label = np.zeros(ray.size, np.uint8)
            instance = np.zeros(ray.size, np.uint16)
            refl = np.zeros(ray.size)
        keep = label != SELF
        ray, part, t, on_part = ray[keep], part[keep], t[keep], on_part[keep]
        label, instance, refl = label[keep], instance[keep], refl[keep]
        sensor_of_ray = np.searchsorted(np.array([g.offset for g in grids]), ray, side='right') - 1
        origin = poses[sensor_of_ray, :3, 3]
        if ray_offsets is not None:
            origin = origin + ray_offsets[ray]
        direction = world_dirs[ray]
        point = origin + t[:, None] * direction
        normal = np.empty_like(point)
        ground_hit = ~on_part
        if ground_hit.any() and ground is not None:
            normal[ground_hit] = ground_normals(ground, point[ground_hit])
            refl[ground_hit] = ground.reflectivity(point[ground_hit, 0], point[ground_hit, 1])
        if on_part.any():
            normal[on_part] = part_normals(all_parts, part[on_part], point[on_part])
        cos_inc = np.abs((normal * direction).sum(axis=1))
        porous = hits.porous[ray]
        cos_inc[porous] = rng.uniform(0.3, 1.0, int(porous.sum()))
        m = self.model
        signal = (refl * (m.diffuse + (1 - m.diffuse) * cos_inc)
                  / (1 + (t / m.falloff_range) ** 2))

        configs = [s.config for s in sensors]
        sigma = np.array([c.range_noise_std for c in configs])[sensor_of_ray]
        dropout = np.array([c.dropout for c in configs])[sensor_of_ray]
        min_range = np.array([c.min_range for c in configs])[sensor_of_ray]
        max_range = np.array([c.max_range for c in configs])[sensor_of_ray]
        measured = t + rng.standard_normal(t.size) * sigma
        intensity = (signal * (1 + m.intensity_noise * rng.standard_normal(t.size))
                     + m.intensity_offset_noise * rng.standard_normal(t.size))
        ok = ((signal >= m.detection_threshold) & (measured >= min_range)
              & (measured <= max_range) & (rng.random(t.size) >= dropout))
        if not m.default_intensity:   # opt-in: per-material gains, weak returns read 0
            gain = np.where(~on_part, m.ground_gain,
                            np.where(label == 0, m.clutter_gain, m.object_gain))
            if m.layer_gains:
                layer_gain = np.ones(ray.size)
                for s, grid in enumerate(grids):   # a loop over sensors, not rays
                    if len(m.layer_gains) == grid.layers:
                        mine = sensor_of_ray == s
                        layer_gain[mine] = np.asarray(m.layer_gains)[
                            (ray[mine] - grid.offset) % grid.layers]
                gain = gain * layer_gain
            intensity = intensity * gain
            intensity[intensity < m.zero_below] = 0.0

        results = []
        bounds = np.searchsorted(sensor_of_ray, np.arange(count + 1), side='left')
        for s, (sensor, grid) in enumerate(zip(sensors, grids)):
            rows = np.arange(bounds[s], bounds[s + 1])
            rows = rows[ok[rows]]
            local = ray[rows] - grid.offset
            column, ring = np.divmod(local, grid.layers)
            points = np.zeros(rows.size, POINT_DTYPE)
            xyz = local_dirs[s][local] * measured[rows, None]
            if sensor.offsets is not None:
                xyz[:, 2] += sensor.offsets[ring]
            points['x'], points['y'], points['z'] = xyz[:, 0], xyz[:, 1], xyz[:, 2]
            points['intensity'] = np.clip(intensity[rows], 0.0, 1.0)
            points['ring'] = ring
            points['time'] = column * (grid.step / (2 * np.pi) * m.spin_period)
            results.append(ScanResult(points, label[rows], instance[rows], poses[s]))
        return results
