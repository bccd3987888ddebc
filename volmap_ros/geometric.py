"""A segmentation floor without learning: ground removal, BEV clustering and box-size rules.

The same bird's-eye-view grid as the network (the rig's ``grid``, 0.4 m cells, its ROI):

1. **Ground.** Per cell the lowest point; the ground height of a cell is the lowest of those
   within ``ground_window_m`` around it (a sliding minimum, so that a car's cells, whose lowest
   point is its sill, take the road beside it). A point is *obstacle* when it lies between
   ``min_height_m`` and ``max_height_m`` above its cell's ground.
2. **Clusters.** Cells holding at least ``min_cell_points`` obstacle points are occupied; the
   8-connected components of the occupied cells (label propagation with pointer jumping over
   the grid, no scipy) are the objects.
3. **Rules.** Each component's length and width along its principal axes and its height above
   ground pick a class: car, pedestrian or cyclist (:class:`SizeRule`); anything else
   (walls, trees, vans and trucks too) is background.

Each obstacle point takes its component's class, ground points and every other point in the
ROI background, points outside the ROI UNLABELLED: the output is a
:class:`~volmap_ros.pipeline.SegmentationResult`, so ``volmap evaluate --model geometric``
scores it through the same point-level IoU code as the network.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import time
from typing import Mapping

import numpy as np

from volmap_ros.config import VolMapConfig
from volmap_ros.fusion import fuse, Points
from volmap_ros.pipeline import SegmentationResult
from volmap_ros.volume import height_above_ground, UNLABELLED, VolumeEncoder


@dataclass(frozen=True)
class SizeRule:
    """A class's box: inclusive ranges of length (the longer side), width and height (m)."""

    name: str
    length: tuple[float, float]
    width: tuple[float, float]
    height: tuple[float, float]


DEFAULT_RULES = (
    SizeRule('car', (2.8, 6.0), (1.2, 2.6), (0.9, 2.1)),
    SizeRule('cyclist', (1.2, 2.4), (0.3, 1.3), (1.1, 2.1)),
    SizeRule('pedestrian', (0.3, 1.3), (0.3, 1.3), (1.0, 2.1)),
)
"""Tried in order; the first that fits wins. Lengths and widths are of the occupied cells, so
they are measured to within a cell (0.4 m)."""


@dataclass(frozen=True)
class GeometricParams:
    """Thresholds of the geometric segmenter (metres, points)."""

    ground_window_m: float = 3.2
    min_height_m: float = 0.25
    max_height_m: float = 2.5
    min_cell_points: int = 2
    min_component_points: int = 8
    rules: tuple[SizeRule, ...] = field(default=DEFAULT_RULES)


def connected_components(occupied: np.ndarray) -> np.ndarray:
    """8-connected components of an (H, W) bool grid -> (H, W) int64 label (-1 for empty).

    A component's label is the smallest flat index among its cells. Label propagation (each
    cell takes the smallest label among itself and its neighbours) with pointer jumping; the
    loop runs over grid sweeps, about log2 of the component's diameter plus a few.
    """
    h, w = occupied.shape
    big = np.iinfo(np.int64).max
    labels = np.where(occupied, np.arange(h * w, dtype=np.int64).reshape(h, w), big)
    while True:
        padded = np.pad(labels, 1, constant_values=big)
        neighbours = [padded[1 + dy:1 + dy + h, 1 + dx:1 + dx + w]
                      for dy in (-1, 0, 1) for dx in (-1, 0, 1)]
        new = np.where(occupied, np.minimum.reduce(neighbours), big)
        flat = new.reshape(-1)
        inside = flat != big
        while True:  # pointer jumping: follow each label to its own label
            jumped = flat.copy()
            jumped[inside] = flat[flat[inside]]
            if np.array_equal(jumped, flat):
                break
            flat = jumped
        new = flat.reshape(h, w)
        if np.array_equal(new, labels):
            break
        labels = new
    return np.where(occupied, labels, -1)


class GeometricSegmenter:
    """Ground removal + BEV connected components + size rules on a rig's grid.

    Args:
        config: the rig (its grid, ROI and class names).
        params: thresholds; rules naming classes not in ``config.class_names`` are skipped.
    """

    def __init__(self, config: VolMapConfig, params: GeometricParams | None = None) -> None:
        self.config = config
        self.params = params or GeometricParams()
        self.encoder = VolumeEncoder(config.grid)
        names = list(config.class_names)
        self.rules = [(rule, names.index(rule.name)) for rule in self.params.rules
                      if rule.name in names]

    def classify(self, xyz: np.ndarray, cell_index: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray]:
        """Points (N, 3) vehicle frame and their (N,) flat cells (-1 outside the ROI) ->
        (N,) uint8 class per point (UNLABELLED outside) and (H * W,) uint8 class per cell."""
        p = self.params
        g = self.config.grid
        rows, cols = self.encoder.rows, self.encoder.cols
        num_cells = rows * cols
        labels = np.full(xyz.shape[0], UNLABELLED, np.uint8)
        cell_classes = np.zeros(num_cells, np.uint8)
        inside = np.flatnonzero(cell_index >= 0)
        labels[inside] = 0
        if inside.size == 0:
            return labels, cell_classes
        cell = cell_index[inside]
        height = height_above_ground(xyz, cell_index, rows, cols, g.cell_size,
                                     p.ground_window_m)[inside]
        obstacle = (height >= p.min_height_m) & (height <= p.max_height_m)
        counts = np.bincount(cell[obstacle], minlength=num_cells)
        occupied = (counts >= p.min_cell_points).reshape(rows, cols)
        component = connected_components(occupied).reshape(-1)
        # Per component: point count, principal axes of its cells, extent and height.
        cells = np.flatnonzero(component >= 0)
        if cells.size == 0:
            return labels, cell_classes
        ids, comp_of_cell = np.unique(component[cells], return_inverse=True)
        m = ids.size
        cx = g.x_min + (cells // cols + 0.5) * g.cell_size
        cy = g.y_min + (cells % cols + 0.5) * g.cell_size
        n = np.bincount(comp_of_cell, minlength=m).astype(np.float64)
        mx = np.bincount(comp_of_cell, cx, m) / n
        my = np.bincount(comp_of_cell, cy, m) / n
        dx, dy = cx - mx[comp_of_cell], cy - my[comp_of_cell]
        sxx = np.bincount(comp_of_cell, dx * dx, m)
        syy = np.bincount(comp_of_cell, dy * dy, m)
        sxy = np.bincount(comp_of_cell, dx * dy, m)
        angle = 0.5 * np.arctan2(2 * sxy, sxx - syy)  # major axis of each component
        cos, sin = np.cos(angle)[comp_of_cell], np.sin(angle)[comp_of_cell]
        along, across = dx * cos + dy * sin, -dx * sin + dy * cos
        extent = np.zeros((4, m))
        np.maximum.at(extent[0], comp_of_cell, along)
        np.maximum.at(extent[1], comp_of_cell, -along)
        np.maximum.at(extent[2], comp_of_cell, across)
        np.maximum.at(extent[3], comp_of_cell, -across)
        length = extent[0] + extent[1] + g.cell_size
        width = extent[2] + extent[3] + g.cell_size
        length, width = np.maximum(length, width), np.minimum(length, width)
        comp_grid = np.full(num_cells, -1, np.int64)
        comp_grid[cells] = comp_of_cell
        point_comp = np.where(obstacle, comp_grid[cell], -1)
        held = point_comp >= 0
        top = np.zeros(m)
        np.maximum.at(top, point_comp[held], height[held])
        points_per_comp = np.bincount(point_comp[held], minlength=m)
        comp_class = np.zeros(m, np.uint8)
        decided = points_per_comp < p.min_component_points
        for rule, index in self.rules:  # a handful of rules, each vectorised over components
            fits = (~decided & (length >= rule.length[0]) & (length <= rule.length[1])
                    & (width >= rule.width[0]) & (width <= rule.width[1])
                    & (top >= rule.height[0]) & (top <= rule.height[1]))
            comp_class[fits] = index
            decided |= fits
        labels[inside[held]] = comp_class[point_comp[held]]
        cell_classes[cells] = comp_class[comp_of_cell]
        return labels, cell_classes


class GeometricPipeline:
    """Stands in for :class:`~volmap_ros.pipeline.VolMapPipeline` in evaluation: the same
    ``config`` attribute and ``segment`` call, with :class:`GeometricSegmenter` in place of the
    volume and the network."""

    def __init__(self, config: VolMapConfig, params: GeometricParams | None = None) -> None:
        self.config = config
        self.segmenter = GeometricSegmenter(config, params)

    def segment(self, clouds: Mapping[str, Points | None]) -> SegmentationResult:
        """Vehicle-frame points per sensor name (None or absent: missing) -> labels."""
        timings: dict[str, float] = {}
        start = time.perf_counter()
        ordered = [clouds.get(name) for name in self.config.sensor_names]
        missing = tuple(n for n, c in zip(self.config.sensor_names, ordered) if c is None)
        points = fuse(ordered)
        timings['fusion'] = (time.perf_counter() - start) * 1000.0
        start = time.perf_counter()
        cell_index = self.segmenter.encoder.cell_index(points.xyz)
        labels, cell_classes = self.segmenter.classify(points.xyz, cell_index)
        timings['geometric'] = (time.perf_counter() - start) * 1000.0
        confidence = np.where(labels != UNLABELLED, 1.0, 0.0).astype(np.float32)
        return SegmentationResult(points, labels, confidence, cell_index, cell_classes,
                                  timings, missing)
