"""``sim:SEEDS[:FRAMES]``: drives simulated on the fly (:mod:`volmap_ros.sim`).

``sim:1000-1399:10`` is 400 drives of 10 frames; seeds are ranges or comma lists.
"""

from __future__ import annotations

import dataclasses
import multiprocessing
import sys
from typing import Iterator, Sequence

import numpy as np

from volmap_ros.config import VolMapConfig
from volmap_ros.data.frames import DataSourceError, frame_from_scans, LabelledFrame


PROFILES = ('', 'kitti')
"""Simulation profiles of ``sim:SEEDS:FRAMES:PROFILE``: '' the default scene, ``kitti`` KITTI's
real HDL-64E (:func:`volmap_ros.sim.scene.kitti_scene`: measured lasers and offsets, bonnet,
intensity, street clutter)."""


def _simulate_seed(args: tuple[VolMapConfig, int, int, tuple[float, float] | None, bool, str]
                   ) -> list[LabelledFrame]:
    """All frames of one simulated drive (a worker function: picklable arguments)."""
    config, seed, frames, density, ego_body, profile = args
    simulator = simulator_for(config, seed, density, ego_body, profile)
    return [frame_from_scans(config, frame, f'sim:{seed}/{number}')
            for number, frame in enumerate(simulator.frames(frames))]


def simulator_for(config: VolMapConfig, seed: int, density: tuple[float, float] | None,
                  ego_body: bool, profile: str):
    """The :class:`~volmap_ros.sim.Simulator` of one ``sim:`` seed (the drive its frames come
    from; the object bank reads its boxes and instances too)."""
    from volmap_ros.sim import SceneConfig, Simulator
    from volmap_ros.sim.scene import kitti_scene

    if profile not in PROFILES:
        raise DataSourceError(f'simulation profile {profile!r}: expected kitti or nothing')
    value = SceneConfig().density
    if density is not None:
        low, high = density
        rng = np.random.default_rng([seed, 77])
        value = low if high <= low else float(rng.uniform(low, high))
    scene = None
    if profile == 'kitti':
        scene = kitti_scene(density=value)
    elif density is not None or not ego_body:
        scene = SceneConfig(density=value, ego_body=ego_body)
    return Simulator(simulation_rig(config), scene, seed=seed)


def simulation_rig(config: VolMapConfig, margin_deg: float = 8.0) -> VolMapConfig:
    """The rig to simulate for training on ``config``: with a front-view ROI (KITTI's 90
    degrees), a sensor at the base origin facing forward scans only the ROI's azimuths plus
    ``margin_deg``, which leaves every point in the ROI as it is and is ~3.5 times faster for
    the HDL-64E. Any other rig is returned unchanged."""
    fov = config.grid.azimuth_fov_deg
    if fov >= 360.0:
        return config
    sensors = []
    for sensor in config.sensors:
        centred = (abs(sensor.translation[0]) < 1e-6 and abs(sensor.translation[1]) < 1e-6
                   and all(abs(a) < 1e-6 for a in sensor.rotation_rpy_deg))
        if centred and sensor.horizontal_fov_deg > fov + margin_deg:
            sensor = dataclasses.replace(sensor, horizontal_fov_deg=fov + margin_deg)
        sensors.append(sensor)
    return dataclasses.replace(config, sensors=tuple(sensors))


class SimulatedFrames:
    """Frames simulated on the fly: ``frames_per_seed`` frames of one drive per seed.

    ``density`` is the scene's traffic density: None for the simulator's default scene, or a
    range (low, high) from which each seed draws its own (low == high: that value).
    ``ego_body`` False: the ego's body does not occlude the sensors (a roof LiDAR well above
    the roof, as KITTI's: the simulator's body box would hide its lower lasers). With
    ``workers`` > 1 the drives are simulated in a process pool.
    """

    def __init__(self, config: VolMapConfig, seeds: Sequence[int], frames_per_seed: int = 10,
                 density: tuple[float, float] | None = None, workers: int = 1,
                 ego_body: bool = True, profile: str = '') -> None:
        if frames_per_seed < 1:
            raise DataSourceError(f'frames per seed must be >= 1, got {frames_per_seed}')
        if profile not in PROFILES:
            raise DataSourceError(f'simulation profile {profile!r}: expected kitti or nothing')
        self.profile = profile
        self.config = config
        self.seeds = list(seeds)
        self.frames_per_seed = frames_per_seed
        self.density = density
        self.workers = workers
        self.ego_body = ego_body

    def __len__(self) -> int:
        return len(self.seeds) * self.frames_per_seed

    def __iter__(self) -> Iterator[LabelledFrame]:
        jobs = [(self.config, seed, self.frames_per_seed, self.density, self.ego_body,
                 self.profile) for seed in self.seeds]
        if self.workers <= 1 or len(jobs) == 1:
            for job in jobs:
                yield from _simulate_seed(job)
            return
        # Not fork: the calling process may run threads (torch, a DDS participant) whose locks a
        # forked child inherits held. A forkserver forks from a fresh process that imported
        # this module once.
        if 'forkserver' in multiprocessing.get_all_start_methods():
            context = multiprocessing.get_context('forkserver')
            context.set_forkserver_preload([__name__])
        else:
            context = multiprocessing.get_context('spawn')
        with context.Pool(min(self.workers, len(jobs)), initializer=_single_thread) as pool:
            for frames in pool.imap(_simulate_seed, jobs):
                yield from frames


def _single_thread() -> None:
    # torch only where something imported it: simulating needs none, and the forkserver's
    # preload of this module no longer pays its import (~2 s of CPU)
    torch = sys.modules.get('torch')
    if torch is not None:
        torch.set_num_threads(1)


def parse_density(text: str) -> tuple[float, float] | None:
    """``''`` -> None (default scene), ``'0.5'`` -> (0.5, 0.5), ``'0.2-0.9'`` -> (0.2, 0.9)."""
    if not text:
        return None
    low, _, high = text.partition('-')
    try:
        values = (float(low), float(high or low))
    except ValueError:
        raise DataSourceError(f'density {text!r}: expected D or LOW-HIGH in [0, 1]') from None
    if not 0.0 <= values[0] <= values[1] <= 1.0:
        raise DataSourceError(f'density {text!r}: expected 0 <= LOW <= HIGH <= 1')
    return values
