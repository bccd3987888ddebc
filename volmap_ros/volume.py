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
        roi_index: (M,) intp, ascending, the points inside the ROI (``cell_index >= 0``).
        roi_cell: (M,) int64, their cells (``cell_index[roi_index]``).
    """

    volume: np.ndarray
    cell_index: np.ndarray
    occupied: np.ndarray
    roi_index: np.ndarray | None = None
    roi_cell: np.ndarray | None = None


class VolumeEncoder:
    """Encodes fused points into the VolMap volume; reuses its output buffer between frames.

    Every per-point step is a vectorised pass over all N points only where it must be (the
    rectangle test); the rest runs on the M points inside the ROI, addressed by their indices
    (no boolean masks over N, no integer division: the channel comes from a table per layer
    count). The max per cell and channel is one ``np.maximum.at`` over the M points, which
    NumPy >= 1.25 runs as a sort-free indexed loop (faster here than a sort or than repeated
    assignment; a bincount of quantised values would change the volume; see docs/performance.md,
    the point stages).
    """

    def __init__(self, grid: GridConfig) -> None:
        self.grid = grid
        self.channels, self.rows, self.cols = grid.shape
        self.num_cells = self.rows * self.cols
        self._half_fov = np.deg2rad(grid.azimuth_fov_deg) / 2.0
        self._buffer = np.zeros(grid.shape, np.float32)
        self._channel_tables: dict[tuple[int, int], np.ndarray] = {}

    def roi(self, xyz: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(N, 3) float -> ((M,) intp ascending indices of the points in the ROI, (M,) int64
        their flat cells ``row * W + col``), with ``row = floor((x - x_min) / cell_size)`` (and
        the same for the columns from y) in the points' own precision."""
        g = self.grid
        x = xyz[:, 0]
        y = xyz[:, 1]
        with np.errstate(invalid='ignore'):
            rows = x - g.x_min
            rows /= g.cell_size
            cols = y - g.y_min
            cols /= g.cell_size
            # floor(v) in [0, n) is v in [0, n): no floor over all points (and NaN is outside).
            inside = rows >= 0
            inside &= rows < self.rows
            inside &= cols >= 0
            inside &= cols < self.cols
        if g.azimuth_fov_deg < 180.0:
            index = self._in_fov(x, y, inside)
        else:
            index = np.flatnonzero(inside)
            if g.azimuth_fov_deg < 360.0:  # the azimuth of the points inside the rectangle
                index = index[np.abs(np.arctan2(y[index], x[index])) <= self._half_fov]
        # Non-negative: truncation is the floor.
        cell = rows[index].astype(np.int64)
        cell *= self.cols
        cell += cols[index].astype(np.int64)
        return index, cell

    def _in_fov(self, x: np.ndarray, y: np.ndarray, inside: np.ndarray) -> np.ndarray:
        """Indices of the points with ``inside`` and ``|arctan2(y, x)| <= half_fov`` (< 90
        degrees), as arctan2 decides it, without an arctangent per point.

        |y| <= x tan(h) is the same test away from the boundary: points clearly inside
        (|y| < x tan(h) (1 - 1e-5)) or outside (|y| > x tan(h) (1 + 1e-5)) are decided by two
        comparisons; the few in that band (and x = 0) get the arctangent.
        """
        scalar = x.dtype.type if x.dtype.kind == 'f' else np.float64
        tangent = np.tan(self._half_fov)
        with np.errstate(invalid='ignore', over='ignore'):
            side = np.abs(y)
            bound = x * scalar(tangent * (1.0 + 1e-5))
            inside &= side <= bound
            bound = x * scalar(tangent * (1.0 - 1e-5))
            unsure = side >= bound
        unsure &= inside
        band = np.flatnonzero(unsure)
        if band.size:
            outside = np.abs(np.arctan2(y[band], x[band])) > self._half_fov
            inside[band[outside]] = False
        return np.flatnonzero(inside)

    def cell_index(self, xyz: np.ndarray) -> np.ndarray:
        """Flat cell index per point; (N, 3) float -> (N,) int64, OUTSIDE_ROI outside."""
        index, cell = self.roi(xyz)
        flat = np.full(xyz.shape[0], OUTSIDE_ROI, np.int64)
        flat[index] = cell
        return flat

    def channel(self, ring: np.ndarray, layers: np.ndarray) -> np.ndarray:
        """Channel of each point: ring * C // layers; (N,), (N,) -> (N,) int64 in [0, C)."""
        ring = np.asarray(ring)
        layers = np.asarray(layers)
        if (ring.size and ring.dtype.kind == 'u' and ring.dtype.itemsize <= 2
                and layers.dtype.kind in 'iu' and layers.min() == layers.max()):
            return self._channel_table(int(layers.flat[0])).take(ring)
        channel = ring.astype(np.int64) * self.channels // np.maximum(layers.astype(np.int64), 1)
        return np.minimum(channel, self.channels - 1)

    def _channel_table(self, layers: int, scale: int = 1) -> np.ndarray:
        """(65536,) int64: the channel (times ``scale``) of every uint16 ring of a sensor with
        ``layers``."""
        table = self._channel_tables.get((layers, scale))
        if table is None:
            ring = np.arange(1 << 16, dtype=np.int64)
            table = np.minimum(ring * self.channels // max(layers, 1), self.channels - 1)
            table *= scale
            self._channel_tables[(layers, scale)] = table
        return table

    def normalised_intensity(self, intensity: np.ndarray) -> np.ndarray:
        """(N,) -> (N,) float32 in [MIN_OCCUPIED_VALUE, 1] (NaN -> MIN_OCCUPIED_VALUE)."""
        scale = np.float32(1.0 / self.grid.intensity_max)
        # A factor of 1 changes no float (NaN and -0.0 included): then only the copy.
        scaled = (intensity.astype(np.float32) if scale == 1.0
                  else intensity.astype(np.float32) * scale)
        # fmax/fmin take the number where the other operand is NaN: nan_to_num + clip in two.
        np.fmax(scaled, np.float32(MIN_OCCUPIED_VALUE), out=scaled)
        return np.fmin(scaled, np.float32(1.0), out=scaled)

    def encode(self, points: Points, out: np.ndarray | None = None) -> EncodedVolume:
        """Points (N) -> volume (C, H, W), per-point cell index (N,), occupancy (H * W,).

        ``out`` is filled in place if given; otherwise an internal buffer, overwritten by the
        next call, is used (copy it to keep it).
        """
        volume = self._buffer if out is None else out
        volume.fill(0.0)
        index, cell = self.roi(points.xyz)
        flat = np.full(len(points), OUTSIDE_ROI, np.int64)
        flat[index] = cell
        layers = points.layers
        if (len(points) and points.ring.dtype == np.uint16 and layers.dtype.kind in 'iu'
                and layers.min() == layers.max()):  # one layer count: one table, no division
            target = self._channel_table(int(layers[0]), self.num_cells).take(
                points.ring.take(index))
        else:
            target = self.channel(points.ring.take(index), layers.take(index))
            target *= self.num_cells
        target += cell
        value = self.normalised_intensity(points.intensity.take(index))
        np.maximum.at(volume.reshape(-1), target, value)
        occupied = np.zeros(self.num_cells, bool)
        occupied[cell] = True
        return EncodedVolume(volume, flat, occupied, index, cell)


def cell_labels(cell_index: np.ndarray, point_labels: np.ndarray, num_cells: int,
                num_classes: int) -> np.ndarray:
    """The package's one majority vote: per cell (or any output position of a peer network),
    the most frequent labelled class among the cell's points; the training target.

    Args:
        cell_index: (N,) integer flat cell index, OUTSIDE_ROI (any negative) for points in no
            cell.
        point_labels: (N,) uint8 class per point; UNLABELLED (any value >= num_classes) does
            not vote.
        num_cells: H * W (P positions).
        num_classes: K.

    Returns:
        (H * W,) uint8 class per cell, UNLABELLED where the cell holds no labelled point. On a
        tie the higher class id wins (an object over background).
    """
    keep = (cell_index >= 0) & (point_labels < num_classes)
    key = cell_index[keep].astype(np.int64) * num_classes + point_labels[keep].astype(np.int64)
    # Votes of the occupied cells only, (occupied, K): no (H * W, K) table for a sparse frame.
    unique_keys, counts = np.unique(key, return_counts=True)
    cells, classes = np.divmod(unique_keys, num_classes)
    occupied, row = np.unique(cells, return_inverse=True)
    votes = np.zeros((occupied.size, num_classes), np.int64)
    votes[row, classes] = counts
    winner = np.full(num_cells, UNLABELLED, np.uint8)
    # argmax returns the first maximum; reverse the class axis so the higher id wins ties.
    winner[occupied] = num_classes - 1 - np.argmax(votes[:, ::-1], axis=1)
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


def roi_to_points(cell_values: np.ndarray, roi_index: np.ndarray, roi_cell: np.ndarray,
                  count: int, fill: float | int) -> np.ndarray:
    """Back-projection over the ROI only: (H * W,) cell values, (M,) point indices and their
    (M,) cells -> (N = count,) values, ``fill`` outside; the same as :func:`labels_to_points`
    with the cell index of :meth:`VolumeEncoder.encode`, in a gather and a scatter of M."""
    out = np.full(count, fill, cell_values.dtype)
    out[roi_index] = cell_values.take(roi_cell)
    return out


def sliding_min(grid: np.ndarray, radius: int) -> np.ndarray:
    """Minimum over a (2r + 1) x (2r + 1) window of an (H, W) float array (inf padding).

    Separable, and along each axis by doubling: the minimum over 2k cells is that of two
    overlapping k-cell minima, so a window of w cells takes log2(w) + 1 array minima (4 for
    w = 9), not w - 1. A minimum is exact, so the result is the same as the direct one.
    """
    out = grid
    window = 2 * radius + 1
    for axis in (0, 1):
        size = out.shape[axis]
        padded = np.pad(out, [(radius, radius) if a == axis else (0, 0) for a in (0, 1)],
                        constant_values=np.inf)

        def part(array: np.ndarray, start: int, length: int) -> np.ndarray:
            return array[start:start + length] if axis == 0 else array[:, start:start + length]

        width = 1  # ``padded`` holds the minima over ``width`` cells from each position
        while 2 * width <= window:
            length = padded.shape[axis] - width
            padded = np.minimum(part(padded, 0, length), part(padded, width, length))
            width *= 2
        out = np.minimum(part(padded, 0, size), part(padded, window - width, size))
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


def local_ground(lowest: np.ndarray, rows: int, cols: int, cell_size: float, window_m: float
                 ) -> np.ndarray:
    """The lowest z per cell (H * W,) (inf where empty) -> (H * W,) float64 local ground: the
    minimum over the cells within ``window_m`` around each (:func:`sliding_min`)."""
    radius = max(int(round(window_m / cell_size / 2)), 0)
    return sliding_min(lowest.reshape(rows, cols), radius).reshape(-1).astype(np.float64)


def low_points(z: np.ndarray, roi_cell: np.ndarray, rows: int, cols: int, cell_size: float,
               window_m: float, threshold: float) -> np.ndarray:
    """Which ROI points lie less than ``threshold`` above their cell's local ground: (M,) z,
    (M,) flat cells -> (M,) bool; the same as ``height_above_ground(...) < threshold`` on them.

    The lowest point per cell is taken in the points' float32 (a minimum is exact in any
    precision), the difference in float64 as :func:`height_above_ground` takes it.
    """
    if z.size == 0:
        return np.zeros(0, bool)
    lowest = np.full(rows * cols, np.inf, z.dtype)
    np.minimum.at(lowest, roi_cell, z)
    ground = local_ground(lowest, rows, cols, cell_size, window_m)
    height = z.astype(np.float64)
    height -= ground.take(roi_cell)
    return height < threshold
