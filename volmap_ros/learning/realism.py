"""Sim vs real (``volmap sim-vs-real``): real LiDAR scans held against simulated ones of a sensor.

For the preset's (single) sensor it reads real scans and simulated drives and prints, side by
side, what the VolMap volume is made of: points per ring and per volume channel, how well the
ring derived from the elevation angle (what the encoder does for a cloud without a ring field,
as KITTI's) matches the true ring, the lasers' measured elevations, the sensor height over the
ground, the intensity histogram per range bin, the share of ground returns, points per object
by range, and the volume's occupancy per channel. Everything is restricted to the preset's ROI.

Real sources (the true ring of a KITTI scan comes from its point order, see
:func:`volmap_ros.data.kitti.rings_from_scan_order`):

* ``kitti:DIR[:IDS]``: a KITTI object folder (velodyne, label_2, calib);
* ``semantickitti:SEQUENCE_DIR[:IDS]``: SemanticKITTI scans with per-point labels;
* ``tracking:DIR[:SEQ[:IDS]]``: a KITTI tracking ``training`` folder (velodyne/SEQ/*.bin,
  label_02/SEQ.txt, calib/SEQ.txt), sequence ``0000`` by default.

Simulated source: ``sim:SEEDS[:FRAMES]`` (the simulator of :mod:`volmap_ros.sim` on the preset's
rig, scanning the ROI's azimuths as the training data does).

Example::

    volmap sim-vs-real --preset kitti \\
        --real tracking:../shared/data/real/kitti_tracking/training::0-153:10 \\
        --sim sim:1-6:2 --no-ego-body --json /tmp/gap.json
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable, Iterator, Sequence

import numpy as np

from volmap_ros.config import SensorConfig, VolMapConfig
from volmap_ros.data.kitti import rings_from_scan_order
from volmap_ros.data.kitti_tracking import read_tracking_labels
from volmap_ros.data.semantickitti import read_semantickitti
from volmap_ros.errors import VolmapError
from volmap_ros.fusion import Extrinsic, rings_from_elevation, rings_from_elevation_and_offsets
from volmap_ros.volume import UNLABELLED, VolumeEncoder

RANGE_BINS = (0.0, 10.0, 20.0, 40.0, 80.0)
"""Range bins (m, horizontal distance from the sensor) of the per-range statistics."""

INTENSITY_BINS = np.linspace(0.0, 1.0, 11)
"""Intensity histogram bin edges (the presets' intensity_max is 1)."""

GROUND_HEIGHT = 0.25
"""A point lower than this over the fitted ground (m) counts as a ground return."""

OBJECT_CLASSES = ('car', 'van', 'truck', 'pedestrian', 'cyclist')


class RealismError(VolmapError, ValueError):
    """A source spec or file for ``sim-vs-real`` is malformed; the message names it."""


@dataclass
class Scan:
    """One sensor scan with ground truth, in the sensor frame.

    Attributes:
        xyz: (N, 3) float32 sensor-frame coordinates.
        intensity: (N,) float32.
        ring: (N,) int64 true layer (0 = lowest), -1 where unknown.
        has_ring_field: whether the cloud carries a ring field (else the encoder derives it).
        labels: (N,) uint8 class index into ``class_names``, UNLABELLED where unknown.
        instances: (N,) int64 object id (unique within the scan), -1 for none.
        name: where it came from.
    """

    xyz: np.ndarray
    intensity: np.ndarray
    ring: np.ndarray
    has_ring_field: bool
    labels: np.ndarray
    instances: np.ndarray
    name: str


# --------------------------------------------------------------------------- rings

def measured_elevations(scans: Sequence[Scan], layers: int, min_range: float = 20.0
                        ) -> np.ndarray:
    """Median elevation (deg) per true ring of the points beyond ``min_range`` m; (layers,),
    NaN for a ring with no such point."""
    ring = np.concatenate([s.ring for s in scans])
    xyz = np.concatenate([s.xyz for s in scans])
    reach = np.hypot(xyz[:, 0], xyz[:, 1])
    keep = (ring >= 0) & (reach >= min_range)
    elevation = np.degrees(np.arctan2(xyz[keep, 2], reach[keep]))
    ring = ring[keep]
    out = np.full(layers, np.nan)
    order = np.argsort(ring, kind='stable')
    ring, elevation = ring[order], elevation[order]
    bounds = np.searchsorted(ring, np.arange(layers + 1))
    for r in range(layers):   # 64 medians, not a loop over points
        if bounds[r + 1] > bounds[r]:
            out[r] = float(np.median(elevation[bounds[r]:bounds[r + 1]]))
    return out


# --------------------------------------------------------------------------- sources

def _split_spec(spec: str) -> tuple[str, str]:
    kind, sep, rest = spec.partition(':')
    if not sep or not rest:
        raise RealismError(f'source {spec!r}: expected KIND:ARGS')
    return kind, rest


def _integer(text: str, what: str, spec: str) -> int:
    """``int(text)``, or a RealismError naming the source and what the integer is."""
    try:
        return int(text)
    except ValueError:
        raise RealismError(f'source {spec!r}: {what} must be an integer, got {text!r}') from None


def _ids(text: str, spec: str) -> list[int]:
    from volmap_ros.data.frames import DataSourceError, parse_ids
    try:
        return parse_ids(text)
    except DataSourceError as exc:
        raise RealismError(f'source {spec!r}: {exc}') from None


def _path_ids(rest: str, spec: str) -> tuple[Path, list[str] | None]:
    """``PATH[:IDS]`` as the data sources read it (:func:`data.sources.path_and_ids`)."""
    from volmap_ros.data.frames import DataSourceError
    from volmap_ros.data.sources import path_and_ids
    try:
        path, ids = path_and_ids(rest)
    except DataSourceError as exc:
        raise RealismError(f'source {spec!r}: {exc}') from None
    return Path(path), ids


def _real_scan(cloud: np.ndarray, labels: np.ndarray, instances: np.ndarray, layers: int,
               name: str) -> Scan:
    xyz = np.stack([cloud['x'], cloud['y'], cloud['z']], axis=1).astype(np.float32)
    return Scan(xyz, cloud['intensity'].astype(np.float32),
                rings_from_scan_order(xyz, layers), False, labels.astype(np.uint8),
                instances.astype(np.int64), name)


def real_scans(spec: str, config: VolMapConfig) -> Iterator[Scan]:
    """The scans of a real source spec (see the module docstring)."""
    from volmap_ros.data import kitti
    kind, rest = _split_spec(spec)
    layers = config.sensors[0].layers
    names = config.class_names
    if kind == 'kitti':
        path, ids = _path_ids(rest, spec)
        dataset = kitti.KittiObjectDataset(path, names, ids)
        for index in range(len(dataset)):
            frame = dataset[index]
            yield _real_scan(frame.cloud, frame.labels, frame.instances, layers,
                             f'kitti:{frame.frame_id}')
    elif kind == 'semantickitti':
        path, ids = _path_ids(rest, spec)
        stems = ids or sorted(p.stem for p in (path / 'velodyne').glob('*.bin'))
        if not stems:
            raise RealismError(f'source {spec!r}: no scans in {path / "velodyne"}')
        for stem in stems:
            cloud, labels = read_semantickitti(path / 'velodyne' / f'{stem}.bin',
                                               path / 'labels' / f'{stem}.label', names)
            raw = np.fromfile(path / 'labels' / f'{stem}.label', dtype='<u4').astype(np.int64)
            is_object = (labels > 0) & (labels != UNLABELLED)
            instances = np.where(is_object, raw, -1)   # semantic id and instance id together
            yield _real_scan(cloud, labels, instances, layers, f'semantickitti:{stem}')
    elif kind == 'tracking':
        parts = rest.split(':')
        root = Path(parts[0])
        sequence = parts[1] if len(parts) > 1 and parts[1] else '0000'
        folder = root / 'velodyne' / sequence
        if not folder.is_dir():
            raise RealismError(f'source {spec!r}: no folder {folder}')
        frames = (_ids(parts[2], spec) if len(parts) > 2 and parts[2] else
                  sorted(_integer(p.stem, 'a scan name', spec) for p in folder.glob('*.bin')))
        stride = _integer(parts[3], 'the stride', spec) if len(parts) > 3 and parts[3] else 1
        if stride < 1:
            raise RealismError(f'source {spec!r}: stride must be >= 1, got {stride}')
        calib = kitti.read_calib(root / 'calib' / f'{sequence}.txt')
        tracks = read_tracking_labels(root / 'label_02' / f'{sequence}.txt')
        for number in frames[::stride]:
            cloud = kitti.read_velodyne(folder / f'{number:06d}.bin')
            objects, _track_ids = tracks.for_frame(number)
            labels, instances, _ = kitti.label_points(cloud, objects, calib, names)
            yield _real_scan(cloud, labels, instances, layers, f'tracking:{sequence}/{number}')
    else:
        raise RealismError(f'source {spec!r}: unknown real kind {kind!r}; expected kitti, '
                           'semantickitti or tracking')


def sim_scans(spec: str, config: VolMapConfig, scene=None) -> Iterator[Scan]:
    """The first sensor's scans of ``sim:SEEDS[:FRAMES]`` (2 frames per seed by default),
    simulated on the ROI-limited rig of :func:`volmap_ros.data.sim.simulation_rig`."""
    from volmap_ros.data.sim import simulation_rig
    from volmap_ros.sim import Simulator
    kind, rest = _split_spec(spec)
    if kind != 'sim':
        raise RealismError(f'source {spec!r}: a simulated source is sim:SEEDS[:FRAMES]')
    seeds, _, count = rest.partition(':')
    frames = _integer(count, 'FRAMES', spec) if count else 2
    rig = simulation_rig(config)
    for seed in _ids(seeds, spec):
        simulator = Simulator(rig, scene, seed=seed)
        for frame in simulator.frames(frames):
            scan = frame.clouds[0]
            points = scan.points
            xyz = np.stack([points['x'], points['y'], points['z']], axis=1).astype(np.float32)
            instances = np.where(scan.instances > 0, scan.instances.astype(np.int64), -1)
            yield Scan(xyz, points['intensity'].astype(np.float32),
                       points['ring'].astype(np.int64), True, scan.labels.astype(np.uint8),
                       instances, f'sim:{seed}/{frame.index}')


# --------------------------------------------------------------------------- statistics

def _range_bin(reach: np.ndarray) -> np.ndarray:
    return np.clip(np.digitize(reach, RANGE_BINS) - 1, 0, len(RANGE_BINS) - 2)


def _range_names() -> list[str]:
    return [f'{int(a)}-{int(b)} m' for a, b in zip(RANGE_BINS[:-1], RANGE_BINS[1:])]


def ground_height(xyz: np.ndarray) -> float:
    """Height of the sensor over the road (m) from one scan (N, 3), sensor frame: the mode of z
    (2 cm bins) of the points 4 to 20 m ahead within 3 m of the axis, minus sign; NaN if none."""
    box = ((xyz[:, 0] > 4) & (xyz[:, 0] < 20) & (np.abs(xyz[:, 1]) < 3)
           & (xyz[:, 2] < -1.0) & (xyz[:, 2] > -2.5))
    if np.count_nonzero(box) < 50:
        return float('nan')
    counts, edges = np.histogram(xyz[box, 2], bins=np.arange(-2.5, -1.0, 0.02))
    return float(-(edges[np.argmax(counts)] + 0.01))


class SideStats:
    """Accumulates the statistics of one side (real or simulated) over scans."""

    def __init__(self, config: VolMapConfig) -> None:
        self.config = config
        self.sensor: SensorConfig = config.sensors[0]
        self.extrinsic = Extrinsic.from_sensor(self.sensor)
        self.encoder = VolumeEncoder(config.grid)
        self.layers = self.sensor.layers
        self.channels = config.grid.channels
        self.scans: list[Scan] = []
        self.frames = 0
        k = len(RANGE_BINS) - 1
        self.points = 0
        self.ring_points = np.zeros(self.layers)
        self.channel_points = np.zeros(self.channels)
        self.true_channel_points = np.zeros(self.channels)
        self.ring_agree = np.zeros((2, k))     # [agreeing, all] per range bin (ring)
        self.channel_agree = np.zeros((2, k))
        self.offset_ring_agree = np.zeros((2, k))   # ring from the measured lasers + offsets
        self.offset_channel_agree = np.zeros((2, k))
        self.range_points = np.zeros(k)
        self.intensity_hist = np.zeros((k, INTENSITY_BINS.size - 1))
        self.intensity_sum = np.zeros(k)
        self.intensity_zero = np.zeros(k)
        self.ground_points = 0
        self.structure_points = np.zeros(k)      # background above the ground, per range bin
        self.structure_intensity = np.zeros(k)
        self.ground_intensity = np.zeros(k)
        self.ground_bin_points = np.zeros(k)
        self.heights: list[float] = []
        self.occupancy = np.zeros(self.channels)
        self.occupied_value = np.zeros(self.channels)
        self.occupied_cells = 0.0
        class_count = len(config.class_names)
        self.class_points = np.zeros(class_count)
        self.class_intensity = np.zeros(class_count)
        self.objects: dict[str, list[list[int]]] = {c: [[] for _ in range(k)]
                                                    for c in OBJECT_CLASSES}
        self.near_car_channels = np.zeros(self.channels)
        self.near_car_encoded_channels = np.zeros(self.channels)

    def add(self, scan: Scan) -> None:
        """Add one scan's statistics (the points in the ROI only)."""
        self.frames += 1
        base = self.extrinsic.apply(scan.xyz)
        cell = self.encoder.cell_index(base)
        roi = cell >= 0
        xyz = scan.xyz[roi]
        reach = np.hypot(xyz[:, 0], xyz[:, 1])
        bin_ = _range_bin(reach)
        k = len(RANGE_BINS) - 1
        true_ring = scan.ring[roi]
        encoded_ring = (true_ring if scan.has_ring_field
                        else rings_from_elevation(xyz, self.sensor.vertical_angles_deg)
                        .astype(np.int64))
        layers = np.full(xyz.shape[0], self.layers)
        channel = self.encoder.channel(np.maximum(encoded_ring, 0), layers)
        known = true_ring >= 0
        true_channel = self.encoder.channel(np.maximum(true_ring, 0), layers)
        self.points += xyz.shape[0]
        self.ring_points += np.bincount(true_ring[known], minlength=self.layers)[:self.layers]
        self.channel_points += np.bincount(channel, minlength=self.channels)
        self.true_channel_points += np.bincount(true_channel[known], minlength=self.channels)
        self.ring_agree[0] += np.bincount(bin_[known], (encoded_ring == true_ring)[known], k)
        self.ring_agree[1] += np.bincount(bin_[known], minlength=k)
        self.channel_agree[0] += np.bincount(bin_[known], (channel == true_channel)[known], k)
        self.channel_agree[1] += np.bincount(bin_[known], minlength=k)
        if known.any():
            from volmap_ros.sim.lidar import KITTI_VERTICAL_ANGLES_DEG, KITTI_VERTICAL_OFFSETS_M
            if len(KITTI_VERTICAL_ANGLES_DEG) == self.layers:
                fitted = rings_from_elevation_and_offsets(xyz, KITTI_VERTICAL_ANGLES_DEG,
                                                          KITTI_VERTICAL_OFFSETS_M)
                fitted_channel = self.encoder.channel(fitted, layers)
                self.offset_ring_agree[0] += np.bincount(bin_[known],
                                                         (fitted == true_ring)[known], k)
                self.offset_ring_agree[1] += np.bincount(bin_[known], minlength=k)
                self.offset_channel_agree[0] += np.bincount(
                    bin_[known], (fitted_channel == true_channel)[known], k)
                self.offset_channel_agree[1] += np.bincount(bin_[known], minlength=k)
        self.range_points += np.bincount(bin_, minlength=k)
        intensity = scan.intensity[roi]
        ibin = np.clip(np.digitize(intensity, INTENSITY_BINS) - 1, 0, INTENSITY_BINS.size - 2)
        np.add.at(self.intensity_hist, (bin_, ibin), 1)
        self.intensity_sum += np.bincount(bin_, intensity, k)
        self.intensity_zero += np.bincount(bin_, intensity <= 0.005, k)
        height = ground_height(scan.xyz)
        self.heights.append(height)
        reference = height if np.isfinite(height) else self.sensor.translation[2]
        low = xyz[:, 2] + reference < GROUND_HEIGHT
        self.ground_points += int(np.count_nonzero(low))
        structure = ~low & (scan.labels[roi] == 0)
        self.structure_points += np.bincount(bin_[structure], minlength=k)
        self.structure_intensity += np.bincount(bin_[structure], intensity[structure], k)
        self.ground_bin_points += np.bincount(bin_[low], minlength=k)
        self.ground_intensity += np.bincount(bin_[low], intensity[low], k)
        # Volume occupancy per channel.
        encoded_cells = cell[roi]
        flat = channel * self.encoder.num_cells + encoded_cells
        value = np.zeros(self.channels * self.encoder.num_cells, np.float32)
        np.maximum.at(value, flat, self.encoder.normalised_intensity(intensity))
        value = value.reshape(self.channels, -1)
        occupied = value > 0
        self.occupancy += occupied.mean(axis=1)
        self.occupied_value += np.where(occupied.any(axis=1),
                                        value.sum(axis=1) / np.maximum(occupied.sum(axis=1), 1),
                                        0.0)
        self.occupied_cells += float(np.unique(encoded_cells).size)
        labels = scan.labels[roi]
        valid = labels < len(self.config.class_names)
        self.class_points += np.bincount(labels[valid], minlength=len(self.class_points))
        self.class_intensity += np.bincount(labels[valid], intensity[valid],
                                            len(self.class_points))
        # Points per object by the range of its points' centre.
        instances = scan.instances[roi]
        has = (instances >= 0) & valid & (labels > 0)
        if has.any():
            keys, inverse, counts = np.unique(instances[has], return_inverse=True,
                                              return_counts=True)
            cx = np.bincount(inverse, xyz[has, 0]) / counts
            cy = np.bincount(inverse, xyz[has, 1]) / counts
            cls = np.zeros(keys.size, np.int64)
            cls[inverse] = labels[has]
            obin = _range_bin(np.hypot(cx, cy))
            for j in range(keys.size):   # one entry per object, a few dozen per scan
                name = self.config.class_names[cls[j]]
                if name in self.objects:
                    self.objects[name][obin[j]].append(int(counts[j]))
        car = self.config.class_names.index('car') if 'car' in self.config.class_names else -1
        near_car = (labels == car) & (reach < 10) & known
        self.near_car_channels += np.bincount(true_channel[near_car], minlength=self.channels)
        self.near_car_encoded_channels += np.bincount(channel[near_car],
                                                      minlength=self.channels)
        self.scans.append(Scan(xyz, intensity, true_ring, scan.has_ring_field, labels,
                               instances, scan.name))

    def summary(self) -> dict[str, Any]:
        """The accumulated statistics as a JSON-able dict (per-frame means where counts)."""
        f = max(self.frames, 1)
        names = _range_names()
        agree = np.divide(self.ring_agree[0], self.ring_agree[1],
                          out=np.full(len(names), np.nan), where=self.ring_agree[1] > 0)
        agree_c = np.divide(self.channel_agree[0], self.channel_agree[1],
                            out=np.full(len(names), np.nan), where=self.channel_agree[1] > 0)
        agree_o = np.divide(self.offset_ring_agree[0], self.offset_ring_agree[1],
                            out=np.full(len(names), np.nan),
                            where=self.offset_ring_agree[1] > 0)
        agree_oc = np.divide(self.offset_channel_agree[0], self.offset_channel_agree[1],
                             out=np.full(len(names), np.nan),
                             where=self.offset_channel_agree[1] > 0)
        hist = self.intensity_hist / np.maximum(self.intensity_hist.sum(axis=1, keepdims=True),
                                                1)
        elevations = measured_elevations(self.scans, self.layers) if self.scans else None
        objects = {}
        for name, per_bin in self.objects.items():
            objects[name] = {rng: {'objects_per_frame': len(v) / f,
                                   'mean_points': float(np.mean(v)) if v else None,
                                   'median_points': float(np.median(v)) if v else None}
                             for rng, v in zip(names, per_bin)}
        class_names = self.config.class_names
        heights = np.array(self.heights)
        near = self.near_car_channels.sum()
        near_enc = self.near_car_encoded_channels.sum()
        return {
            'frames': self.frames,
            'points_per_frame': self.points / f,
            'points_per_ring': (self.ring_points / f).tolist(),
            'points_per_channel_encoded': (self.channel_points / f).tolist(),
            'points_per_channel_true_ring': (self.true_channel_points / f).tolist(),
            'ring_from_elevation_correct': dict(zip(names, agree.tolist())),
            'channel_from_elevation_correct': dict(zip(names, agree_c.tolist())),
            'ring_from_measured_lasers_correct': dict(zip(names, agree_o.tolist())),
            'channel_from_measured_lasers_correct': dict(zip(names, agree_oc.tolist())),
            'points_per_range_bin': dict(zip(names, (self.range_points / f).tolist())),
            'intensity_mean_by_range': dict(zip(names, (self.intensity_sum / np.maximum(
                self.range_points, 1)).tolist())),
            'intensity_zero_share_by_range': dict(zip(names, (self.intensity_zero / np.maximum(
                self.range_points, 1)).tolist())),
            'intensity_histogram_by_range': {n: h.tolist() for n, h in zip(names, hist)},
            'intensity_mean_by_class': {c: (float(self.class_intensity[i] / self.class_points[i])
                                            if self.class_points[i] else None)
                                        for i, c in enumerate(class_names)},
            'points_per_class': {c: float(self.class_points[i] / f)
                                 for i, c in enumerate(class_names)},
            'ground_share': self.ground_points / max(self.points, 1),
            'ground_intensity_by_range': dict(zip(names, (self.ground_intensity / np.maximum(
                self.ground_bin_points, 1)).tolist())),
            'structure_points_by_range': dict(zip(names, (self.structure_points / f).tolist())),
            'structure_intensity_by_range': dict(zip(names, (
                self.structure_intensity / np.maximum(self.structure_points, 1)).tolist())),
            'sensor_height_m': (float(np.nanmedian(heights))
                                if np.isfinite(heights).any() else None),
            'elevation_by_ring_deg': (None if elevations is None else
                                      [None if np.isnan(e) else float(e) for e in elevations]),
            'occupancy_per_channel': (self.occupancy / f).tolist(),
            'occupied_value_per_channel': (self.occupied_value / f).tolist(),
            'occupied_cells_per_frame': self.occupied_cells / f,
            'points_per_object': objects,
            'near_car_true_channel_share': (self.near_car_channels / max(near, 1)).tolist(),
            'near_car_encoded_channel_share': (self.near_car_encoded_channels
                                               / max(near_enc, 1)).tolist(),
            'near_car_points_per_frame': float(near / f),
        }


def collect(scans: Iterable[Scan], config: VolMapConfig) -> dict[str, Any]:
    """Statistics of scans (see :class:`SideStats`) as a dict."""
    stats = SideStats(config)
    for scan in scans:
        stats.add(scan)
    if stats.frames == 0:
        raise RealismError('source gave no scans')
    return stats.summary()


# --------------------------------------------------------------------------- report

def _fmt(value: Any, digits: int = 1) -> str:
    if value is None or (isinstance(value, float) and not np.isfinite(value)):
        return '-'
    if isinstance(value, float):
        return f'{value:.{digits}f}'
    return str(value)


def format_report(real: dict[str, Any], sim: dict[str, Any], nominal: Sequence[float]) -> str:
    """The side-by-side text table of two :func:`collect` results."""
    lines: list[str] = []

    def row(label: str, a: Any, b: Any, digits: int = 1) -> None:
        lines.append(f'  {label:<34} {_fmt(a, digits):>10} {_fmt(b, digits):>10}')

    lines.append(f'{"":36} {"real":>10} {"sim":>10}')
    row('frames', real['frames'], sim['frames'])
    row('points per frame in the ROI', real['points_per_frame'], sim['points_per_frame'], 0)
    row('occupied cells per frame', real['occupied_cells_per_frame'],
        sim['occupied_cells_per_frame'], 0)
    row('ground share (< 0.25 m over road)', real['ground_share'], sim['ground_share'], 3)
    row('sensor height over road (m)', real['sensor_height_m'], sim['sensor_height_m'], 3)

    def rows_by_range(title: str, fields: Sequence[tuple[str, str, int]]) -> None:
        """A row per range bin and (label, statistic, digits) field."""
        lines.append(title)
        for name in real['points_per_range_bin']:
            for label, key, digits in fields:
                row(f'{name} {label}', real[key][name], sim[key][name], digits)

    rows_by_range('points per range bin / intensity mean / zero-intensity share',
                  [('points', 'points_per_range_bin', 0),
                   ('intensity mean', 'intensity_mean_by_range', 3),
                   ('intensity <= 0.005', 'intensity_zero_share_by_range', 3)])
    rows_by_range('ground (< 0.25 m) intensity; background above it: points, intensity',
                  [('ground intensity', 'ground_intensity_by_range', 3),
                   ('structure points', 'structure_points_by_range', 0),
                   ('structure intensity', 'structure_intensity_by_range', 3)])
    lines.append('intensity histogram by range (share per 0.1 bin, real | sim)')
    for name in real['intensity_histogram_by_range']:
        a = ' '.join(f'{v * 100:3.0f}' for v in real['intensity_histogram_by_range'][name])
        b = ' '.join(f'{v * 100:3.0f}' for v in sim['intensity_histogram_by_range'][name])
        lines.append(f'  {name:<9} {a} | {b}')
    lines.append('mean intensity by class')
    for name, value in real['intensity_mean_by_class'].items():
        row(name, value, sim['intensity_mean_by_class'].get(name), 3)
    lines.append('points per frame by class')
    for name, value in real['points_per_class'].items():
        row(name, value, sim['points_per_class'].get(name), 0)
    lines.append('ring from elevation = true ring (share, by range)')
    for name, value in real['ring_from_elevation_correct'].items():
        row(f'{name} ring', value, sim['ring_from_elevation_correct'].get(name), 3)
        row(f'{name} channel', real['channel_from_elevation_correct'][name],
            sim['channel_from_elevation_correct'].get(name), 3)
    lines.append('ring from the measured lasers and offsets (sim.lidar.KITTI_*) = true ring')
    for name, value in real['ring_from_measured_lasers_correct'].items():
        row(f'{name} ring', value, sim['ring_from_measured_lasers_correct'].get(name), 3)
        row(f'{name} channel', real['channel_from_measured_lasers_correct'][name],
            sim['channel_from_measured_lasers_correct'].get(name), 3)
    lines.append('per volume channel: points (as encoded) / points (true ring) / occupancy % '
                 '/ mean value')
    for c in range(len(real['points_per_channel_encoded'])):
        lines.append(
            f'  ch {c}: {real["points_per_channel_encoded"][c]:7.0f} '
            f'{sim["points_per_channel_encoded"][c]:7.0f} | '
            f'{real["points_per_channel_true_ring"][c]:7.0f} '
            f'{sim["points_per_channel_true_ring"][c]:7.0f} | '
            f'{real["occupancy_per_channel"][c] * 100:5.2f} '
            f'{sim["occupancy_per_channel"][c] * 100:5.2f} | '
            f'{real["occupied_value_per_channel"][c]:5.3f} '
            f'{sim["occupied_value_per_channel"][c]:5.3f}')
    lines.append('cars closer than 10 m: points per frame; share per channel true | encoded '
                 '(real) and sim')
    row('near car points per frame', real['near_car_points_per_frame'],
        sim['near_car_points_per_frame'], 0)
    for c in range(len(real['near_car_true_channel_share'])):
        lines.append(f'  ch {c}: real {real["near_car_true_channel_share"][c] * 100:5.1f} | '
                     f'{real["near_car_encoded_channel_share"][c] * 100:5.1f}   sim '
                     f'{sim["near_car_true_channel_share"][c] * 100:5.1f}')
    lines.append('points per object (mean; objects per frame in brackets)')
    for name, bins in real['points_per_object'].items():
        for rng, value in bins.items():
            other = sim['points_per_object'][name][rng]
            if value['objects_per_frame'] == 0 and other['objects_per_frame'] == 0:
                continue
            a = f'{_fmt(value["mean_points"], 0)} ({value["objects_per_frame"]:.2f})'
            b = f'{_fmt(other["mean_points"], 0)} ({other["objects_per_frame"]:.2f})'
            lines.append(f'  {name + " " + rng:<28} {a:>16} {b:>16}')
    lines.append('points per ring (real | sim), ring 0 = lowest; measured elevation (deg, '
                 'points beyond 20 m) real | sim | nominal')
    real_el = real['elevation_by_ring_deg'] or []
    sim_el = sim['elevation_by_ring_deg'] or []
    for r in range(len(real['points_per_ring'])):
        lines.append(f'  ring {r:2d}: {real["points_per_ring"][r]:6.0f} '
                     f'{sim["points_per_ring"][r]:6.0f} | '
                     f'{_fmt(real_el[r] if r < len(real_el) else None, 2):>7} '
                     f'{_fmt(sim_el[r] if r < len(sim_el) else None, 2):>7} '
                     f'{nominal[r]:7.2f}')
    return '\n'.join(lines)
