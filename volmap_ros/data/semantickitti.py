"""``semantickitti:SEQUENCE_DIR[:IDS]``: SemanticKITTI scans with per-point labels."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Iterator, Mapping, Sequence

import numpy as np

from volmap_ros.config import DEFAULT_CLASS_NAMES, VolMapConfig
from volmap_ros.data.frames import DataSourceError, frame_from_clouds, LabelledFrame
from volmap_ros.data.kitti import KittiFormatError, read_velodyne, with_scan_order_rings
from volmap_ros.volume import UNLABELLED

SEMANTICKITTI_TO_CLASS: Mapping[int, str | None] = {
    0: None,               # unlabelled
    1: None,               # outlier
    10: 'car', 252: 'car',                   # car, moving-car
    18: 'truck', 258: 'truck',               # truck, moving-truck
    20: 'van', 259: 'van',                   # other-vehicle (closest to van), moving
    30: 'pedestrian', 254: 'pedestrian',     # person, moving-person
    31: 'cyclist', 253: 'cyclist',           # bicyclist, moving-bicyclist
    13: None, 257: None,                     # bus: no class of ours, ignored
    16: None, 256: None,                     # on-rails: ignored
    32: None, 255: None,                     # motorcyclist: ignored
}
"""SemanticKITTI semantic id -> class name (None: ignored); every other id is background."""


def read_semantickitti(scan_path: str | os.PathLike, label_path: str | os.PathLike,
                       class_names: Sequence[str] = DEFAULT_CLASS_NAMES
                       ) -> tuple[np.ndarray, np.ndarray]:
    """A SemanticKITTI scan and its ``.label`` file -> (N,) POINT_DTYPE, (N,) uint8 labels.

    Semantic ids map to classes by SEMANTICKITTI_TO_CLASS (ignored ids -> UNLABELLED); any
    other id is background.
    """
    cloud = read_velodyne(scan_path)
    label_path = Path(label_path)
    try:
        raw = np.fromfile(label_path, dtype='<u4')
    except FileNotFoundError:
        raise KittiFormatError(f'labels not found: {label_path}') from None
    if raw.size != cloud.size:
        raise KittiFormatError(f'{label_path}: {raw.size} labels for {cloud.size} points')
    semantic = (raw & 0xFFFF).astype(np.int64)
    lookup = np.zeros(1 << 16, np.uint8)
    for semantic_id, name in SEMANTICKITTI_TO_CLASS.items():
        if name is None or name not in class_names:
            lookup[semantic_id] = UNLABELLED
        else:
            lookup[semantic_id] = list(class_names).index(name)
    return cloud, lookup[semantic]


class SemanticKittiFrames:
    """A SemanticKITTI sequence folder (velodyne/*.bin + labels/*.label), ids mapped by
    :data:`SEMANTICKITTI_TO_CLASS`."""

    def __init__(self, config: VolMapConfig, root: str | os.PathLike,
                 frame_ids: Sequence[str] | None = None, scan_order_rings: bool = False) -> None:
        self.config = config
        self.scan_order_rings = scan_order_rings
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
        from volmap_ros.data.semantickitti import read_semantickitti
        sensor = self.config.sensors[0].name
        for stem in self.frame_ids:
            cloud, labels = read_semantickitti(self.root / 'velodyne' / f'{stem}.bin',
                                               self.root / 'labels' / f'{stem}.label',
                                               self.config.class_names)
            if self.scan_order_rings:
                cloud = with_scan_order_rings(cloud, self.config.sensors[0].layers)
            yield frame_from_clouds(self.config, {sensor: cloud}, {sensor: labels},
                                    f'semantickitti:{stem}')
