"""The VolMap volume: fused points -> bird's-eye-view tensor [C, H, W] with layers as channels.

Cell (r, c) covers x in [x_min + r * cell, x_min + (r + 1) * cell) and likewise c along y; its
flat index is ``r * W + c``. Channel = ring * C // layers of the point's sensor (identity when the
sensor has C layers, proportional binning otherwise: 64 rings -> 10 channels). A cell's value in a
channel is the largest normalised intensity of its points in that channel, clipped to
[MIN_OCCUPIED_VALUE, 1] so that an occupied cell is never 0 even for a zero-intensity return;
empty cells are 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from volmap_ros.config import GridConfig
from volmap_ros.fusion import Points

OUTSIDE_ROI = -1
"""Flat cell index of a point outside the ROI (or of a non-finite point)."""

UNLABELLED = 255
"""Label of a point that gets no class: outside the ROI, or ignored in ground truth."""

MIN_OCCUPIED_VALUE = 1.0 / 256.0

GROUND_WINDOW_M = 3.2
"""Side of the square around a cell whose lowest point is that cell's local ground."""


@dataclass
class EncodedVolume:
    """Output of :meth:`VolumeEncoder.encode`.

    Attributes:
        volume: (C, H, W) float32, values in [0, 1]; 0 = no point in that cell and channel.
        cell_index: (N,) int64 flat cell index ``r * W + c`` of each point, OUTSIDE_ROI if none.
        occupied: (H * W,) bool, True where at least one point fell.
    """

    volume: np.ndarray
    cell_index: np.ndarray
    occupied: np.ndarray


class VolumeEncoder:
    """Encodes fused points into the VolMap volume; reuses its output buffer between frames."""

    def __init__(self, grid: GridConfig) -> None:
        self.grid = grid
        self.channels, self.rows, self.cols = grid.shape
        self.num_cells = self.rows * self.cols
        self._half_fov = np.deg2rad(grid.azimuth_fov_deg) / 2.0
        self._buffer = np.zeros(grid.shape, np.float32)

    def cell_index(self, xyz: np.ndarray) -> np.ndarray:
        """Flat cell index per point; (N, 3) float -> (N,) int64, OUTSIDE_ROI outside."""
        g = self.grid
        x = xyz[:, 0]
        y = xyz[:, 1]
        with np.errstate(invalid='ignore'):
            rows = np.floor((x - g.x_min) / g.cell_size)
            cols = np.floor((y - g.y_min) / g.cell_size)
            inside = (rows >= 0) & (rows < self.rows) & (cols >= 0) & (cols < self.cols)
        index = np.flatnonzero(inside)
        if g.azimuth_fov_deg < 360.0:  # the azimuth only of the points inside the rectangle
            index = index[np.abs(np.arctan2(y[index], x[index])) <= self._half_fov]
        flat = np.full(xyz.shape[0], OUTSIDE_ROI, np.int64)
        flat[index] = rows[index].astype(np.int64) * self.cols + cols[index].astype(np.int64)
        return flat

    def channel(self, ring: np.ndarray, layers: np.ndarray) -> np.ndarray:
        """Channel of each point: ring * C // layers; (N,), (N,) -> (N,) int64 in [0, C)."""
        channel = ring.astype(np.int64) * self.channels // np.maximum(layers.astype(np.int64), 1)
        return np.minimum(channel, self.channels - 1)

    def normalised_intensity(self, intensity: np.ndarray) -> np.ndarray:
        """(N,) -> (N,) float32 in [MIN_OCCUPIED_VALUE, 1]."""
        scaled = intensity.astype(np.float32) * np.float32(1.0 / self.grid.intensity_max)
        return np.clip(np.nan_to_num(scaled, nan=0.0), MIN_OCCUPIED_VALUE, 1.0)

    def encode(self, points: Points, out: np.ndarray | None = None) -> EncodedVolume:
        """Points (N) -> volume (C, H, W), per-point cell index (N,), occupancy (H * W,).

        ``out`` is filled in place if given; otherwise an internal buffer, overwritten by the
        next call, is used (copy it to keep it).
        """
        volume = self._buffer if out is None else out
        volume.fill(0.0)
        cell = self.cell_index(points.xyz)
        inside = cell >= 0
        cell_in = cell[inside]
        channel = self.channel(points.ring[inside], points.layers[inside])
        value = self.normalised_intensity(points.intensity[inside])
        np.maximum.at(volume.reshape(-1), channel * self.num_cells + cell_in, value)
        occupied = np.zeros(self.num_cells, bool)
        occupied[cell_in] = True
        return EncodedVolume(volume, cell, occupied)


def cell_labels(cell_index: np.ndarray, point_labels: np.ndarray, num_cells: int,
                num_classes: int) -> np.ndarray:
    """Training target per cell: the most frequent labelled class among the cell's points.

    Args:
        cell_index: (N,) int64 flat cell index, OUTSIDE_ROI for points outside.
        point_labels: (N,) uint8 class per point, UNLABELLED for ignored points.
        num_cells: H * W.
        num_classes: K.

    Returns:
        (H * W,) uint8 class per cell, UNLABELLED where the cell holds no labelled point. On a
        tie the higher class id wins (an object over background).
    """
    keep = (cell_index >= 0) & (point_labels < num_classes)
    votes = np.bincount(cell_index[keep] * num_classes + point_labels[keep].astype(np.int64),
                        minlength=num_cells * num_classes).reshape(num_cells, num_classes)
    # argmax returns the first maximum; reverse the class axis so the higher id wins ties.
    winner = (num_classes - 1 - np.argmax(votes[:, ::-1], axis=1)).astype(np.uint8)
    winner[votes.sum(axis=1) == 0] = UNLABELLED
    return winner


def labels_to_points(cell_values: np.ndarray, cell_index: np.ndarray, fill: float | int
                     ) -> np.ndarray:
    """Back-projection: each point takes its cell's value; (H * W,), (N,) -> (N,).

    Points with cell index OUTSIDE_ROI get ``fill`` (UNLABELLED for labels, 0 for confidence).
    """
    # One gather from the cell values with ``fill`` appended: OUTSIDE_ROI (-1) picks the fill.
    table = np.empty(cell_values.shape[0] + 1, cell_values.dtype)
    table[:-1] = cell_values
    table[-1] = fill
    return table[cell_index]


def sliding_min(grid: np.ndarray, radius: int) -> np.ndarray:
    """Minimum over a (2r + 1) x (2r + 1) window of an (H, W) float array (inf padding).

    Separable: a running minimum of 2r + 1 shifted views along each axis (a loop over the
    window's offsets, not over cells).
    """
    out = grid
    for axis in (0, 1):
        padded = np.pad(out, [(radius, radius) if a == axis else (0, 0) for a in (0, 1)],
                        constant_values=np.inf)
        size = out.shape[axis]

        def shifted(k: int) -> np.ndarray:
            return padded[k:k + size] if axis == 0 else padded[:, k:k + size]

        result = shifted(0).copy()
        for k in range(1, 2 * radius + 1):
            np.minimum(result, shifted(k), out=result)
        out = result
    return out


def height_above_ground(xyz: np.ndarray, cell_index: np.ndarray, rows: int, cols: int,
                        cell_size: float, window_m: float) -> np.ndarray:
    """Height of each point above its cell's ground: (N, 3), (N,) flat cells -> (N,) float64.

    The ground of a cell is the lowest point among the cells within ``window_m`` around it;
    points outside the ROI (cell -1) get NaN.
    """
    height = np.full(xyz.shape[0], np.nan)
    inside = np.flatnonzero(cell_index >= 0)
    if inside.size == 0:
        return height
    cell = cell_index[inside]
    z = xyz[inside, 2].astype(np.float64)
    lowest = np.full(rows * cols, np.inf)
    np.minimum.at(lowest, cell, z)
    radius = max(int(round(window_m / cell_size / 2)), 0)
    ground = sliding_min(lowest.reshape(rows, cols), radius).reshape(-1)
    height[inside] = z - ground[cell]
    return height
