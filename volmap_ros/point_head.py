"""The point head's numpy side: what each ROI point knows itself, and the head's MLP per point.

VolMapNet paints every point with its 0.4 m cell's class; the point head (``PointHead`` in
:mod:`volmap_ros.model`) labels each point from its own geometry joined with the network's
features at its cell. Its first layer is split in two: the part over the cell's features is
a 1 x 1 convolution inside the network's graph (the engines return its output, the *cell term*
(H * W, hidden) float32, one row per cell), the part over the point's own features runs here or
in the compiled point stage (``kernels._point_head``), per point:

    hidden = relu(cell_term[cell] + point_features @ w_point)
    logits = b_out + hidden @ w_out

:func:`point_features` and :func:`evaluate_head` are the reference of that kernel: the same
float32 operations in the same order (each sum accumulated term by term, no BLAS), so that the
numpy and the numba stages give the same bytes; the torch head (training, the eager check) gives
the same labels up to float rounding. The confidence is the softmax probability of the label,
with ``exp`` as :func:`exp2_poly` (a polynomial both sides evaluate alike; relative error
~2e-7).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from volmap_ros.config import GridConfig
from volmap_ros.volume import GROUND_WINDOW_M, local_ground

POINT_FEATURES = ('offset_x', 'offset_y', 'height_above_ground', 'height_in_cell', 'range',
                  'intensity', 'ring', 'height')
"""The point's own inputs, in order: its offset from the cell's centre along x and y (in cell
units, [-0.5, 0.5)), its height above the local ground (the ground filter's: the lowest point
within GROUND_WINDOW_M) and above its cell's lowest point, its horizontal range from the
vehicle origin (/ RANGE_M), its normalised intensity (clipped to [0, 1]), its ring over the
sensor's top ring, and its z in the vehicle frame; heights are clipped to +-HEIGHT_CLIP_M."""

HEIGHT_CLIP_M = 8.0
RANGE_M = 50.0

LOG2E = np.float32(1.4426950408889634)
EXP2_COEFFICIENTS = tuple(np.float32(c) for c in (
    1.5353362e-4, 1.3398874e-3, 9.6182561e-3, 5.5503409e-2, 2.4022657e-1, 6.9314718e-1, 1.0))
"""2^f on [0, 1): Horner's coefficients, highest power first."""


@dataclass(frozen=True)
class HeadWeights:
    """The point head's per-point part as float32 arrays (what the kernel takes).

    Attributes:
        w_point: (P, hidden) weights of the point features in the first layer.
        w_out: (hidden, K) weights of the output layer.
        b_out: (K,) its bias.
    """

    w_point: np.ndarray
    w_out: np.ndarray
    b_out: np.ndarray

    @property
    def hidden(self) -> int:
        return int(self.w_out.shape[0])

    @property
    def num_classes(self) -> int:
        return int(self.w_out.shape[1])


def cell_ground(z: np.ndarray, roi_cell: np.ndarray, grid: GridConfig
                ) -> tuple[np.ndarray, np.ndarray]:
    """The ROI points' (M,) float32 z and (M,) cells -> the lowest z per cell (H * W,) float32
    (inf where empty) and the local ground (H * W,) float64, as the ground filter takes them."""
    lowest = np.full(grid.rows * grid.cols, np.inf, np.float32)
    np.minimum.at(lowest, roi_cell, z)
    return lowest, local_ground(lowest, grid.rows, grid.cols, grid.cell_size, GROUND_WINDOW_M)


def point_features(xyz: np.ndarray, intensity: np.ndarray, ring: np.ndarray,
                   layers: np.ndarray, roi_cell: np.ndarray, lowest: np.ndarray,
                   ground: np.ndarray, grid: GridConfig) -> np.ndarray:
    """The :data:`POINT_FEATURES` of M ROI points: (M, 3) float32 xyz, (M,) intensity, ring,
    layers and cells, the cells' lowest z (H * W,) and local ground (H * W,) -> (M, P) float32.
    """
    x, y, z = (np.asarray(xyz[:, axis], np.float32) for axis in range(3))
    inverse = np.float32(1.0 / grid.cell_size)
    out = np.empty((x.shape[0], len(POINT_FEATURES)), np.float32)
    for column, (value, origin) in enumerate(((x, grid.x_min), (y, grid.y_min))):
        t = (value - np.float32(origin)) * inverse
        out[:, column] = t - np.floor(t) - np.float32(0.5)
    clip = np.float32(HEIGHT_CLIP_M)
    above = z - ground.take(roi_cell).astype(np.float32)
    out[:, 2] = np.where(above < clip, above, clip)
    within = z - lowest.take(roi_cell)
    out[:, 3] = np.where(within < clip, within, clip)
    out[:, 4] = np.sqrt(x * x + y * y) * np.float32(1.0 / RANGE_M)
    value = np.asarray(intensity, np.float32) * np.float32(1.0 / grid.intensity_max)
    value = np.where(value > np.float32(0.0), value, np.float32(0.0))
    out[:, 5] = np.where(value < np.float32(1.0), value, np.float32(1.0))
    top = np.asarray(layers, np.float32) - np.float32(1.0)
    top = np.where(top > np.float32(1.0), top, np.float32(1.0))
    out[:, 6] = np.asarray(ring, np.float32) / top
    height = np.where(z < clip, z, clip)
    out[:, 7] = np.where(height > -clip, height, -clip)
    return out


def exp2_poly(t: np.ndarray) -> np.ndarray:
    """2^t, float32, for t in [-126, 0]: 2^floor(t) from the exponent bits times a polynomial
    in the fraction (the kernel's ``_exp2``, operation for operation)."""
    n = np.floor(t)
    fraction = t - n
    value = np.full_like(t, EXP2_COEFFICIENTS[0])
    for coefficient in EXP2_COEFFICIENTS[1:]:
        value = value * fraction + coefficient
    scale = ((n.astype(np.int32) + np.int32(127)) << np.int32(23)).view(np.float32)
    return value * scale


def evaluate_head(cell_term: np.ndarray, roi_cell: np.ndarray, features: np.ndarray,
                  weights: HeadWeights) -> tuple[np.ndarray, np.ndarray]:
    """The head on M points: (H * W, hidden) float32 cell term, (M,) cells, (M, P) features ->
    (M,) uint8 labels and (M,) float32 softmax probability of each."""
    hidden = cell_term.take(roi_cell, axis=0)
    for q in range(features.shape[1]):
        hidden = hidden + features[:, q:q + 1] * weights.w_point[q]
    hidden = np.where(hidden > np.float32(0.0), hidden, np.float32(0.0))
    logits = np.empty((features.shape[0], weights.num_classes), np.float32)
    for o in range(weights.num_classes):
        total = np.full(features.shape[0], weights.b_out[o], np.float32)
        for h in range(weights.hidden):
            total = total + hidden[:, h] * weights.w_out[h, o]
        logits[:, o] = total
    return labels_confidence(logits)


def labels_confidence(logits: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(M, K) float32 logits -> (M,) uint8 argmax (the first maximum) and the softmax
    probability of it, ``1 / sum(2^((l - max) log2 e))`` summed over the classes in order."""
    best = logits[:, 0].copy()
    label = np.zeros(logits.shape[0], np.uint8)
    for o in range(1, logits.shape[1]):
        better = logits[:, o] > best
        best = np.where(better, logits[:, o], best)
        label = np.where(better, np.uint8(o), label)
    total = np.zeros(logits.shape[0], np.float32)
    for o in range(logits.shape[1]):
        t = (logits[:, o] - best) * LOG2E
        total = total + exp2_poly(np.where(t > np.float32(-126.0), t, np.float32(-126.0)))
    return label.astype(np.uint8), np.float32(1.0) / total
