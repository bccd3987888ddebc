"""KITTI tracking sequences (velodyne/SEQ + label_02/SEQ.txt + calib/SEQ.txt) as labelled frames.

The tracking benchmark annotates whole drives: one label file per sequence whose lines are the
object benchmark's ``label_2`` fields with the frame number and the track id in front::

    frame track_id type truncated occluded alpha x1 y1 x2 y2 h w l x y z ry

Per-point labels follow exactly the rules of the object source (:func:`volmap_ros.kitti.
label_points`): Car -> car, Van -> van, Truck -> truck, Pedestrian and Person_sitting ->
pedestrian, Cyclist -> cyclist; points in DontCare regions, in Tram or Misc boxes and outside
the colour camera's view are UNLABELLED (not background). Scans may be full 360-degree sweeps or
cropped to a sector: the labels depend on each point only.

The calibration file of the official tracking release names its matrices ``R_rect`` and
``Tr_velo_cam`` and may leave out the colons (``R_rect 9.99e-01 ...``); the object benchmark's
``R0_rect:`` / ``Tr_velo_to_cam:`` spelling is accepted too.

Data source spec (``volmap train --data``, ``volmap evaluate --data``)::

    kitti-tracking:DIR[:SEQ[:FRAMES]]

``DIR`` is the ``training/`` folder or its parent; ``SEQ`` one sequence (``0000`` or ``0``), a
comma list or an ``A-B`` range, empty or absent for every sequence present; ``FRAMES`` a comma
list or ``A-B`` range of frame numbers within each sequence (``kitti-tracking:DIR::100-124``).
"""

from __future__ import annotations

from dataclasses import dataclass
import os
from pathlib import Path
import re
from typing import Iterator, Sequence

import numpy as np

from volmap_ros.config import DEFAULT_CLASS_NAMES, VolMapConfig
from volmap_ros.data.frames import DataSourceError, frame_from_clouds, LabelledFrame, parse_ids
from volmap_ros.data.kitti import (box_corners_rect, KITTI_IMAGE_SIZE, KittiFormatError,
                                   KittiFrame, KittiObjects, label_points, read_calib,
                                   read_label_rows, read_velodyne)


@dataclass(frozen=True)
class TrackingLabels:
    """All rows of one ``label_02/SEQ.txt`` (M of them).

    Attributes:
        frame: (M,) int64 frame number of each row.
        track_id: (M,) int64 track id (-1 for DontCare).
        objects: the rows' boxes as :class:`KittiObjects` (types, bbox, dimensions, ...).
    """

    frame: np.ndarray
    track_id: np.ndarray
    objects: KittiObjects

    def __len__(self) -> int:
        return int(self.frame.shape[0])

    def for_frame(self, frame: int) -> tuple[KittiObjects, np.ndarray]:
        """The objects of one frame (none: empty) and their (m,) int64 track ids."""
        rows = np.flatnonzero(self.frame == frame)
        o = self.objects
        return (KittiObjects(types=o.types[rows], bbox=o.bbox[rows],
                             dimensions=o.dimensions[rows], location=o.location[rows],
                             rotation_y=o.rotation_y[rows]), self.track_id[rows])


def read_tracking_labels(path: str | os.PathLike) -> TrackingLabels:
    """A ``label_02/SEQ.txt`` (17 columns per line) -> :class:`TrackingLabels`."""
    path = Path(path)
    lines, objects = read_label_rows(path, 2, ' (frame track_id type truncated ... ry)')
    try:
        ids = np.array([[int(f[0]), int(f[1])] for f in lines], np.int64).reshape(-1, 2)
    except ValueError:
        raise KittiFormatError(f'{path}: a frame or track id is not an integer') from None
    if (ids[:, 0] < 0).any():
        raise KittiFormatError(f'{path}: negative frame number {int(ids[:, 0].min())}')
    return TrackingLabels(ids[:, 0], ids[:, 1], objects)


def tracking_root(root: str | os.PathLike) -> Path:
    """The folder holding velodyne/, label_02/ and calib/: ``root`` or ``root/training``."""
    root = Path(root)
    if not (root / 'velodyne').is_dir() and (root / 'training' / 'velodyne').is_dir():
        root = root / 'training'
    for sub in ('velodyne', 'label_02', 'calib'):
        if not (root / sub).is_dir():
            raise KittiFormatError(f'{root} is not a KITTI tracking folder: no {sub}/')
    return root


class KittiTrackingSequence:
    """One sequence of a KITTI tracking folder, frames indexed by the scans present.

    Args:
        root: the ``training/`` folder or its parent.
        sequence: the sequence name (``0000``).
        class_names: the model's classes.
        frames: frame numbers to use (None: every ``velodyne/SEQ/*.bin``).
    """

    def __init__(self, root: str | os.PathLike, sequence: str,
                 class_names: Sequence[str] = DEFAULT_CLASS_NAMES,
                 frames: Sequence[int] | None = None) -> None:
        self.root = tracking_root(root)
        self.sequence = sequence
        self.class_names = tuple(class_names)
        scans = self.root / 'velodyne' / sequence
        if not scans.is_dir():
            raise KittiFormatError(f'{self.root}: no sequence {sequence} (no {scans}/)')
        available = sorted(int(p.stem) for p in scans.glob('*.bin') if p.stem.isdigit())
        if frames is not None:
            missing = sorted(set(frames) - set(available))
            if missing:
                raise KittiFormatError(f'{scans}: frame {missing[0]} has no scan '
                                       f'({len(available)} scans, {_span(available)})')
            available = list(frames)
        self.frames = available
        self.calib = read_calib(self.root / 'calib' / f'{sequence}.txt')
        self.labels = read_tracking_labels(self.root / 'label_02' / f'{sequence}.txt')

    def __len__(self) -> int:
        return len(self.frames)

    def image_size(self, frame: int) -> tuple[int, int]:
        """(width, height) of ``image_02/SEQ/NNNNNN.png`` if present, else KITTI_IMAGE_SIZE."""
        image = self.root / 'image_02' / self.sequence / f'{frame:06d}.png'
        if image.is_file():
            from PIL import Image
            with Image.open(image) as picture:
                return picture.size
        return KITTI_IMAGE_SIZE

    def __getitem__(self, index: int) -> KittiFrame:
        frame = self.frames[index]
        cloud = read_velodyne(self.root / 'velodyne' / self.sequence / f'{frame:06d}.bin')
        objects, _ = self.labels.for_frame(frame)
        labels, instances, in_view = label_points(cloud, objects, self.calib,
                                                  self.class_names, self.image_size(frame))
        corners = box_corners_rect(objects)
        boxes = self.calib.rect_to_velo(corners.reshape(-1, 3)).reshape(-1, 8, 3)
        boxes[objects.types == 'DontCare'] = np.nan
        return KittiFrame(f'{self.sequence}/{frame:06d}', cloud, labels, instances, in_view,
                          objects, boxes)


class KittiTrackingFrames:
    """KITTI tracking sequences through the rig's single sensor (the ``kitti`` preset).

    Args:
        config: a one-LiDAR rig.
        root: the ``training/`` folder or its parent.
        sequences: sequence names (None: every ``velodyne/*/`` folder present).
        frames: frame numbers within each sequence (None: all).
    """

    def __init__(self, config: VolMapConfig, root: str | os.PathLike,
                 sequences: Sequence[str] | None = None,
                 frames: Sequence[int] | None = None) -> None:
        if len(config.sensors) != 1:
            raise DataSourceError(f'KITTI tracking scans need a one-LiDAR rig such as --preset '
                                  f'kitti; this rig has {list(config.sensor_names)}')
        self.config = config
        folder = tracking_root(root)
        present = sorted(p.name for p in (folder / 'velodyne').iterdir() if p.is_dir())
        if sequences is None:
            if not present:
                raise KittiFormatError(f'{folder}/velodyne holds no sequence folder')
            sequences = present
        unknown = [s for s in sequences if s not in present]
        if unknown:
            raise KittiFormatError(f'{folder}: no sequence {unknown[0]} (present: '
                                   f'{", ".join(present) or "none"}); frames go after the '
                                   'sequence: DIR:SEQ:FRAMES or DIR::FRAMES')
        self.sequences = [KittiTrackingSequence(folder, s, config.class_names, frames)
                          for s in sequences]

    def __len__(self) -> int:
        return sum(len(s) for s in self.sequences)

    def __iter__(self) -> Iterator[LabelledFrame]:
        sensor = self.config.sensors[0].name
        for sequence in self.sequences:
            for index in range(len(sequence)):
                frame = sequence[index]
                yield frame_from_clouds(self.config, {sensor: frame.cloud},
                                        {sensor: frame.labels},
                                        f'kitti-tracking:{frame.frame_id}')


_IDS = re.compile(r'^[0-9,\- ]*$')


def parse_tracking_spec(rest: str) -> tuple[str, list[str] | None, list[int] | None]:
    """``DIR[:SEQ[:FRAMES]]`` -> (DIR, sequence names or None, frame numbers or None)."""
    parts = rest.split(':')
    sequences_text = frames_text = ''
    if len(parts) >= 3 and _IDS.match(parts[-1]) and _IDS.match(parts[-2]):
        path, sequences_text, frames_text = ':'.join(parts[:-2]), parts[-2], parts[-1]
    elif len(parts) >= 2 and _IDS.match(parts[-1]):
        path, sequences_text = ':'.join(parts[:-1]), parts[-1]
    else:
        path = rest
    if not path:
        raise DataSourceError(f'kitti-tracking:{rest}: no folder (expected DIR[:SEQ[:FRAMES]])')
    try:
        sequences = ([f'{i:04d}' for i in parse_ids(sequences_text)]
                     if sequences_text.strip() else None)
    except DataSourceError as exc:
        raise DataSourceError(f'kitti-tracking:{rest}: sequence: {exc}') from None
    try:
        frames = parse_ids(frames_text) if frames_text.strip() else None
    except DataSourceError as exc:
        raise DataSourceError(f'kitti-tracking:{rest}: frames: {exc}') from None
    return path, sequences, frames


def open_tracking_source(config: VolMapConfig, rest: str) -> KittiTrackingFrames:
    """The ``kitti-tracking:`` source of ``open_source``: ``rest`` = ``DIR[:SEQ[:FRAMES]]``."""
    path, sequences, frames = parse_tracking_spec(rest)
    if not Path(path).is_dir():
        raise DataSourceError(f'data source kitti-tracking:{rest}: {path} is not a folder')
    return KittiTrackingFrames(config, path, sequences, frames)


def _span(values: Sequence[int]) -> str:
    return f'{values[0]}-{values[-1]}' if values else 'none'
