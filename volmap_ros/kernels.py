"""The point stages as compiled kernels (numba): a pass or two each, the numpy stages' bytes.

Optional: ``pipeline.kernels`` (auto | numba | numpy) chooses; numpy (``fusion``, ``volume``,
``pipeline.output_points``) is the reference and the fallback. Nothing here imports numba at
import time: :func:`load` does, on first use, and compiles the kernels for fixed signatures
or loads them from numba's on-disk cache (``cache=True``: ``__pycache__`` beside this file, or
numba's user-wide cache, ``~/.cache/numba``, where that is not writable; ``NUMBA_CACHE_DIR``
overrides both). Array arguments are typed with any strides (strided field views of a
message, read-only and, for the cloud's fields, unaligned), and where the pipeline's arrays
are contiguous a second, contiguous version is compiled, which LLVM vectorises.

The kernels (no fastmath, so no contraction or reassociation: the float32 operations of the
numpy stage in the same order, bit for bit):

* ``_frontend`` (:meth:`SensorFrontend.to_vehicle`): the extrinsic (``Extrinsic.terms``),
  the intensity with its non-finite values zeroed, and the ring: from the ring field
  (clipped) or from the elevation by :class:`~volmap_ros.fusion.RingTable`'s table; the few
  points whose bin holds a layer boundary are listed and resolved by ``RingTable.exact``,
  the non-finite points counted and dropped by the numpy code. Clouds of 16- or 24-byte
  records with float32 x, y, z (intensity) on word boundaries (KITTI's x y z intensity, the
  Velodyne driver's) run it as ``_frontend_4`` / ``_frontend_6``: over the cloud's float32
  words with the record's stride a constant, which LLVM vectorises.
* ``_cells`` + ``_volume`` (:meth:`VolumeEncoder.encode`): the ROI rectangle and the azimuth
  by two comparisons, branch-free; then over the points inside, the channel (a table), the
  max per cell and channel, the occupancy, the ascending ROI indices and (for the ground
  filter) the lowest z per cell. The points in the azimuth test's 1e-5 band are listed and
  decided by numpy's arctan2 afterwards, as the numpy stage decides them.
* ``_ground`` (``volume.local_ground``) and ``_backproject`` (back-projection and the ground
  filter's height test, in float64, over the ROI points).
* ``_point_head`` (:mod:`volmap_ros.point_head`: the point features and the head's MLP per
  ROI point, blocks of HEAD_BLOCK points, then the ground filter's test).
* ``_output`` (``pipeline.output_points``): the 24-byte records as six uint32 words.

A call whose inputs the kernels do not cover (other dtypes, an azimuth field of view in
[180, 360) degrees) returns None and the caller runs the numpy stage.
"""

from __future__ import annotations

from dataclasses import dataclass
import logging
import time
from typing import Any, Callable

import numpy as np

from volmap_ros.config import KERNELS
from volmap_ros.errors import VolmapError
from volmap_ros.fusion import _field_as, Points, SensorFrontend
from volmap_ros.fusion import SensorTransformResult
from volmap_ros.point_head import (EXP2_COEFFICIENTS, HeadWeights, HEIGHT_CLIP_M, LOG2E,
                                   POINT_FEATURES, RANGE_M)
from volmap_ros.volume import EncodedVolume, MIN_OCCUPIED_VALUE, OUTSIDE_ROI, UNLABELLED
from volmap_ros.volume import VolumeEncoder

MODES = KERNELS
"""Values of ``pipeline.kernels``."""

BAND = -2
"""Cell index the volume kernel gives a point in the azimuth band (decided afterwards)."""

# The point head's constants, as globals the compiled kernel freezes (float32 like numpy's).
POINT_FEATURE_COUNT = len(POINT_FEATURES)
HEIGHT_CLIP = np.float32(HEIGHT_CLIP_M)
RANGE_SCALE = np.float32(1.0 / RANGE_M)
E0, E1, E2, E3, E4, E5, E6 = EXP2_COEFFICIENTS


class KernelsError(VolmapError, ValueError):
    """An unknown ``pipeline.kernels`` value."""


# --------------------------------------------------------------------------- kernels
# Plain Python, compiled by :func:`load` (numba.njit of these functions). Scalars are passed
# with the numpy dtype the numpy stage computes in (float32 constants for float32 points).

def _frontend(x, y, z, intensity, has_intensity, ring_in, ring_mode, ring_max, term_col,
              term_factor, term_n, translation, identity, table, shift, out_x, out_y, out_z,
              intensity_out, ring_out, exact_index):  # pragma: no cover - compiled
    """Sensor-frame (N,) x, y, z, intensity, ring -> vehicle-frame (N,) x, y, z, intensity and
    ring; lists the points whose ring bin is EXACT in ``exact_index``; returns (their count,
    the points with a non-finite coordinate). One loop per output, each free of branches on
    the options (one loop that tests them per point is not vectorised: 1.3 to 1.6 times
    slower on KITTI scans)."""
    n = x.shape[0]
    exact = 0
    nonfinite = 0
    t0, t1, t2 = translation[0], translation[1], translation[2]
    if identity:
        for i in range(n):
            a0 = x[i] + t0
            a1 = y[i] + t1
            a2 = z[i] + t2
            out_x[i] = a0
            out_y[i] = a1
            out_z[i] = a2
            nonfinite += not (np.isfinite(a0) & np.isfinite(a1) & np.isfinite(a2))
    else:
        for i in range(n):
            xi, yi, zi = x[i], y[i], z[i]
            a0 = a1 = a2 = np.float32(0.0)
            for axis in range(3):
                value = np.float32(0.0)
                for k in range(term_n[axis]):
                    column = term_col[axis, k]
                    v = xi if column == 0 else (yi if column == 1 else zi)
                    factor = term_factor[axis, k]
                    if factor != np.float32(1.0):
                        v = v * factor
                    value = v if k == 0 else value + v
                value = value + translation[axis]
                if axis == 0:
                    a0 = value
                elif axis == 1:
                    a1 = value
                else:
                    a2 = value
            out_x[i] = a0
            out_y[i] = a1
            out_z[i] = a2
            nonfinite += not (np.isfinite(a0) & np.isfinite(a1) & np.isfinite(a2))
    if has_intensity:
        for i in range(n):
            v = intensity[i]
            intensity_out[i] = v if np.isfinite(v) else np.float32(0.0)
    else:
        intensity_out[:] = np.float32(0.0)
    if ring_mode == 1:  # from the elevation: RingTable.__call__
        for i in range(n):
            xi, yi, zi = x[i], y[i], z[i]
            key = np.float32((np.abs(zi) * zi) / (xi * xi + yi * yi))
            ring = table[key.view(np.uint32) >> shift]
            ring_out[i] = ring
            if ring == np.uint16(0xFFFF):
                exact_index[exact] = i
                exact += 1
    elif ring_mode == 2:  # a uint16 ring field, clipped to the top layer
        for i in range(n):
            ring = ring_in[i]
            ring_out[i] = ring if ring < ring_max else ring_max
    else:
        ring_out[:] = np.uint16(0)
    return exact, nonfinite


def _frontend_4(words, ox, oy, oz, oi, has_intensity, ring_in, ring_mode, ring_max, term_col,
                term_factor, term_n, translation, identity, table, shift, out_x, out_y, out_z,
                intensity_out, ring_out, exact_index):  # pragma: no cover - compiled
    """:func:`_frontend` of 16-byte records: the float32 x, y, z, intensity at the word offsets
    ``ox`` .. ``oi`` of the (4 N,) float32 words of the cloud. :func:`_frontend` inlined, the
    stride a constant, LLVM vectorises the coordinate loop (interleaved loads; a stride known
    only at run time keeps it scalar: 0.31 -> 0.23 ms for a KITTI scan under AVX2)."""
    return _frontend_inlined(words[ox::4], words[oy::4], words[oz::4], words[oi::4],
                             has_intensity, ring_in, ring_mode, ring_max, term_col, term_factor,
                             term_n, translation, identity, table, shift, out_x, out_y, out_z,
                             intensity_out, ring_out, exact_index)


def _frontend_6(words, ox, oy, oz, oi, has_intensity, ring_in, ring_mode, ring_max, term_col,
                term_factor, term_n, translation, identity, table, shift, out_x, out_y, out_z,
                intensity_out, ring_out, exact_index):  # pragma: no cover - compiled
    """:func:`_frontend_4` of 24-byte records (the Velodyne driver's x y z intensity ring
    time)."""
    return _frontend_inlined(words[ox::6], words[oy::6], words[oz::6], words[oi::6],
                             has_intensity, ring_in, ring_mode, ring_max, term_col, term_factor,
                             term_n, translation, identity, table, shift, out_x, out_y, out_z,
                             intensity_out, ring_out, exact_index)


_frontend_inlined = _frontend
"""What the constant-stride frontends call: :func:`_compile` makes it ``_frontend`` inlined."""

WORD_STEPS = (4, 6)
"""Record sizes in float32 words with a constant-stride frontend (``_frontend_<step>``)."""


def _cells(x, y, x_min, y_min, size, rows, cols, limited, tan_high, tan_low, flat
           ):  # pragma: no cover - compiled
    """VolumeEncoder.roi's decision per point, branch-free (vectorised by LLVM): (N,) x, y ->
    ``flat`` (N,) the cell ``row * W + col``, OUTSIDE_ROI, or BAND (the azimuth's 1e-5 band,
    decided afterwards by numpy)."""
    row_limit = np.float32(rows)
    col_limit = np.float32(cols)
    for i in range(x.shape[0]):
        r = (x[i] - x_min) / size
        c = (y[i] - y_min) / size
        ok = (r >= 0) & (r < row_limit) & (c >= 0) & (c < col_limit)
        unsure = False
        if limited:
            side = np.abs(y[i])
            ok = ok & (side <= x[i] * tan_high)
            unsure = side >= x[i] * tan_low
        # Out-of-range casts of points that are not ok give values that are not taken. Via
        # int32 (the row and column fit): AVX2 converts float32 to int32 only, not to int64.
        cell = (np.int64(np.int32(r if ok else np.float32(0))) * cols
                + np.int64(np.int32(c if ok else np.float32(0))))
        flat[i] = (np.int64(BAND) if unsure else cell) if ok else np.int64(OUTSIDE_ROI)


def _volume(flat, z, ring, layers, intensity, cells, channels, offsets, common, scale, scaled,
            volume, occupied, lowest, want_lowest, index, cell_out, band):  # pragma: no cover
    """VolumeEncoder.encode after :func:`_cells`: the ROI points' ascending indices and cells
    into ``index``, ``cell_out``, the max per cell and channel into ``volume`` (C * H * W,),
    ``occupied`` and the lowest z (``lowest``) per cell; the BAND points into ``band``;
    returns (points in the ROI, points in the band). ``offsets`` (65536,): channel * H * W of
    each ring for points with ``common`` layers (no division; the formula for the others)."""
    m = 0
    unsure = 0
    for i in range(flat.shape[0]):
        cell = flat[i]
        if cell < 0:
            if cell == BAND:
                band[unsure] = i
                unsure += 1
            continue
        index[m] = i
        cell_out[m] = cell
        m += 1
        occupied[cell] = True
        if layers[i] == common:
            k = offsets[ring[i]] + cell
        else:
            count = np.int64(layers[i])
            channel = np.int64(ring[i]) * channels // (count if count > 1 else 1)
            if channel > channels - 1:
                channel = channels - 1
            k = channel * cells + cell
        v = intensity[i] * scale if scaled else intensity[i]
        v = v if v >= np.float32(MIN_OCCUPIED_VALUE) else np.float32(MIN_OCCUPIED_VALUE)
        v = v if v <= np.float32(1.0) else np.float32(1.0)
        if volume[k] < v:
            volume[k] = v
        if want_lowest:
            h = z[i]
            if h < lowest[cell] or h != h:  # np.minimum: a NaN comes in and stays
                lowest[cell] = h
    return m, unsure


def _compact(flat, index, cell):  # pragma: no cover - compiled
    """(N,) cell index -> the ascending (M,) indices of the points with a cell, and their
    cells; returns M."""
    m = 0
    for i in range(flat.shape[0]):
        if flat[i] >= 0:
            index[m] = i
            cell[m] = flat[i]
            m += 1
    return m


def _merge(index, cell, extra, extra_cell, out_index, out_cell):  # pragma: no cover
    """Two ascending (M,) and (K,) index lists with their cells -> one ascending (M + K,)."""
    i = j = 0
    for k in range(out_index.shape[0]):
        if j >= extra.shape[0] or (i < index.shape[0] and index[i] < extra[j]):
            out_index[k] = index[i]
            out_cell[k] = cell[i]
            i += 1
        else:
            out_index[k] = extra[j]
            out_cell[k] = extra_cell[j]
            j += 1


def _ground(lowest, rows, cols, radius, scratch, ground):  # pragma: no cover - compiled
    """volume.local_ground: the (H * W,) lowest z per cell -> ``ground`` (H * W,) float64, the
    minimum over the (2 r + 1)^2 cells around each (outside the grid: inf), NaN propagating
    as np.minimum does. Along the rows into ``scratch``, then along the columns; each step
    is a shifted minimum of two rows into a third (ping-pong buffers: an update in place
    would become a masked store, microcoded on AMD's AVX2), the row padded with inf (the
    minimum's identity) so that every step covers the whole row and LLVM vectorises it."""
    padded = np.full(cols + 2 * radius, np.inf, np.float32)
    row_a = np.empty(cols, np.float32)
    row_b = np.empty(cols, np.float32)
    for r in range(rows):
        row = r * cols
        for c in range(cols):
            padded[radius + c] = lowest[row + c]
            row_a[c] = lowest[row + c]
        for d in range(-radius, radius + 1):
            if d == 0:
                continue
            source = padded[radius + d:radius + d + cols]
            for c in range(cols):
                v, m = source[c], row_a[c]
                row_b[c] = v if (v < m) | (v != v) else m
            row_a, row_b = row_b, row_a
        for c in range(cols):
            scratch[row + c] = row_a[c]
    out_a = np.empty(cols, np.float64)
    out_b = np.empty(cols, np.float64)
    for r in range(rows):
        for c in range(cols):
            out_a[c] = np.float64(scratch[r * cols + c])
        for d in range(-radius, radius + 1):
            if d == 0 or r + d < 0 or r + d >= rows:
                continue
            source = scratch[(r + d) * cols:(r + d + 1) * cols]
            for c in range(cols):
                v, m = np.float64(source[c]), out_a[c]
                out_b[c] = v if (v < m) | (v != v) else m
            out_a, out_b = out_b, out_a
        out = ground[r * cols:(r + 1) * cols]
        for c in range(cols):
            out[c] = out_a[c]


def _backproject(index, cell, classes, confidence, want_ground, ground, threshold, z, labels,
                 confidence_out):  # pragma: no cover - compiled
    """Over the (M,) ROI points and their cells: label and confidence from the cell, and with
    ``want_ground`` label 0 where ``float64(z) - ground[cell] < threshold``; the (N,) outputs
    come filled with UNLABELLED and 0."""
    for j in range(index.shape[0]):
        i = index[j]
        c = cell[j]
        label = classes[c]
        if want_ground and np.float64(z[i]) - ground[c] < threshold:
            label = np.uint8(0)
        labels[i] = label
        confidence_out[i] = confidence[c]


HEAD_BLOCK = 64
"""Points per block of the point head's kernel: its features, hidden layer and logits are
(rows, HEAD_BLOCK) arrays, so that each step is one loop over the block's points, which LLVM
vectorises (a loop over the 16 hidden units or the classes of one point does not)."""

HEAD_HIDDEN = 16
"""The hidden width the kernel is compiled for (the default ``PointHead``); another width runs
the numpy stage."""


def _point_head(index, cell, x, y, z, intensity, ring, layers, lowest, ground, cell_term,
                w_point, w_out, b_out, x_min, y_min, inverse, intensity_scale, want_ground,
                threshold, labels, confidence_out):  # pragma: no cover - compiled
    """The point head over the (M,) ROI points: point_head.point_features, then
    point_head.evaluate_head (the same float32 operations in the same order, exp included),
    then the ground filter's test as in ``_backproject``; the (N,) outputs come filled with
    UNLABELLED and 0. Per block, the gathers come first (scalar: the point's inputs and its
    cell's, the cell term transposed), then every step as one loop over the block's points
    (vectorised), then the scatter of label and confidence."""
    hidden = HEAD_HIDDEN  # a constant: LLVM unrolls the loops over it (twice as fast)
    classes = w_out.shape[1]
    block = HEAD_BLOCK
    gathered = np.empty((POINT_FEATURE_COUNT, block), np.float32)  # x y z i ring top low
    cell_ground = np.empty(block, np.float64)
    features = np.empty((POINT_FEATURE_COUNT, block), np.float32)
    acc = np.empty((hidden, block), np.float32)
    logits = np.empty((classes, block), np.float32)
    best = np.empty(block, np.float32)
    label = np.empty(block, np.uint8)
    total = np.empty(block, np.float32)
    clip = np.float32(HEIGHT_CLIP)
    touched = np.float32(0.0)
    m = index.shape[0]
    for start in range(0, m, block):
        count = min(block, m - start)
        # The next block's cell-term rows, touched now: a loop of independent loads that the
        # core runs many ahead (a cold row costs a miss; the gathers below run fewer ahead).
        for j in range(start + block, min(start + 2 * block, m)):
            touched += cell_term[cell[j], 0]
        for j in range(count):
            i = index[start + j]
            c = cell[start + j]
            gathered[0, j] = x[i]
            gathered[1, j] = y[i]
            gathered[2, j] = z[i]
            gathered[3, j] = intensity[i]
            gathered[4, j] = np.float32(ring[i])
            gathered[5, j] = np.float32(layers[i])
            gathered[6, j] = lowest[c]
            cell_ground[j] = ground[c]
            for h in range(hidden):
                acc[h, j] = cell_term[c, h]
        for j in range(count):
            xi, yi, zi = gathered[0, j], gathered[1, j], gathered[2, j]
            t = (xi - x_min) * inverse
            features[0, j] = t - np.floor(t) - np.float32(0.5)
            t = (yi - y_min) * inverse
            features[1, j] = t - np.floor(t) - np.float32(0.5)
            v = zi - np.float32(cell_ground[j])
            features[2, j] = v if v < clip else clip
            v = zi - gathered[6, j]
            features[3, j] = v if v < clip else clip
            features[4, j] = np.sqrt(xi * xi + yi * yi) * np.float32(RANGE_SCALE)
            v = gathered[3, j] * intensity_scale
            v = v if v > np.float32(0.0) else np.float32(0.0)
            features[5, j] = v if v < np.float32(1.0) else np.float32(1.0)
            top = gathered[5, j] - np.float32(1.0)
            top = top if top > np.float32(1.0) else np.float32(1.0)
            features[6, j] = gathered[4, j] / top
            v = zi if zi < clip else clip
            features[7, j] = v if v > -clip else -clip
        for h in range(hidden):
            for j in range(count):
                a = acc[h, j]
                for q in range(POINT_FEATURE_COUNT):
                    a = a + features[q, j] * w_point[q, h]
                acc[h, j] = a if a > np.float32(0.0) else np.float32(0.0)
        for o in range(classes):
            for j in range(count):
                a = b_out[o]
                for h in range(hidden):
                    a = a + acc[h, j] * w_out[h, o]
                logits[o, j] = a
        for j in range(count):
            best[j] = logits[0, j]
            label[j] = 0
            total[j] = np.float32(0.0)
        for o in range(1, classes):
            for j in range(count):
                v = logits[o, j]
                better = v > best[j]
                best[j] = v if better else best[j]
                label[j] = np.uint8(o) if better else label[j]
        for o in range(classes):
            for j in range(count):
                t = (logits[o, j] - best[j]) * LOG2E
                t = t if t > np.float32(-126.0) else np.float32(-126.0)
                n = np.floor(t)
                f = t - n
                v = E0
                v = v * f + E1
                v = v * f + E2
                v = v * f + E3
                v = v * f + E4
                v = v * f + E5
                v = v * f + E6
                total[j] = total[j] + v * np.int32((np.int32(n) + np.int32(127))
                                                   << np.int32(23)).view(np.float32)
        for j in range(count):
            low = want_ground & (np.float64(gathered[2, j]) - cell_ground[j] < threshold)
            label[j] = np.uint8(0) if low else label[j]
            total[j] = np.float32(1.0) / total[j]
        for j in range(count):
            i = index[start + j]
            labels[i] = label[j]
            confidence_out[i] = total[j]
    return touched  # kept: what the touch loop computed must be used


def _output(x, y, z, intensity, labels, confidence, sensor, ring, words
            ):  # pragma: no cover - compiled
    """The 24-byte OUTPUT_DTYPE records (little-endian) as (6 N,) uint32 words: x, y, z,
    intensity, confidence, then label | sensor << 8 | ring << 16; the float32 columns come as
    their uint32 bit patterns (views)."""
    for i in range(x.shape[0]):
        b = 6 * i
        words[b] = x[i]
        words[b + 1] = y[i]
        words[b + 2] = z[i]
        words[b + 3] = intensity[i]
        words[b + 4] = confidence[i]
        words[b + 5] = (np.uint32(labels[i]) | (np.uint32(sensor[i]) << np.uint32(8))
                        | (np.uint32(ring[i]) << np.uint32(16)))


# Array arguments: ``A`` (any strides) for the inputs that may be strided views, ``C`` for
# those the wrappers allocate; a kernel with an ``@`` type has a second, all-contiguous
# version (each ``@`` as ``[::1]``), which numba picks for contiguous inputs.
_WORDS_SIGNATURE = ('UniTuple(int64, 2)(float32[::1], int64, int64, int64, int64, '
                    'boolean, uint16[:], int64, uint16, int64[:, ::1], float32[:, ::1], '
                    'int64[::1], float32[::1], boolean, uint16[::1], uint32, float32[::1], '
                    'float32[::1], float32[::1], float32[::1], uint16[::1], int64[::1])')
"""The constant-stride frontends: (W,) float32 words of the cloud, the word offsets of x, y,
z and intensity, then :func:`_frontend`'s arguments after ``intensity``."""
_SIGNATURES = {
    '_frontend': 'UniTuple(int64, 2)(float32[:], float32[:], float32[:], float32[:], boolean, '
                 'uint16[:], int64, uint16, int64[:, ::1], float32[:, ::1], int64[::1], '
                 'float32[::1], boolean, uint16[::1], uint32, float32[::1], float32[::1], '
                 'float32[::1], float32[::1], uint16[::1], int64[::1])',
    '_frontend_4': _WORDS_SIGNATURE,
    '_frontend_6': _WORDS_SIGNATURE,
    '_cells': 'void(float32[@], float32[@], float32, float32, float32, int64, int64, boolean, '
              'float32, float32, int64[::1])',
    '_volume': 'UniTuple(int64, 2)(int64[::1], float32[@], uint16[@], uint16[@], float32[@], '
               'int64, int64, int64[::1], int64, float32, boolean, float32[::1], boolean[::1], '
               'float32[::1], '
               'boolean, int64[::1], int64[::1], int64[::1])',
    '_compact': 'int64(int64[::1], int64[::1], int64[::1])',
    '_merge': 'void(int64[::1], int64[::1], int64[::1], int64[::1], int64[::1], int64[::1])',
    '_ground': 'void(float32[::1], int64, int64, int64, float32[::1], float64[::1])',
    '_backproject': 'void(int64[::1], int64[::1], uint8[::1], float32[::1], boolean, '
                    'float64[::1], float64, float32[@], uint8[::1], float32[::1])',
    '_point_head': 'float32(int64[::1], int64[::1], float32[:], float32[:], float32[:], '
                   'float32[::1], uint16[::1], uint16[::1], float32[::1], float64[::1], '
                   'float32[:, ::1], float32[:, ::1], float32[:, ::1], float32[::1], float32, '
                   'float32, float32, float32, boolean, float64, uint8[::1], float32[::1])',
    '_output': 'void(uint32[@], uint32[@], uint32[@], uint32[@], uint8[@], uint32[@], '
               'uint8[@], uint16[@], uint32[::1])',
}


# --------------------------------------------------------------------------- wrappers

def _f32(array: np.ndarray) -> bool:
    return array.dtype == np.float32 and array.flags.aligned


class Kernels:
    """The compiled kernels and the wrappers that run a stage with them (or return None)."""

    def __init__(self, compiled: dict[str, Callable[..., Any]], load_s: float) -> None:
        self._k = compiled
        self.load_s = load_s
        """Seconds :func:`load` took (numba import and compile or cache load)."""
        self.record_words = not _targets_avx512()
        """Whether the frontend runs the constant-stride kernels where the layout allows:
        faster where numba compiles for AVX2 (0.31 -> 0.23 ms for a KITTI scan), slower with
        AVX-512, whose gathers vectorise the any-stride kernel (0.32 -> 0.35 ms)."""

    # ----------------------------------------------------------- frontend

    def to_vehicle(self, frontend: SensorFrontend, cloud: np.ndarray
                   ) -> SensorTransformResult | None:
        """:meth:`SensorFrontend.to_vehicle` in one pass; None where not covered."""
        names = cloud.dtype.names or ()
        if not all(axis in names for axis in 'xyz'):
            return None  # the numpy stage raises the error
        cloud = cloud.reshape(-1)
        n = cloud.shape[0]
        x, y, z = (_field_as(cloud, axis, np.float32) for axis in 'xyz')
        has_intensity = 'intensity' in names
        intensity = _field_as(cloud, 'intensity', np.float32) if has_intensity else x
        if not all(a.dtype == np.float32 for a in (x, y, z, intensity)):
            return None
        ring_in = _EMPTY_U16
        top = max(frontend.sensor.layers - 1, 0)
        if 'ring' in names:
            ring_in = _field_as(cloud, 'ring', None)
            if ring_in.dtype != np.uint16:
                return None
            mode = 2
        else:
            mode = 1 if frontend.rings.layers >= 2 else 0
        table = frontend.rings.table if mode == 1 else _EMPTY_U16
        col, factor, count, identity = _terms(frontend)
        out = np.empty((3, n), np.float32)
        intensity_out = np.empty(n, np.float32)
        ring = np.empty(n, np.uint16)
        exact_index = np.empty(n if mode == 1 else 0, np.int64)  # pages touched: the few used
        rest = (has_intensity, ring_in, mode, np.uint16(top), col, factor, count,
                frontend.extrinsic.translation32, identity, table,
                np.uint32(frontend.rings.SHIFT), out[0], out[1], out[2], intensity_out, ring,
                exact_index)
        words = _record_words(cloud, has_intensity) if self.record_words else None
        if words is None:
            exact, nonfinite = self._k['_frontend'](x, y, z, intensity, *rest)
        else:
            exact, nonfinite = self._k[f'_frontend_{words[1]}'](words[0], *words[2], *rest)
        if exact:
            index = exact_index[:exact]
            ring[index] = frontend.rings.exact(x[index], y[index], z[index])
        dropped = 0
        if nonfinite:
            finite = np.isfinite(out).all(axis=0)
            dropped = int(n - np.count_nonzero(finite))
            keep = np.flatnonzero(finite)
            out = np.ascontiguousarray(out[:, keep])
            intensity_out, ring = intensity_out[keep], ring[keep]
            n -= dropped
        points = Points(xyz=out.T, intensity=intensity_out, ring=ring,
                        sensor=np.full(n, frontend.index, np.uint8),
                        layers=np.full(n, frontend.sensor.layers, np.uint16))
        return SensorTransformResult(points, dropped)

    # ----------------------------------------------------------- volume

    def encode(self, encoder: VolumeEncoder, points: Points, want_lowest: bool = False
               ) -> tuple[EncodedVolume, np.ndarray | None] | None:
        """:meth:`VolumeEncoder.encode` (into its buffer) in one pass, and with
        ``want_lowest`` the (H * W,) float32 lowest z per cell (inf where empty) that
        :func:`~volmap_ros.volume.low_points` takes; None where not covered."""
        g = encoder.grid
        xyz = points.xyz
        fov = g.azimuth_fov_deg
        if not (_f32(xyz) and _f32(points.intensity) and points.ring.dtype == np.uint16
                and points.layers.dtype == np.uint16 and (fov < 180.0 or fov >= 360.0)):
            return None
        n = len(points)
        volume = encoder._buffer
        volume.fill(0.0)
        flat = np.empty(n, np.int64)
        occupied = np.zeros(encoder.num_cells, bool)
        lowest = np.full(encoder.num_cells if want_lowest else 0, np.inf, np.float32)
        index = np.empty(n, np.int64)  # np.empty: only the M pages used are touched
        cell = np.empty(n, np.int64)
        band = np.empty(n, np.int64)
        tangent = np.tan(encoder._half_fov)
        scale = np.float32(1.0 / g.intensity_max)
        x, y = xyz[:, 0], xyz[:, 1]
        self._k['_cells'](x, y, np.float32(g.x_min), np.float32(g.y_min),
                          np.float32(g.cell_size), encoder.rows, encoder.cols, fov < 180.0,
                          np.float32(tangent * (1.0 + 1e-5)), np.float32(tangent * (1.0 - 1e-5)),
                          flat)
        layers = points.layers
        common = int(layers[0]) if n else 0  # the table for the first point's layer count
        m, unsure = self._k['_volume'](
            flat, xyz[:, 2], points.ring, layers, points.intensity, encoder.num_cells,
            encoder.channels, encoder._channel_table(common, encoder.num_cells), common, scale,
            scale != 1.0, volume.reshape(-1), occupied, lowest, want_lowest, index, cell, band)
        if unsure:  # numpy's decision, then the points it keeps, as the numpy stage adds them
            band = band[:unsure]
            keep = ~(np.abs(np.arctan2(y[band], x[band])) > encoder._half_fov)
            flat[band[~keep]] = OUTSIDE_ROI
            kept = band[keep]
            if kept.size:  # the cells as VolumeEncoder.roi computes them
                rows = (x[kept] - g.x_min) / g.cell_size
                cols = (y[kept] - g.y_min) / g.cell_size
                kept_cell = rows.astype(np.int64) * encoder.cols + cols.astype(np.int64)
                self._add(encoder, points.select(kept), kept_cell, volume, occupied, lowest,
                          want_lowest)
                flat[kept] = kept_cell
                merged = np.empty(m + kept.size, np.int64), np.empty(m + kept.size, np.int64)
                self._k['_merge'](index[:m], cell[:m], kept, kept_cell, *merged)
                return (EncodedVolume(volume, flat, occupied, *merged),
                        lowest if want_lowest else None)
        encoded = EncodedVolume(volume, flat, occupied, index[:m], cell[:m])
        return encoded, (lowest if want_lowest else None)

    @staticmethod
    def _add(encoder: VolumeEncoder, points: Points, cell: np.ndarray, volume: np.ndarray,
             occupied: np.ndarray, lowest: np.ndarray, want_lowest: bool) -> None:
        """The numpy stage's contribution of a few points (all in the ROI, cells ``cell``)."""
        target = encoder.channel(points.ring, points.layers) * encoder.num_cells + cell
        np.maximum.at(volume.reshape(-1), target,
                      encoder.normalised_intensity(points.intensity))
        occupied[cell] = True
        if want_lowest:
            np.minimum.at(lowest, cell, points.xyz[:, 2])

    # ----------------------------------------------------------- back-projection

    def ground(self, encoder: VolumeEncoder, lowest: np.ndarray, window_m: float
               ) -> np.ndarray:
        """:func:`~volmap_ros.volume.local_ground` of the (H * W,) lowest z per cell ->
        (H * W,) float64."""
        radius = max(int(round(window_m / encoder.grid.cell_size / 2)), 0)
        ground = np.empty(encoder.num_cells, np.float64)
        self._k['_ground'](lowest, encoder.rows, encoder.cols, radius,
                           np.empty(encoder.num_cells, np.float32), ground)
        return ground

    def backproject(self, encoded: EncodedVolume, cell_classes: np.ndarray,
                    cell_confidence: np.ndarray, z: np.ndarray, ground: np.ndarray | None,
                    threshold: float) -> tuple[np.ndarray, np.ndarray] | None:
        """(N,) labels and confidence from the (H * W,) cell classes and confidences, with
        the ground filter where ``ground`` ((H * W,) float64 local ground) is given; None
        where not covered."""
        if not (cell_classes.dtype == np.uint8 and cell_confidence.dtype == np.float32
                and _f32(z) and cell_classes.flags.c_contiguous
                and cell_confidence.flags.c_contiguous):
            return None
        n = encoded.cell_index.shape[0]
        labels = np.full(n, UNLABELLED, np.uint8)
        confidence = np.zeros(n, np.float32)
        self._k['_backproject'](encoded.roi_index, encoded.roi_cell, cell_classes,
                                cell_confidence, ground is not None,
                                _EMPTY_F64 if ground is None else ground, float(threshold), z,
                                labels, confidence)
        return labels, confidence

    def point_head(self, encoded: EncodedVolume, points: Points, lowest: np.ndarray,
                   ground: np.ndarray, cell_term: np.ndarray, weights: HeadWeights,
                   grid: Any, threshold: float) -> tuple[np.ndarray, np.ndarray] | None:
        """(N,) labels and confidence from the point head (:mod:`volmap_ros.point_head`):
        the (H * W,) lowest z and local ground per cell, the engine's (H * W, hidden) cell
        term and the head's weights; the ground filter too where ``threshold`` > 0. None
        where not covered."""
        xyz = points.xyz
        if not (_f32(xyz) and _f32(points.intensity) and points.ring.dtype == np.uint16
                and points.layers.dtype == np.uint16 and cell_term.dtype == np.float32
                and cell_term.ndim == 2 and cell_term.flags.c_contiguous
                and lowest.dtype == np.float32 and ground.dtype == np.float64
                and cell_term.shape[1] == weights.hidden == HEAD_HIDDEN
                and weights.w_point.shape[0] == POINT_FEATURE_COUNT):
            return None
        n = encoded.cell_index.shape[0]
        labels = np.full(n, UNLABELLED, np.uint8)
        confidence = np.zeros(n, np.float32)
        intensity = np.ascontiguousarray(points.intensity)
        self._k['_point_head'](
            encoded.roi_index, encoded.roi_cell, xyz[:, 0], xyz[:, 1], xyz[:, 2], intensity,
            np.ascontiguousarray(points.ring), np.ascontiguousarray(points.layers), lowest,
            ground, cell_term, weights.w_point, weights.w_out, weights.b_out,
            np.float32(grid.x_min), np.float32(grid.y_min), np.float32(1.0 / grid.cell_size),
            np.float32(1.0 / grid.intensity_max), threshold > 0, float(threshold), labels,
            confidence)
        return labels, confidence

    # ----------------------------------------------------------- output

    def output_points(self, points: Points, labels: np.ndarray, confidence: np.ndarray,
                      out: np.ndarray) -> bool:
        """Writes the OUTPUT_DTYPE records into ``out`` (N,) (a zero-filled
        ``cloud_buffer``); False (nothing written) where not covered."""
        xyz = points.xyz
        columns = (xyz[:, 0], xyz[:, 1], xyz[:, 2], points.intensity, confidence)
        if not (all(_f32(c) for c in columns) and labels.dtype == np.uint8
                and points.sensor.dtype == np.uint8 and points.ring.dtype == np.uint16
                and out.dtype.itemsize == 24 and out.flags.c_contiguous):
            return False
        if out.size:
            bits = [c.view(np.uint32) for c in columns]  # the same itemsize: any strides
            self._k['_output'](*bits[:4], labels, bits[4], points.sensor, points.ring,
                               out.view(np.uint32))
        return True


_EMPTY_U16 = np.zeros(1, np.uint16)
_EMPTY_F64 = np.zeros(1, np.float64)


def _targets_avx512() -> bool:
    """Whether numba compiles for a CPU with AVX-512 (``NUMBA_CPU_FEATURES``, else the
    host's)."""
    from numba.core import config
    features = config.CPU_FEATURES
    if features is None:
        import llvmlite.binding
        features = llvmlite.binding.get_host_cpu_features().flatten()
    return '+avx512f' in features.split(',')


def _record_words(cloud: np.ndarray, has_intensity: bool
                  ) -> tuple[np.ndarray, int, tuple[int, ...]] | None:
    """A (N,) cloud of records of WORD_STEPS float32 words, with float32 x, y, z (intensity)
    on word boundaries, as ((N * step,) float32 words over its memory, step, the four fields'
    word offsets; x's for a missing intensity); None for any other layout."""
    step = cloud.dtype.itemsize // 4
    if cloud.dtype.itemsize % 4 or step not in WORD_STEPS or not cloud.flags.c_contiguous:
        return None
    offsets = []
    for name in ('x', 'y', 'z', 'intensity' if has_intensity else 'x'):
        dtype, offset = cloud.dtype.fields[name][:2]
        if dtype != np.float32 or offset % 4:
            return None
        offsets.append(offset // 4)
    words = cloud.view(np.float32)
    return (words, step, tuple(offsets)) if words.flags.aligned else None


def _terms(frontend: SensorFrontend) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool]:
    """The extrinsic's per-axis (column, float32 factor) terms as (3, 3) arrays, their counts,
    and whether the rotation is the identity; cached on the frontend."""
    cached = frontend.__dict__.get('_kernel_terms')
    if cached is None:
        terms = frontend.extrinsic.terms
        col = np.zeros((3, 3), np.int64)
        factor = np.ones((3, 3), np.float32)
        count = np.array([len(t) for t in terms], np.int64)
        for axis, axis_terms in enumerate(terms):
            for k, (column, value) in enumerate(axis_terms):
                col[axis, k], factor[axis, k] = column, value
        identity = all(len(t) == 1 and t[0] == (axis, 1.0) for axis, t in enumerate(terms))
        cached = frontend.__dict__['_kernel_terms'] = (col, factor, count, identity)
    return cached


# --------------------------------------------------------------------------- loading

@dataclass(frozen=True)
class KernelChoice:
    """What ``pipeline.kernels`` resolved to.

    Attributes:
        kernels: the loaded kernels, None for the numpy stages.
        name: ``numba`` or ``numpy``.
        message: one line for the log: what runs and why.
        level: ``logging.INFO`` or ``logging.WARNING`` (numba asked for, not importable).
    """

    kernels: Kernels | None
    name: str
    message: str
    level: int


_LOADED: dict[str, Kernels | Exception] = {}


_INPUTS = {'_frontend': (0, 1, 2, 3, 5), '_frontend_4': (0, 6), '_frontend_6': (0, 6),
           '_cells': (0, 1), '_volume': (1, 2, 3, 4),
           '_backproject': (2, 3, 7), '_point_head': tuple(range(14)),
           '_output': (0, 1, 2, 3, 4, 5, 6, 7)}
"""Array arguments typed read-only (a message's buffer, an engine's output may be): numba
takes writable arrays for them too."""
_UNALIGNED = ('_frontend', '_frontend_4', '_frontend_6')
"""Kernels whose read-only arrays may be unaligned: the fields of a cloud whose point_step or
offsets are not multiples of 4 (the simulator's 22-byte points)."""


def _compile() -> dict[str, Callable[..., Any]]:
    import numba  # noqa: F401 - lazily, here only (0.2-1 s)
    from numba import njit
    from numba.core.sigutils import normalize_signature
    from numba.core.types import Array
    # _frontend as the constant-stride entry points inline it (numba's IR inlining: the
    # stride becomes a constant that LLVM sees).
    globals()['_frontend_inlined'] = njit(inline='always', nogil=True, error_model='numpy')(
        _frontend)
    compiled = {}
    for name, signature in _SIGNATURES.items():
        versions: list[Any] = [signature.replace('@', ':')]
        if '@' in signature:
            versions.append(signature.replace('@', '::1'))
        if name in _INPUTS:  # the first (any layout) version: read-only inputs; a second
            typed = versions[1:]  # (contiguous, writable) is an exact match for the pipeline's
            for version in versions[:1]:
                args, result = normalize_signature(version)
                args = tuple(Array(a.dtype, a.ndim, a.layout, readonly=True,
                                   aligned=name not in _UNALIGNED)
                             if i in _INPUTS[name] else a for i, a in enumerate(args))
                typed.insert(0, result(*args))
            versions = typed
        compiled[name] = njit(versions, cache=True, nogil=True, error_model='numpy')(
            globals()[name])
    return compiled


def load() -> Kernels:
    """The compiled kernels (numba imported, compiled or loaded from the cache on the first
    call of the process); raises ImportError when numba is not importable or cannot compile
    them (remembered: the process does not try again)."""
    found = _LOADED.get('kernels')
    if isinstance(found, Kernels):
        return found
    if isinstance(found, Exception):
        raise ImportError(str(found)) from found
    start = time.perf_counter()
    try:
        compiled = _compile()
    except ImportError as exc:
        _LOADED['kernels'] = exc
        raise
    except Exception as exc:  # noqa: BLE001 - e.g. a numba too old for a kernel: numpy then
        _LOADED['kernels'] = ImportError(f'numba could not compile the kernels: {exc!r}')
        raise _LOADED['kernels'] from exc
    kernels = _LOADED['kernels'] = Kernels(compiled, time.perf_counter() - start)
    return kernels


def select(mode: str) -> KernelChoice:
    """``pipeline.kernels`` -> the kernels to run: ``auto`` numba if it imports (else numpy,
    an info line), ``numba`` (a warning line when it does not import), ``numpy``."""
    if mode not in MODES:
        raise KernelsError(f'pipeline.kernels: must be one of {" | ".join(MODES)}, got '
                           f'{mode!r}')
    if mode == 'numpy':
        return KernelChoice(None, 'numpy', 'point stages: numpy (pipeline.kernels: numpy)',
                            logging.INFO)
    try:
        kernels = load()
    except ImportError as exc:
        level = logging.WARNING if mode == 'numba' else logging.INFO
        return KernelChoice(None, 'numpy', f'point stages: numpy (pipeline.kernels: {mode}; '
                            f'numba does not import: {exc})', level)
    import numba
    return KernelChoice(kernels, 'numba', f'point stages: numba {numba.__version__} kernels '
                        f'(pipeline.kernels: {mode}; loaded in {kernels.load_s:.2f} s)',
                        logging.INFO)
