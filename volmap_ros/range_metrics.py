"""Point IoU per range bin: how segmentation quality falls off with distance from the vehicle.

Range is the horizontal distance sqrt(x^2 + y^2) of a point from ``base_link``; bins are
``bin_m`` wide from 0. Each bin has its own confusion matrix, accumulated over frames, with the
same rules as :class:`volmap_ros.metrics.ConfusionMatrix` (ground truth UNLABELLED not counted).
"""

from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

from volmap_ros.config import GridConfig
from volmap_ros.metrics import ConfusionMatrix

DEFAULT_BIN_M = 10.0


def max_range(grid: GridConfig) -> float:
    """The largest horizontal distance from the origin to a corner of the ROI."""
    return max(math.hypot(x, y) for x in (grid.x_min, grid.x_max)
               for y in (grid.y_min, grid.y_max))


class RangeIoU:
    """Confusion matrices per range bin ``[i * bin_m, (i + 1) * bin_m)``."""

    def __init__(self, class_names: Sequence[str], grid: GridConfig,
                 bin_m: float = DEFAULT_BIN_M) -> None:
        if not bin_m > 0:
            raise ValueError(f'range bin width must be > 0 m, got {bin_m}')
        self.class_names = tuple(class_names)
        self.bin_m = float(bin_m)
        self.count = max(1, int(math.ceil(max_range(grid) / self.bin_m - 1e-9)))
        self.bins = [ConfusionMatrix(len(self.class_names)) for _ in range(self.count)]

    def update(self, xyz: np.ndarray, truth: np.ndarray, prediction: np.ndarray) -> None:
        """Add one frame: (N, 3) vehicle-frame points, (N,) truth and prediction."""
        if not xyz.shape[0] == truth.shape[0] == prediction.shape[0]:
            raise ValueError(f'{xyz.shape[0]} points, {truth.shape[0]} truth and '
                             f'{prediction.shape[0]} predicted labels')
        distance = np.hypot(xyz[:, 0].astype(np.float64), xyz[:, 1].astype(np.float64))
        index = np.minimum(np.floor(distance / self.bin_m), self.count - 1).astype(np.int64)
        for number, confusion in enumerate(self.bins):
            mask = index == number
            if mask.any():
                confusion.update(truth[mask], prediction[mask])

    def to_dict(self) -> list[dict[str, Any]]:
        """Per bin ``{'range_m': [low, high], 'iou': {class: fraction | None},
        'points': {class: truth points}}``; JSON-ready."""
        out = []
        for number, confusion in enumerate(self.bins):
            iou = confusion.iou()
            out.append({
                'range_m': [number * self.bin_m, (number + 1) * self.bin_m],
                'iou': {name: None if math.isnan(v) else round(float(v), 6)
                        for name, v in zip(self.class_names, iou)},
                'points': {name: int(n) for name, n in
                           zip(self.class_names, confusion.matrix.sum(axis=1))},
            })
        return out
