"""Frame sources for training and evaluation, augmentation, and volume samples.

Every source yields :class:`LabelledFrame` objects: the fused vehicle-frame points of one cycle
with a ground-truth class per point. Sources:

* ``sim:SEEDS[:FRAMES]``: scenes simulated on the fly, ``FRAMES`` frames per seed
  (``sim:1000-1399:10`` is 400 drives of 10 frames; seeds are ranges or comma lists);
* ``bag:PATH``: simulated rosbag2 bags with ground truth, read by :mod:`volmap_ros.bagio`;
* ``kitti:PATH[:IDS]``: a KITTI object folder (velodyne + label_2 + calib), labels from the
  3D boxes (see :mod:`volmap_ros.kitti`); ``IDS`` a comma list or ``A-B`` range of frames;
* ``kitti-tracking:DIR[:SEQ[:FRAMES]]``: KITTI tracking sequences, labels from the 3D boxes by
  the same rules (see :mod:`volmap_ros.kitti_tracking`);
* ``semantickitti:SEQUENCE_DIR[:IDS]``: SemanticKITTI scans with per-point labels;
* ``squeezeseg:PATH``: SqueezeSeg's KITTI ``.npy`` frames (a file, a folder or a comma list);
* ``labelled:PATH``: bags that carry a labelled PointCloud2 in the vehicle frame (fields x, y,
  z, intensity, a label field, and optionally ring and sensor; see :class:`LabelledCloudBag`);
* ``cache:PATH``: frames saved earlier by :func:`save_frames` (``.npz``);
* ``toy:SEED[:FRAMES]``: box-world frames for smoke tests (:func:`toy_frames`).

A training sample (:class:`Sample`) is the encoded volume, the per-cell target (the majority
class of the cell's labelled points, UNLABELLED for empty cells) and the per-point ground truth
with each point's cell for the IoU on raw points.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
import math
import multiprocessing
import os
from pathlib import Path
from typing import Callable, Iterable, Iterator, Mapping, Sequence

import numpy as np
import torch
from torch.utils.data import Dataset

from volmap_ros.config import VolMapConfig
from volmap_ros.fusion import Extrinsic, Points, rings_from_elevation, SensorFrontend
from volmap_ros.volume import UNLABELLED, VolumeEncoder


class DataSourceError(ValueError):
    """A data source spec or file is malformed or missing; the message names it."""


@dataclass
class LabelledFrame:
    """One cycle's fused points with ground truth, in the order :func:`fusion.fuse` gives.

    Attributes:
        points: (N) vehicle-frame points, grouped by sensor index in rig order.
        labels: (N,) uint8 class per point, UNLABELLED for ignored or unknown points.
        name: where the frame came from (for logs), e.g. ``sim:1003/7``.
    """

    points: Points
    labels: np.ndarray
    name: str = ''

    def __len__(self) -> int:
        return len(self.points)


@dataclass
class Sample:
    """One encoded frame.

    Attributes:
        volume: (C, H, W) float32 VolMap volume.
        target: (H, W) int64 class per cell, UNLABELLED for cells with no labelled point.
        labels: (N,) uint8 per-point ground truth.
        cell_index: (N,) int64 flat cell of each point, OUTSIDE_ROI (-1) outside.
    """

    volume: np.ndarray
    target: np.ndarray
    labels: np.ndarray
    cell_index: np.ndarray


# --------------------------------------------------------------------------- frame building

def sort_by_sensor(points: Points, labels: np.ndarray) -> tuple[Points, np.ndarray]:
    """Stable-sort points (N) and labels (N,) by sensor index, the order fuse() produces."""
    if len(points) and np.any(np.diff(points.sensor.astype(np.int16)) < 0):
        order = np.argsort(points.sensor, kind='stable')
        return points.select(order), labels[order]
    return points, labels


def frame_from_clouds(config: VolMapConfig, clouds: Mapping[str, np.ndarray | None],
                      labels: Mapping[str, np.ndarray | None], name: str = '') -> LabelledFrame:
    """Sensor-frame clouds and their per-point labels -> one fused :class:`LabelledFrame`.

    Args:
        config: the rig; sensors not in it are left out (the sensor ablation).
        clouds: sensor name -> (n,) structured cloud with x, y, z (intensity, ring optional).
        labels: sensor name -> (n,) integer class per point of that cloud.
        name: label of the frame for logs.
    """
    parts: list[Points] = []
    part_labels: list[np.ndarray] = []
    for index, sensor in enumerate(config.sensors):
        cloud = clouds.get(sensor.name)
        if cloud is None:
            continue
        cloud = cloud.reshape(-1)
        truth = np.asarray(labels[sensor.name]).reshape(-1)
        if truth.shape[0] != cloud.shape[0]:
            raise DataSourceError(f'{name}: sensor {sensor.name} has {cloud.shape[0]} points '
                                  f'but {truth.shape[0]} labels')
        finite = np.isfinite(cloud['x']) & np.isfinite(cloud['y']) & np.isfinite(cloud['z'])
        if not finite.all():
            cloud, truth = cloud[finite], truth[finite]
        parts.append(SensorFrontend(sensor, index).to_vehicle(cloud).points)
        part_labels.append(np.where(truth < 256, truth, UNLABELLED).astype(np.uint8))
    if not parts:
        return LabelledFrame(Points.empty(), np.zeros(0, np.uint8), name)
    points = Points(*(np.concatenate([getattr(p, f) for p in parts])
                      for f in ('xyz', 'intensity', 'ring', 'sensor', 'layers')))
    return LabelledFrame(points, np.concatenate(part_labels), name)


def select_sensors(frame: LabelledFrame, full: VolMapConfig, names: Sequence[str]
                   ) -> LabelledFrame:
    """The points of the named sensors only, re-indexed to ``full.with_sensors(names)``."""
    new_index = np.full(256, 255, np.uint8)
    for i, name in enumerate(names):
        new_index[full.sensor_names.index(full.sensor(name).name)] = i
    remapped = new_index[frame.points.sensor]
    keep = remapped != 255
    points = frame.points.select(keep)
    points.sensor = remapped[keep]
    sorted_points, labels = sort_by_sensor(points, frame.labels[keep])
    return LabelledFrame(sorted_points, labels, frame.name)


def split_by_sensor(frame: LabelledFrame, config: VolMapConfig) -> dict[str, Points]:
    """Points per sensor name (the input of :meth:`VolMapPipeline.segment`)."""
    return {name: frame.points.select(frame.points.sensor == i)
            for i, name in enumerate(config.sensor_names)
            if np.any(frame.points.sensor == i)}


# --------------------------------------------------------------------------- sources

def parse_ids(text: str) -> list[int]:
    """``'1000-1003,1010'`` -> [1000, 1001, 1002, 1003, 1010] (non-negative ids)."""
    ids: list[int] = []
    for part in text.split(','):
        part = part.strip()
        if not part:
            continue
        start, _, stop = part.partition('-')
        try:
            ids.extend(range(int(start), int(stop) + 1) if stop else [int(start)])
        except ValueError:
            raise DataSourceError(f'bad id list {text!r}: {part!r} is not N or A-B') from None
    if not ids:
        raise DataSourceError(f'bad id list {text!r}: no ids')
    return ids


def _simulate_seed(args: tuple[VolMapConfig, int, int, tuple[float, float] | None, bool]
                   ) -> list[LabelledFrame]:
    """All frames of one simulated drive (a worker function: picklable arguments)."""
    config, seed, frames, density, ego_body = args
    from volmap_ros.sim import SceneConfig, Simulator
    scene = None
    if density is not None or not ego_body:
        value = SceneConfig().density
        if density is not None:
            low, high = density
            rng = np.random.default_rng([seed, 77])
            value = low if high <= low else float(rng.uniform(low, high))
        scene = SceneConfig(density=value, ego_body=ego_body)
    simulator = Simulator(simulation_rig(config), scene, seed=seed)
    return [frame_from_scans(config, frame, f'sim:{seed}/{number}')
            for number, frame in enumerate(simulator.frames(frames))]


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


def frame_from_scans(config: VolMapConfig, frame, name: str = '') -> LabelledFrame:
    """A simulator :class:`~volmap_ros.sim.frames.SimFrame` (or one read from a bag) -> fused
    :class:`LabelledFrame`; scans without ground truth are an error."""
    scans = [scan for scan in frame.clouds if scan is not None]  # None: sensor missing
    clouds = {scan.sensor: scan.points for scan in scans}
    labels = {scan.sensor: scan.labels for scan in scans}
    unlabelled = [sensor for sensor, value in labels.items() if value is None]
    if unlabelled:
        raise DataSourceError(f'{name}: sensor {unlabelled[0]} has no ground-truth labels')
    return frame_from_clouds(config, clouds, labels, name)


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
                 ego_body: bool = True) -> None:
        if frames_per_seed < 1:
            raise DataSourceError(f'frames per seed must be >= 1, got {frames_per_seed}')
        self.config = config
        self.seeds = list(seeds)
        self.frames_per_seed = frames_per_seed
        self.density = density
        self.workers = workers
        self.ego_body = ego_body

    def __len__(self) -> int:
        return len(self.seeds) * self.frames_per_seed

    def __iter__(self) -> Iterator[LabelledFrame]:
        jobs = [(self.config, seed, self.frames_per_seed, self.density, self.ego_body)
                for seed in self.seeds]
        if self.workers <= 1 or len(jobs) == 1:
            for job in jobs:
                yield from _simulate_seed(job)
            return
        context = multiprocessing.get_context('fork' if os.name == 'posix' else 'spawn')
        with context.Pool(min(self.workers, len(jobs)), initializer=_single_thread) as pool:
            for frames in pool.imap(_simulate_seed, jobs):
                yield from frames


def _single_thread() -> None:
    torch.set_num_threads(1)


class SimulatedBags:
    """Frames with ground truth from bags written by ``volmap simulate`` (a file or folder)."""

    def __init__(self, config: VolMapConfig, paths: Sequence[str | os.PathLike]) -> None:
        self.config = config
        self.paths = [Path(p) for p in paths]

    def __iter__(self) -> Iterator[LabelledFrame]:
        from volmap_ros import bagio
        for path in self.paths:
            for number, frame in enumerate(bagio.read_frames(path, self.config)):
                yield frame_from_scans(self.config, frame, f'bag:{path.name}/{number}')


class KittiFrames:
    """A KITTI object folder through the rig's single sensor (the ``kitti`` preset)."""

    def __init__(self, config: VolMapConfig, root: str | os.PathLike,
                 frame_ids: Sequence[str] | None = None) -> None:
        from volmap_ros.kitti import KittiObjectDataset
        self.config = config
        self.dataset = KittiObjectDataset(root, config.class_names, frame_ids)

    def __len__(self) -> int:
        return len(self.dataset)

    def __iter__(self) -> Iterator[LabelledFrame]:
        sensor = self.config.sensors[0].name
        for index in range(len(self.dataset)):
            frame = self.dataset[index]
            yield frame_from_clouds(self.config, {sensor: frame.cloud}, {sensor: frame.labels},
                                    f'kitti:{frame.frame_id}')


class SemanticKittiFrames:
    """A SemanticKITTI sequence folder (velodyne/*.bin + labels/*.label), ids mapped by
    :data:`volmap_ros.kitti.SEMANTICKITTI_TO_CLASS`."""

    def __init__(self, config: VolMapConfig, root: str | os.PathLike,
                 frame_ids: Sequence[str] | None = None) -> None:
        self.config = config
        self.root = Path(root)
        if not (self.root / 'velodyne').is_dir() or not (self.root / 'labels').is_dir():
            raise DataSourceError(f'{self.root} is not a SemanticKITTI sequence folder '
                                  '(needs velodyne/ and labels/)')
        stems = sorted(p.stem for p in (self.root / 'velodyne').glob('*.bin')
                       if (self.root / 'labels' / f'{p.stem}.label').is_file())
        self.frame_ids = list(frame_ids) if frame_ids is not None else stems

    def __len__(self) -> int:
        return len(self.frame_ids)

    def __iter__(self) -> Iterator[LabelledFrame]:
        from volmap_ros.kitti import read_semantickitti
        sensor = self.config.sensors[0].name
        for stem in self.frame_ids:
            cloud, labels = read_semantickitti(self.root / 'velodyne' / f'{stem}.bin',
                                               self.root / 'labels' / f'{stem}.label',
                                               self.config.class_names)
            yield frame_from_clouds(self.config, {sensor: cloud}, {sensor: labels},
                                    f'semantickitti:{stem}')


class SqueezeSegFrames:
    """SqueezeSeg ``.npy`` frames (a file or a folder of them); see
    :func:`volmap_ros.kitti.read_squeezeseg`."""

    def __init__(self, config: VolMapConfig, paths: Sequence[str | os.PathLike]) -> None:
        self.config = config
        self.paths = [Path(p) for p in paths]

    def __len__(self) -> int:
        return len(self.paths)

    def __iter__(self) -> Iterator[LabelledFrame]:
        from volmap_ros.kitti import read_squeezeseg
        sensor = self.config.sensors[0].name
        for path in self.paths:
            cloud, labels = read_squeezeseg(path, self.config.class_names)
            yield frame_from_clouds(self.config, {sensor: cloud}, {sensor: labels},
                                    f'squeezeseg:{path.stem}')


class LabelledCloudBag:
    """Bags that carry a labelled ``sensor_msgs/PointCloud2`` in the vehicle frame.

    Each message on ``topic`` is one frame. Fields: x, y, z (vehicle frame), ``label_field``
    (class index into the config's class_names; values >= K are ignored), and optionally
    intensity (else 0), sensor (uint8 index into the rig's sensors; else 0) and ring (the layer
    within that sensor; else derived from the elevation seen from that sensor). The segmenter's
    own ``/volmap/labels`` output has exactly this layout, so a cloud whose labels were
    corrected by hand can be trained on directly.
    """

    def __init__(self, config: VolMapConfig, paths: Sequence[str | os.PathLike],
                 topic: str = '/volmap/labels', label_field: str = 'label') -> None:
        self.config = config
        self.paths = [Path(p) for p in paths]
        self.topic = topic
        self.label_field = label_field

    def __iter__(self) -> Iterator[LabelledFrame]:
        from rosbags.highlevel import AnyReader
        from rosbags.typesys import get_typestore, Stores

        from volmap_ros.pointcloud import read_points
        typestore = get_typestore(Stores.ROS2_JAZZY)
        for path in self.paths:
            with AnyReader([path], default_typestore=typestore) as reader:
                connections = [c for c in reader.connections if c.topic == self.topic]
                if not connections:
                    topics = sorted({c.topic for c in reader.connections})
                    raise DataSourceError(f'{path}: no topic {self.topic}; it has {topics}')
                for number, (connection, _stamp, raw) in enumerate(
                        reader.messages(connections=connections)):
                    cloud = read_points(reader.deserialize(raw, connection.msgtype))
                    yield self.frame(cloud, f'labelled:{path.name}/{number}')

    def frame(self, cloud: np.ndarray, name: str = '') -> LabelledFrame:
        """One decoded vehicle-frame cloud (N,) structured -> :class:`LabelledFrame`."""
        names = cloud.dtype.names or ()
        for needed in ('x', 'y', 'z', self.label_field):
            if needed not in names:
                raise DataSourceError(f'{name}: labelled cloud has no {needed!r} field; '
                                      f'fields: {list(names)}')
        cloud = cloud.reshape(-1)
        xyz = np.stack([cloud[a] for a in 'xyz'], axis=1).astype(np.float32)
        finite = np.isfinite(xyz).all(axis=1)
        cloud, xyz = cloud[finite], xyz[finite]
        count = len(self.config.sensors)
        sensor = (cloud['sensor'].astype(np.int64) if 'sensor' in names
                  else np.zeros(len(cloud), np.int64))
        if (sensor >= count).any():
            raise DataSourceError(f'{name}: sensor index {int(sensor.max())} but the rig has '
                                  f'{count} sensors')
        layers = np.array([s.layers for s in self.config.sensors], np.uint16)[sensor]
        if 'ring' in names:
            ring = np.minimum(cloud['ring'].astype(np.int64), layers - 1).astype(np.uint16)
        else:
            ring = np.zeros(len(cloud), np.uint16)
            for index, s in enumerate(self.config.sensors):
                mine = sensor == index
                local = Extrinsic.from_sensor(s).inverse_apply(xyz[mine])
                ring[mine] = rings_from_elevation(local, s.vertical_angles_deg)
        intensity = (np.nan_to_num(cloud['intensity'].astype(np.float32))
                     if 'intensity' in names else np.zeros(len(cloud), np.float32))
        raw = cloud[self.label_field].astype(np.int64)
        labels = np.where((raw >= 0) & (raw < len(self.config.class_names)), raw,
                          UNLABELLED).astype(np.uint8)
        points = Points(xyz, intensity, ring, sensor.astype(np.uint8), layers)
        points, labels = sort_by_sensor(points, labels)
        return LabelledFrame(points, labels, name)


class CachedFrames:
    """Frames saved by :func:`save_frames`, loaded into memory."""

    def __init__(self, path: str | os.PathLike) -> None:
        self.path = Path(path)
        self.frames = load_frames(self.path)

    def __len__(self) -> int:
        return len(self.frames)

    def __iter__(self) -> Iterator[LabelledFrame]:
        return iter(self.frames)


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


def open_source(spec: str, config: VolMapConfig, *, frames_per_seed: int = 10,
                density: str = '', ego_body: bool = True, workers: int = 1,
                label_topic: str = '/volmap/labels',
                label_field: str = 'label') -> Iterable[LabelledFrame]:
    """A frame source from its spec (see the module docstring for the forms)."""
    kind, _, rest = spec.partition(':')
    kinds = ('sim', 'bag', 'kitti', 'kitti-tracking', 'semantickitti', 'squeezeseg', 'labelled',
             'cache', 'toy')
    if kind not in kinds:
        raise DataSourceError(f'data source {spec!r}: unknown kind {kind!r}; expected one of '
                              f'{", ".join(kinds)}')
    if not rest:
        raise DataSourceError(f'data source {spec!r}: expected KIND:ARGS with KIND one of '
                              f'{", ".join(kinds)}')
    if kind == 'sim':
        seeds, _, frames = rest.partition(':')
        count = int(frames) if frames else frames_per_seed
        return SimulatedFrames(config, parse_ids(seeds), count, parse_density(density),
                               workers, ego_body)
    if kind == 'toy':
        seed, _, count = rest.partition(':')
        return toy_frames(config, int(count) if count else frames_per_seed, int(seed))
    if (kind in ('kitti', 'kitti-tracking', 'semantickitti', 'squeezeseg')
            and len(config.sensors) != 1):
        raise DataSourceError(f'data source {spec!r}: KITTI scans need a one-LiDAR rig such as '
                              f'--preset kitti; this rig has {list(config.sensor_names)}')
    if kind == 'kitti-tracking':
        from volmap_ros.kitti_tracking import open_tracking_source
        return open_tracking_source(config, rest)
    if kind in ('kitti', 'semantickitti'):
        path, ids = _path_and_ids(rest)
        if kind == 'kitti':
            return KittiFrames(config, path, ids)
        return SemanticKittiFrames(config, path, ids)
    paths = _expand(rest, spec)
    if kind == 'bag':
        return SimulatedBags(config, paths)
    if kind == 'squeezeseg':
        return SqueezeSegFrames(config, [p for p in paths if p.suffix == '.npy'])
    if kind == 'labelled':
        return LabelledCloudBag(config, paths, label_topic, label_field)
    if len(paths) != 1:
        raise DataSourceError(f'data source {spec!r}: one cache file expected')
    return CachedFrames(paths[0])


def _path_and_ids(rest: str) -> tuple[str, list[str] | None]:
    """``PATH[:IDS]`` -> path and zero-padded six-digit frame ids (None: all)."""
    path, sep, ids = rest.rpartition(':')
    if not sep or not ids or not all(c.isdigit() or c in ',-' for c in ids):
        return rest, None
    return path, [f'{i:06d}' for i in parse_ids(ids)]


def _expand(rest: str, spec: str) -> list[Path]:
    """Comma-separated paths; a folder of bags (folders with metadata.yaml or .mcap files)
    expands to its bags."""
    paths: list[Path] = []
    for part in rest.split(','):
        path = Path(part)
        if not path.exists():
            raise DataSourceError(f'data source {spec!r}: {path} does not exist')
        if path.is_dir() and not (path / 'metadata.yaml').exists():
            inner = sorted(p.parent for p in path.glob('*/metadata.yaml'))
            inner += sorted(p for p in path.glob('*.mcap'))
            inner += sorted(p for p in path.glob('*.npz'))
            inner += sorted(p for p in path.glob('*.npy'))
            paths.extend(inner or [path])
        else:
            paths.append(path)
    return paths


def load_sources(specs: Sequence[str], config: VolMapConfig, progress: bool = False,
                 **options) -> list[LabelledFrame]:
    """All frames of the given sources, in memory (a training set)."""
    frames: list[LabelledFrame] = []
    for spec in specs:
        source = open_source(spec, config, **options)
        total = len(source) if hasattr(source, '__len__') else None
        iterator: Iterable[LabelledFrame] = source
        if progress:
            from tqdm import tqdm
            iterator = tqdm(source, total=total, desc=f'loading {spec}', unit='frame',
                            dynamic_ncols=True)
        frames.extend(iterator)
    return frames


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


# --------------------------------------------------------------------------- cache files

_CACHE_FIELDS = ('xyz', 'intensity', 'ring', 'sensor', 'layers')


def save_frames(path: str | os.PathLike, frames: Sequence[LabelledFrame]) -> None:
    """Write frames to one ``.npz`` (concatenated arrays + offsets), atomically."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    offsets = np.cumsum([0] + [len(f) for f in frames]).astype(np.int64)
    arrays = {name: (np.concatenate([getattr(f.points, name) for f in frames]) if frames
                     else np.zeros(0)) for name in _CACHE_FIELDS}
    arrays['labels'] = (np.concatenate([f.labels for f in frames]) if frames
                        else np.zeros(0, np.uint8))
    arrays['offsets'] = offsets
    arrays['names'] = np.array([f.name for f in frames], dtype=np.str_)
    tmp = path.with_name(path.name + '.tmp.npz')
    np.savez(tmp, **arrays)
    os.replace(tmp, path)


def load_frames(path: str | os.PathLike) -> list[LabelledFrame]:
    """Frames written by :func:`save_frames`."""
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {name: data[name] for name in data.files}
    except FileNotFoundError:
        raise DataSourceError(f'frame cache not found: {path}') from None
    except (OSError, ValueError) as exc:
        raise DataSourceError(f'{path} is not a frame cache: {exc}') from None
    missing = [n for n in (*_CACHE_FIELDS, 'labels', 'offsets', 'names') if n not in arrays]
    if missing:
        raise DataSourceError(f'{path} is not a frame cache: no {missing[0]} array')
    offsets = arrays['offsets']
    frames = []
    for i, name in enumerate(arrays['names']):
        part = slice(int(offsets[i]), int(offsets[i + 1]))
        points = Points(*(arrays[f][part] for f in _CACHE_FIELDS))
        frames.append(LabelledFrame(points, arrays['labels'][part], str(name)))
    return frames


# --------------------------------------------------------------------------- augmentation

@dataclass(frozen=True)
class Augmentation:
    """Random changes to a frame's points before encoding; labels stay with their points.

    Attributes:
        rotate_deg: rotation about z drawn uniformly in +-rotate_deg.
        mirror_p: probability of mirroring y -> -y (the cocoon is left/right symmetric).
        intensity_scale: frame-wide intensity factor drawn in [1 - s, 1 + s].
        intensity_noise: std of the per-point multiplicative intensity noise.
        drop_sensor_p: probability of dropping sensors (1 to n - 1 of them, at least one kept;
            no effect on a single-sensor rig).
        intensity_log_scale: a further frame-wide factor exp(U(-a, a)) (0: none), for
            sensors whose intensity scale is unknown (real data after simulated training).
        scale: a frame-wide scale of the coordinates drawn in [1 - s, 1 + s] (0: none; about
            the sensor's foot point, so the ground stays where it is).
        point_dropout: each frame drops a share U(0, p) of its points at random (0: none).
        ring_dropout: each frame drops a share U(0, r) of each sensor's rings (0: none), as a
            sensor with fewer layers or a dead laser would.
    """

    rotate_deg: float = 10.0
    mirror_p: float = 0.5
    intensity_scale: float = 0.1
    intensity_noise: float = 0.05
    drop_sensor_p: float = 0.25
    intensity_log_scale: float = 0.0
    scale: float = 0.0
    point_dropout: float = 0.0
    ring_dropout: float = 0.0

    def __call__(self, frame: LabelledFrame, rng: np.random.Generator) -> LabelledFrame:
        points, labels = frame.points, frame.labels
        present = np.unique(points.sensor)
        if self.drop_sensor_p > 0 and present.size > 1 and rng.random() < self.drop_sensor_p:
            count = int(rng.integers(1, present.size))
            dropped = rng.choice(present, size=count, replace=False)
            keep = ~np.isin(points.sensor, dropped)
            points, labels = points.select(keep), labels[keep]
        if self.ring_dropout > 0 and len(points):
            share = rng.uniform(0, self.ring_dropout)
            dropped_ring = rng.random((256, int(points.layers.max()) + 1)) < share
            keep = ~dropped_ring[points.sensor, points.ring]
            points, labels = points.select(keep), labels[keep]
        if self.point_dropout > 0 and len(points):
            keep = rng.random(len(points)) >= rng.uniform(0, self.point_dropout)
            points, labels = points.select(keep), labels[keep]
        xyz = points.xyz.copy()
        if self.scale > 0:
            xyz *= np.float32(rng.uniform(1 - self.scale, 1 + self.scale))
        if self.rotate_deg > 0:
            angle = math.radians(rng.uniform(-self.rotate_deg, self.rotate_deg))
            cos, sin = math.cos(angle), math.sin(angle)
            x, y = xyz[:, 0].copy(), xyz[:, 1].copy()
            xyz[:, 0] = cos * x - sin * y
            xyz[:, 1] = sin * x + cos * y
        if rng.random() < self.mirror_p:
            xyz[:, 1] = -xyz[:, 1]
        intensity = points.intensity
        if self.intensity_scale > 0 or self.intensity_noise > 0 or self.intensity_log_scale > 0:
            scale = rng.uniform(1 - self.intensity_scale, 1 + self.intensity_scale)
            if self.intensity_log_scale > 0:
                scale *= math.exp(rng.uniform(-self.intensity_log_scale,
                                              self.intensity_log_scale))
            noise = rng.normal(1.0, self.intensity_noise, intensity.shape[0]) \
                if self.intensity_noise > 0 else 1.0
            intensity = np.maximum(intensity * (scale * noise), 0).astype(np.float32)
        augmented = Points(xyz, intensity, points.ring, points.sensor, points.layers)
        return LabelledFrame(augmented, labels, frame.name)


NO_AUGMENTATION = Augmentation(0.0, 0.0, 0.0, 0.0, 0.0)


# --------------------------------------------------------------------------- samples

def occupied_cell_labels(cell_index: np.ndarray, point_labels: np.ndarray, num_cells: int,
                         num_classes: int) -> np.ndarray:
    """:func:`volmap_ros.volume.cell_labels` (majority class, ties to the higher id), computed
    on the occupied cells only: the same (H * W,) uint8 result, several times faster."""
    keep = (cell_index >= 0) & (point_labels < num_classes)
    key = cell_index[keep] * num_classes + point_labels[keep].astype(np.int64)
    unique_keys, counts = np.unique(key, return_counts=True)
    cells, classes = np.divmod(unique_keys, num_classes)
    occupied, row = np.unique(cells, return_inverse=True)
    votes = np.zeros((occupied.size, num_classes), np.int64)
    votes[row, classes] = counts
    target = np.full(num_cells, UNLABELLED, np.uint8)
    target[occupied] = (num_classes - 1 - np.argmax(votes[:, ::-1], axis=1)).astype(np.uint8)
    return target


def encode_frame(encoder: VolumeEncoder, frame: LabelledFrame, num_classes: int) -> Sample:
    """A frame -> its volume (a new array), per-cell target and per-point ground truth."""
    volume = np.empty(encoder.grid.shape, np.float32)
    encoded = encoder.encode(frame.points, out=volume)
    target = occupied_cell_labels(encoded.cell_index, frame.labels, encoder.num_cells,
                                  num_classes)
    return Sample(volume, target.reshape(encoder.rows, encoder.cols).astype(np.int64),
                  frame.labels, encoded.cell_index)


def class_cell_counts(frames: Iterable[LabelledFrame], config: VolMapConfig) -> np.ndarray:
    """Labelled cells per class over a set of frames (for ENet weights); -> (K,) int64."""
    encoder = VolumeEncoder(config.grid)
    k = len(config.class_names)
    counts = np.zeros(k, np.int64)
    for frame in frames:
        cell = encoder.cell_index(frame.points.xyz)
        target = occupied_cell_labels(cell, frame.labels, encoder.num_cells, k)
        counts += np.bincount(target[target < k], minlength=k)[:k]
    return counts


class VolumeDataset(Dataset):
    """In-memory frames -> (volume (C, H, W), target (H, W)) tensors, augmented per epoch.

    The augmentation of item ``i`` in epoch ``e`` is drawn from ``seed``, ``e`` and ``i`` only, so
    a run is repeatable whatever the number of workers.
    """

    def __init__(self, frames: Sequence[LabelledFrame], config: VolMapConfig,
                 augmentation: Augmentation | None = None, seed: int = 0,
                 transform: Callable[[LabelledFrame], LabelledFrame] | None = None) -> None:
        self.frames = frames
        self.config = config
        self.augmentation = augmentation
        self.seed = seed
        self.epoch = 0
        self.transform = transform
        self.encoder = VolumeEncoder(config.grid)
        self.num_classes = len(config.class_names)

    def set_epoch(self, epoch: int) -> None:
        self.epoch = epoch

    def __len__(self) -> int:
        return len(self.frames)

    def __getitem__(self, index: int) -> tuple[torch.Tensor, torch.Tensor]:
        frame = self.frames[index]
        if self.transform is not None:
            frame = self.transform(frame)
        if self.augmentation is not None:
            rng = np.random.default_rng((self.seed, self.epoch, index))
            frame = self.augmentation(frame, rng)
        sample = encode_frame(self.encoder, frame, self.num_classes)
        return torch.from_numpy(sample.volume), torch.from_numpy(sample.target)
