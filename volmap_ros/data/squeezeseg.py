"""``squeezeseg:PATH``: SqueezeSeg's spherical KITTI ``.npy`` frames (a file, folder or list)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Iterator, Mapping, Sequence

import numpy as np

from volmap_ros.config import DEFAULT_CLASS_NAMES, VolMapConfig
from volmap_ros.data.frames import frame_from_clouds, LabelledFrame
from volmap_ros.data.kitti import KittiFormatError, POINT_DTYPE
from volmap_ros.volume import UNLABELLED

SQUEEZESEG_TO_CLASS: Mapping[int, str] = {
    0: 'background', 1: 'car', 2: 'pedestrian', 3: 'cyclist'}
"""SqueezeSeg label -> class name. Its 0 ("unknown") is everything not in a tracklet box of a
car, pedestrian or cyclist: background, but also vans and trucks, which it does not label."""


def read_squeezeseg(path: str | os.PathLike, class_names: Sequence[str] = DEFAULT_CLASS_NAMES
                    ) -> tuple[np.ndarray, np.ndarray]:
    """A SqueezeSeg ``.npy`` (64, 512, 6: x, y, z, intensity, range, label) -> its valid pixels
    as (N,) POINT_DTYPE (Velodyne frame) and (N,) uint8 labels (SQUEEZESEG_TO_CLASS)."""
    path = Path(path)
    try:
        grid = np.load(path, allow_pickle=False)
    except FileNotFoundError:
        raise KittiFormatError(f'SqueezeSeg frame not found: {path}') from None
    if grid.ndim != 3 or grid.shape[2] != 6:
        raise KittiFormatError(f'{path}: expected shape (H, W, 6), got {grid.shape}')
    pixels = grid.reshape(-1, 6)
    valid = pixels[:, 4] > 0
    pixels = pixels[valid]
    cloud = np.zeros(pixels.shape[0], POINT_DTYPE)
    for column, name in enumerate(('x', 'y', 'z', 'intensity')):
        cloud[name] = pixels[:, column]
    lookup = np.full(256, UNLABELLED, np.uint8)
    for label, name in SQUEEZESEG_TO_CLASS.items():
        if name in class_names:
            lookup[label] = list(class_names).index(name)
    raw = pixels[:, 5].astype(np.int64)
    if raw.min() < 0 or raw.max() > 255:
        raise KittiFormatError(f'{path}: label {int(raw.max())} out of range')
    return cloud, lookup[raw]


class SqueezeSegFrames:
    """SqueezeSeg ``.npy`` frames (a file or a folder of them); see
    :func:`read_squeezeseg`."""

    def __init__(self, config: VolMapConfig, paths: Sequence[str | os.PathLike]) -> None:
        self.config = config
        self.paths = [Path(p) for p in paths]

    def __len__(self) -> int:
        return len(self.paths)

    def __iter__(self) -> Iterator[LabelledFrame]:
        from volmap_ros.data.squeezeseg import read_squeezeseg
        sensor = self.config.sensors[0].name
        for path in self.paths:
            cloud, labels = read_squeezeseg(path, self.config.class_names)
            yield frame_from_clouds(self.config, {sensor: cloud}, {sensor: labels},
                                    f'squeezeseg:{path.stem}')
