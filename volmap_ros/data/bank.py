"""The object bank: every labelled instance of some real (or simulated) sources, cut out once.

Each instance is the points of one object as one sensor saw it: its points (xyz relative to that
sensor, in axes parallel to the vehicle's, so z is vertical; intensity; ring), the sensor index,
its 3D box (centre in the same frame, length, width, height, yaw about z), the class, the source
frame and spec, the horizontal range and azimuth of the box centre from the sensor, and the
point count. Paste augmentation (:mod:`volmap_ros.data.paste`) draws from it.

Sources (the ``--data`` specs of ``volmap train``, :mod:`volmap_ros.data.sources`):

* ``kitti-tracking:`` every track at every sweep it is seen in, ``kitti:`` each box (the boxes the
  loaders parse; every point of the scan inside a box, in the camera's view or not, the first
  box winning where two overlap, as :func:`~volmap_ros.data.kitti.label_points` does);
* ``semantickitti:`` instances by the instance id in the upper 16 bits of the label, boxed by
  their points (PCA-oriented in the bird's-eye view, the z extent);
* ``sim:`` simulated instances, with the simulator's boxes.

Background and unlabelled are never banked, nor types outside the rig's classes. One bank is one
``.npz`` (numpy only, ``allow_pickle=False``): concatenated points with per-instance offsets, and
the specs it was built from in its metadata (the bank of the training frames holds no frame that
chooses when only training specs are given).
"""

from __future__ import annotations

from dataclasses import dataclass
import json
import logging
import os
from pathlib import Path
from typing import Iterable, Iterator, Sequence

import numpy as np

from volmap_ros.atomic import replacing
from volmap_ros.config import VolMapConfig
from volmap_ros.data.cache import read_archive
from volmap_ros.data.frames import DataSourceError, frame_from_clouds
from volmap_ros.fusion import Points
from volmap_ros.volume import UNLABELLED

LOG = logging.getLogger(__name__)

BANK_VERSION = 1
"""Layout version of the bank file."""

BANK_KINDS = ('kitti', 'kitti-rings', 'kitti-tracking', 'semantickitti', 'semantickitti-rings',
              'sim')
"""Source kinds that know their instances (the others have per-point classes only)."""

_INSTANCE_ARRAYS = ('offsets', 'sensor', 'class_index', 'box', 'range_m', 'azimuth', 'count',
                    'frame', 'key', 'spec_index')
_POINT_ARRAYS = ('xyz', 'intensity', 'ring')


class BankError(DataSourceError):
    """A bank file is missing or malformed, or a source cannot be banked; names it."""


@dataclass
class Cut:
    """Instances cut from one frame, before they join a bank (I of them, P points in all).

    Attributes:
        xyz: (P, 3) float32 points relative to their sensor (vehicle axes).
        intensity: (P,) float32.
        ring: (P,) uint16.
        counts: (I,) int64 points per instance, in order.
        sensor: (I,) uint8 sensor index.
        class_index: (I,) uint8 class (index into the rig's class_names).
        box: (I, 7) float32 centre xyz (sensor-relative), length, width, height, yaw (rad).
        key: (I,) the object's identity across frames (a track), e.g. ``0000#3``.
    """

    xyz: np.ndarray
    intensity: np.ndarray
    ring: np.ndarray
    counts: np.ndarray
    sensor: np.ndarray
    class_index: np.ndarray
    box: np.ndarray
    key: list[str]


def sensor_origins(config: VolMapConfig) -> np.ndarray:
    """(S, 3) float32 position of each sensor of the rig in the vehicle frame."""
    return np.array([s.translation for s in config.sensors], np.float32).reshape(-1, 3)


def box_from_corners(corners: np.ndarray) -> np.ndarray:
    """Box corners (M, 8, 3) in KITTI's order (bottom face then top, see
    :func:`~volmap_ros.data.kitti.box_corners_rect`) -> (M, 7) centre xyz, length, width,
    height, yaw about z, in the corners' frame (z up)."""
    centre = corners.mean(axis=1)
    heading = corners[:, 0] - corners[:, 3]  # along the length
    side = corners[:, 0] - corners[:, 1]  # along the width
    length = np.hypot(heading[:, 0], heading[:, 1])
    width = np.hypot(side[:, 0], side[:, 1])
    height = corners[:, 4, 2] - corners[:, 0, 2]
    yaw = np.arctan2(heading[:, 1], heading[:, 0])
    return np.column_stack([centre, length, width, np.abs(height), yaw])


def box_from_points(xyz: np.ndarray) -> np.ndarray:
    """An instance's points (n, 3) -> (7,) its box: oriented by the principal axis of the
    points in the bird's-eye view (length along it), the z extent."""
    xy = xyz[:, :2].astype(np.float64)
    mean = xy.mean(axis=0)
    if len(xy) >= 2:
        _, vectors = np.linalg.eigh(np.cov((xy - mean).T))
        axis = vectors[:, -1]
    else:
        axis = np.array([1.0, 0.0])
    yaw = float(np.arctan2(axis[1], axis[0]))
    cos, sin = np.cos(yaw), np.sin(yaw)
    u = (xy - mean) @ np.array([cos, sin])
    v = (xy - mean) @ np.array([-sin, cos])
    du, dv = (u.max() + u.min()) / 2, (v.max() + v.min()) / 2
    centre = mean + du * np.array([cos, sin]) + dv * np.array([-sin, cos])
    z = xyz[:, 2]
    return np.array([centre[0], centre[1], (z.max() + z.min()) / 2, u.max() - u.min(),
                     v.max() - v.min(), z.max() - z.min(), yaw], np.float64)


def cut_instances(points: Points, labels: np.ndarray, instance: np.ndarray,
                  config: VolMapConfig, min_points: int, boxes: np.ndarray | None = None,
                  classes: np.ndarray | None = None, keys: Sequence[str] | None = None) -> Cut:
    """The instances of one frame with at least ``min_points`` points each.

    Args:
        points: (N) vehicle-frame points of the frame.
        labels: (N,) uint8 class per point (the class of an instance without ``classes``: the
            most frequent one among its points).
        instance: (N,) int64 instance of each point, -1 for none; 0..M-1 index ``boxes``.
        config: the rig (sensor positions, class names).
        min_points: instances with fewer points (per sensor) are left out.
        boxes: (M, 7) vehicle-frame boxes (centre, l, w, h, yaw); None: boxed by the points.
        classes: (M,) class index per instance (< 1 or >= K: not banked); None: from labels.
        keys: (M,) identity of each instance across frames; None: its index.

    An object seen by several sensors gives one instance per sensor (each with its own rings).
    """
    origin = sensor_origins(config)
    k = len(config.class_names)
    held = np.flatnonzero(instance >= 0)
    group = instance[held].astype(np.int64) * 256 + points.sensor[held]
    order = held[np.argsort(group, kind='stable')]
    groups, starts, counts = np.unique(group[np.argsort(group, kind='stable')],
                                       return_index=True, return_counts=True)
    parts: list[np.ndarray] = []
    kept_counts, sensors, class_of, box_rows, key_of = [], [], [], [], []
    for g, start, count in zip(groups, starts, counts):
        if count < min_points:
            continue
        m, sensor = int(g // 256), int(g % 256)
        members = order[start:start + count]
        if classes is not None:
            cls = int(classes[m])
        else:
            cls = int(np.bincount(labels[members], minlength=256).argmax())
        if not 0 < cls < k:
            continue
        box = (np.asarray(boxes[m], np.float64) if boxes is not None
               else box_from_points(points.xyz[members].astype(np.float64)))
        box = box.copy()
        box[:3] -= origin[sensor]
        parts.append(members)
        kept_counts.append(count)
        sensors.append(sensor)
        class_of.append(cls)
        box_rows.append(box)
        key_of.append(str(keys[m]) if keys is not None else str(m))
    members = np.concatenate(parts) if parts else np.zeros(0, np.int64)
    xyz = points.xyz[members] - origin[points.sensor[members]]
    return Cut(xyz.astype(np.float32), points.intensity[members].astype(np.float32),
               points.ring[members].astype(np.uint16), np.array(kept_counts, np.int64),
               np.array(sensors, np.uint8), np.array(class_of, np.uint8),
               np.array(box_rows, np.float32).reshape(-1, 7), key_of)


@dataclass
class ObjectBank:
    """Banked instances (I of them, P points); see the module docstring for the fields.

    Attributes:
        xyz: (P, 3) float32 sensor-relative points; intensity (P,) float32; ring (P,) uint16.
        offsets: (I + 1,) int64: instance i's points are ``offsets[i]:offsets[i + 1]``.
        sensor: (I,) uint8; class_index (I,) uint8 into ``class_names``.
        box: (I, 7) float32 centre xyz (sensor-relative), length, width, height, yaw.
        range_m: (I,) float32 horizontal range of the box centre from the sensor (m).
        azimuth: (I,) float32 azimuth of the box centre from the sensor (rad).
        count: (I,) int64 points.
        frame: (I,) str source frame name; key (I,) str the object's identity (a track);
        spec_index: (I,) int16 index of the spec in ``metadata['specs']``.
        class_names: (K,) the rig's classes.
        metadata: specs, preset, min_points, version.
    """

    xyz: np.ndarray
    intensity: np.ndarray
    ring: np.ndarray
    offsets: np.ndarray
    sensor: np.ndarray
    class_index: np.ndarray
    box: np.ndarray
    range_m: np.ndarray
    azimuth: np.ndarray
    count: np.ndarray
    frame: np.ndarray
    key: np.ndarray
    spec_index: np.ndarray
    class_names: tuple[str, ...]
    metadata: dict

    def __len__(self) -> int:
        return int(self.sensor.shape[0])

    def points(self, i: int) -> slice:
        """The slice of instance ``i``'s points in ``xyz``, ``intensity`` and ``ring``."""
        return slice(int(self.offsets[i]), int(self.offsets[i + 1]))

    @classmethod
    def from_cuts(cls, cuts: Iterable[tuple[Cut, str, int]], class_names: Sequence[str],
                  metadata: dict) -> 'ObjectBank':
        """Cuts with their frame name and spec index -> one bank."""
        cuts = list(cuts)

        def joined(name: str, dtype, shape=(0,)) -> np.ndarray:
            arrays = [getattr(c, name) for c, _, _ in cuts]
            return np.concatenate(arrays).astype(dtype) if arrays else np.zeros(shape, dtype)

        counts = joined('counts', np.int64)
        box = joined('box', np.float32, (0, 7))
        frames = [name for c, name, _ in cuts for _ in range(len(c.counts))]
        specs = [index for c, _, index in cuts for _ in range(len(c.counts))]
        return cls(joined('xyz', np.float32, (0, 3)), joined('intensity', np.float32),
                   joined('ring', np.uint16), np.concatenate([[0], np.cumsum(counts)]).astype(
                       np.int64), joined('sensor', np.uint8), joined('class_index', np.uint8),
                   box, np.hypot(box[:, 0], box[:, 1]).astype(np.float32),
                   np.arctan2(box[:, 1], box[:, 0]).astype(np.float32), counts,
                   np.array(frames, dtype=np.str_), np.array(
                       [k for c, _, _ in cuts for k in c.key], dtype=np.str_),
                   np.array(specs, np.int16), tuple(class_names), dict(metadata))

    def save(self, path: str | os.PathLike) -> None:
        """Write the bank to one ``.npz`` atomically (a temporary file renamed over ``path``)."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        arrays = {name: getattr(self, name) for name in (*_POINT_ARRAYS, *_INSTANCE_ARRAYS)}
        arrays['class_names'] = np.array(self.class_names, dtype=np.str_)
        arrays['metadata'] = np.array(json.dumps({**self.metadata, 'version': BANK_VERSION}))
        with replacing(path, path.with_name(path.name + '.tmp.npz')) as tmp:
            np.savez(tmp, **arrays)

    @classmethod
    def load(cls, path: str | os.PathLike) -> 'ObjectBank':
        """A bank written by :meth:`save`; BankError names a missing or malformed file."""
        path = Path(path)
        arrays = read_archive(path, 'object bank',
                              (*_POINT_ARRAYS, *_INSTANCE_ARRAYS, 'class_names', 'metadata'),
                              BankError)
        metadata = json.loads(str(arrays.pop('metadata')))
        names = tuple(str(n) for n in arrays.pop('class_names'))
        bank = cls(**arrays, class_names=names, metadata=metadata)
        if bank.offsets.shape != (len(bank) + 1,) or int(bank.offsets[-1]) != len(bank.xyz):
            raise BankError(f'{path} is not an object bank: offsets do not match the points')
        return bank


# --------------------------------------------------------------------------- sources

def _finite(cloud: np.ndarray) -> np.ndarray:
    """(n,) bool: the points of a structured cloud that frame_from_clouds keeps."""
    return np.isfinite(cloud['x']) & np.isfinite(cloud['y']) & np.isfinite(cloud['z'])


def _kitti_cut(config: VolMapConfig, frame, calib, track_ids: np.ndarray | None,
               name: str, min_points: int, scan_order_rings: bool) -> Cut:
    """One KITTI object or tracking frame (:class:`~volmap_ros.data.kitti.KittiFrame`) -> its
    instances: the loader's boxes, every scan point inside one (the first box where two
    overlap)."""
    from volmap_ros.data.kitti import (_class_index, points_in_boxes, with_scan_order_rings)
    from volmap_ros.fusion import Extrinsic
    keep = _finite(frame.cloud)
    cloud, labels = frame.cloud[keep], frame.labels[keep]
    if scan_order_rings:
        cloud = with_scan_order_rings(cloud, config.sensors[0].layers)
    sensor = config.sensors[0].name
    labelled = frame_from_clouds(config, {sensor: cloud}, {sensor: labels}, name)
    xyz = np.stack([cloud['x'], cloud['y'], cloud['z']], axis=1).astype(np.float64)
    inside = points_in_boxes(calib.velo_to_rect(xyz), frame.objects)  # (N, M)
    instance = np.where(inside.any(axis=1), np.argmax(inside, axis=1), -1)
    classes = np.array([_class_index(t, config.class_names) for t in frame.objects.types],
                       np.int64)
    boxes = box_from_corners(np.nan_to_num(frame.boxes_velo))
    # Velodyne -> vehicle frame: the sensor's extrinsic (rotation of the centre and the yaw).
    extrinsic = Extrinsic.from_sensor(config.sensors[0])
    boxes[:, :3] = extrinsic.apply(boxes[:, :3].astype(np.float32))
    rotation = extrinsic.as_matrix()[:3, :3]
    boxes[:, 6] += np.arctan2(rotation[1, 0], rotation[0, 0])
    keys = ([f'{frame.frame_id.split("/")[0]}#{t}' for t in track_ids] if track_ids is not None
            else [f'{frame.frame_id}#{m}' for m in range(len(classes))])
    return cut_instances(labelled.points, labelled.labels, instance, config, min_points,
                         boxes, classes, keys)


def _kitti_frames(config: VolMapConfig, kind: str, rest: str
                  ) -> Iterator[tuple[object, object, np.ndarray | None, str]]:
    """(KittiFrame, its calibration, track ids or None, frame name) of a kitti or
    kitti-tracking spec, each frame read once."""
    from volmap_ros.data.kitti import KittiObjectDataset, read_calib
    if kind == 'kitti-tracking':
        from volmap_ros.data.kitti_tracking import open_tracking_source
        for sequence in open_tracking_source(config, rest).sequences:
            for index in range(len(sequence)):
                frame = sequence[index]
                number = int(frame.frame_id.split('/')[-1])
                yield (frame, sequence.calib, sequence.labels.for_frame(number)[1],
                       f'kitti-tracking:{frame.frame_id}')
        return
    from volmap_ros.data.sources import path_and_ids
    root, frame_ids = path_and_ids(rest)
    dataset = KittiObjectDataset(root, config.class_names, frame_ids)
    for index in range(len(dataset)):
        frame = dataset[index]
        calib = read_calib(dataset.root / 'calib' / f'{frame.frame_id}.txt')
        yield frame, calib, None, f'kitti:{frame.frame_id}'


def _semantickitti_cuts(config: VolMapConfig, rest: str, min_points: int,
                        scan_order_rings: bool) -> Iterator[tuple[Cut, str]]:
    """The instances of a SemanticKITTI sequence: (class, instance id) groups of points."""
    from volmap_ros.data.kitti import with_scan_order_rings
    from volmap_ros.data.semantickitti import read_semantickitti, SemanticKittiFrames
    from volmap_ros.data.sources import path_and_ids
    source = SemanticKittiFrames(config, *path_and_ids(rest))
    sensor = config.sensors[0].name
    for stem in source.frame_ids:
        label_path = source.root / 'labels' / f'{stem}.label'
        cloud, labels = read_semantickitti(source.root / 'velodyne' / f'{stem}.bin', label_path,
                                           config.class_names)
        instance_id = (np.fromfile(label_path, dtype='<u4') >> 16).astype(np.int64)
        keep = _finite(cloud)
        cloud, labels, instance_id = cloud[keep], labels[keep], instance_id[keep]
        if scan_order_rings:
            cloud = with_scan_order_rings(cloud, config.sensors[0].layers)
        frame = frame_from_clouds(config, {sensor: cloud}, {sensor: labels},
                                  f'semantickitti:{stem}')
        # An instance is a (class, instance id) pair; id 0 and non-object classes are none.
        pair = np.where((instance_id > 0) & (labels > 0) & (labels != UNLABELLED),
                        labels.astype(np.int64) * (1 << 16) + instance_id, -1)
        ids, instance = np.unique(pair, return_inverse=True)
        instance = np.where(pair >= 0, instance - int(ids[0] < 0), -1)
        valid = ids[ids >= 0]
        yield (cut_instances(frame.points, frame.labels, instance, config, min_points,
                             classes=valid // (1 << 16),
                             keys=[f'{stem}#{i % (1 << 16)}' for i in valid]),
               frame.name)


def _sim_cuts(config: VolMapConfig, rest: str, min_points: int, options
              ) -> Iterator[tuple[Cut, str]]:
    """The instances of simulated drives (``SEEDS[:FRAMES[:PROFILE]]``), boxed by the
    simulator."""
    from volmap_ros.data.frames import frame_from_scans, parse_ids
    from volmap_ros.data.sim import parse_density, simulator_for
    seeds_text, _, frames_text = rest.partition(':')
    frames_text, _, profile = frames_text.partition(':')
    try:
        frames = int(frames_text) if frames_text else options.frames_per_seed
    except ValueError:
        raise BankError(f'data source sim:{rest}: {frames_text!r} is not an integer') from None
    for seed in parse_ids(seeds_text):
        simulator = simulator_for(config, seed, parse_density(options.density),
                                  options.ego_body, profile)
        for number, sim_frame in enumerate(simulator.frames(frames)):
            name = f'sim:{seed}/{number}'
            frame = frame_from_scans(config, sim_frame, name)
            scans = {scan.sensor: scan for scan in sim_frame.clouds if scan is not None}
            # The instance id of each point, in frame_from_clouds' order (rig order, finite).
            instance_id = np.concatenate(
                [scans[s.name].instances[_finite(scans[s.name].points)].astype(np.int64)
                 for s in config.sensors if s.name in scans] or [np.zeros(0, np.int64)])
            boxes = sim_frame.boxes
            row_of_id = np.full(max(int(instance_id.max(initial=0)),
                                    int(boxes['instance'].max(initial=0))) + 1, -1, np.int64)
            row_of_id[boxes['instance']] = np.arange(len(boxes))
            row_of_id[0] = -1
            box7 = np.column_stack([boxes['center'], boxes['size'], boxes['yaw']])
            yield (cut_instances(frame.points, frame.labels, row_of_id[instance_id], config,
                                 min_points, box7.reshape(-1, 7),
                                 boxes['class_id'].astype(np.int64),
                                 [f'{seed}#{i}' for i in boxes['instance']]), name)


def bank_cuts(spec: str, config: VolMapConfig, min_points: int, options=None
              ) -> Iterator[tuple[Cut, str]]:
    """The instances of one data source spec, frame by frame: (cut, frame name)."""
    from volmap_ros.data.sources import SourceOptions
    options = options or SourceOptions()
    kind, _, rest = spec.partition(':')
    if kind not in BANK_KINDS:
        raise BankError(f'data source {spec!r}: {kind!r} sources have no instances to bank; '
                        f'expected one of {", ".join(BANK_KINDS)}')
    if not rest:
        raise BankError(f'data source {spec!r}: expected KIND:ARGS')
    if kind != 'sim' and len(config.sensors) != 1:
        raise BankError(f'data source {spec!r}: KITTI scans need a one-LiDAR rig such as '
                        f'--preset kitti; this rig has {list(config.sensor_names)}')
    rings = kind.endswith('-rings')
    base = kind.removesuffix('-rings')
    if base in ('kitti', 'kitti-tracking'):
        for frame, calib, tracks, name in _kitti_frames(config, base, rest):
            yield _kitti_cut(config, frame, calib, tracks, name, min_points, rings), name
    elif base == 'semantickitti':
        yield from _semantickitti_cuts(config, rest, min_points, rings)
    else:
        yield from _sim_cuts(config, rest, min_points, options)


def build_bank(specs: Sequence[str], config: VolMapConfig, min_points: int = 10,
               preset: str = '', options=None, progress: bool = False) -> ObjectBank:
    """The bank of every instance of ``specs`` (each frame read once)."""
    def cuts() -> Iterator[tuple[Cut, str, int]]:
        for index, spec in enumerate(specs):
            iterator: Iterable[tuple[Cut, str]] = bank_cuts(spec, config, min_points, options)
            if progress:
                from volmap_ros.progress import progress_bar
                iterator = progress_bar(iterator, desc=f'banking {spec}', unit='frame')
            for cut, name in iterator:
                yield cut, name, index

    return ObjectBank.from_cuts(cuts(), config.class_names,
                                {'specs': list(specs), 'preset': preset,
                                 'min_points': int(min_points)})


def class_table(bank: ObjectBank) -> list[dict]:
    """One row per class with instances: instances, points, median points, range span (m),
    instances per source kind."""
    rows = []
    kinds = np.array([str(f).split(':')[0] for f in bank.frame], dtype=np.str_)
    for index, name in enumerate(bank.class_names):
        mine = np.flatnonzero(bank.class_index == index)
        if mine.size == 0:
            continue
        sources = {str(k): int(n) for k, n in zip(*np.unique(kinds[mine], return_counts=True))}
        rows.append({'class': name, 'instances': int(mine.size),
                     'tracks': int(np.unique(bank.key[mine]).size),
                     'points': int(bank.count[mine].sum()),
                     'median_points': float(np.median(bank.count[mine])),
                     'range_min': float(bank.range_m[mine].min()),
                     'range_max': float(bank.range_m[mine].max()), 'sources': sources})
    return rows


def format_table(bank: ObjectBank) -> str:
    """The per-class table of a bank, as printed by ``volmap bank``."""
    lines = [f'{"class":<12} {"instances":>9} {"objects":>7} {"points":>8} {"median":>7} '
             f'{"range m":>11}  sources']
    for row in class_table(bank):
        sources = ', '.join(f'{k} {n}' for k, n in row['sources'].items())
        lines.append(f'{row["class"]:<12} {row["instances"]:>9} {row["tracks"]:>7} '
                     f'{row["points"]:>8} {row["median_points"]:>7.0f} '
                     f'{row["range_min"]:>5.1f}-{row["range_max"]:<5.1f}  {sources}')
    lines.append(f'{"all":<12} {len(bank):>9} {np.unique(bank.key).size:>7} '
                 f'{int(bank.count.sum()):>8}')
    return '\n'.join(lines)
