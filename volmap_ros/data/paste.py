"""Paste augmentation: instances from an object bank (:mod:`volmap_ros.data.bank`) placed into a
training scan, before the frame augmentation (:mod:`volmap_ros.data.augment`).

For each pasted instance, drawn by class (an object, i.e. a track, uniformly, then one of its
sweeps):

* **Where.** It turns about its sensor's vertical axis only (a new azimuth; the range and the
  elevation stay, so its ring pattern and density stay those the sensor gives at that range),
  to an azimuth inside the sensor's field of view and the rig's ROI (its whole footprint in the
  ROI). Its z moves so that the box bottom sits on the scan's own ground there (the median of
  the lowest point per 0.2 m cell of the cells near the footprint that lie on the local ground,
  the sliding minimum of the ground filter, :func:`volmap_ros.volume.local_ground`); a shift
  over ``max_shift_m`` or a footprint without ground cells near it rejects the place.
* **No overlap.** The footprint grown by ``margin_m`` must hold no scan point of an object
  class, none standing more than ``tall_m`` above the local ground (walls, poles, vegetation,
  objects the labels miss) and no earlier pasted box (a 0.2 m occupancy grid). ``tries``
  azimuths per instance, then it is given up.
* **Occlusion both ways.** Scan points inside a pasted box go (the bank's instance brings its
  own ground contact); then, per (sensor, ring, azimuth bin) as seen from the sensor, pasted
  points behind the nearest scan point are dropped (an instance left with fewer than
  ``min_points`` is not pasted at all), and scan points behind the nearest kept pasted point are
  removed.

Pasted points carry the instance's class, its intensity and ring; their sensor is the rig's
sensor of the bank's index (a multi-sensor rig takes only instances whose sensor index it has,
at that sensor's position; the other sensors do not see a pasted instance). The result keeps
the points sorted by sensor (:func:`volmap_ros.data.frames.sort_by_sensor`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
from typing import Mapping, Sequence

import numpy as np

from volmap_ros.config import VolMapConfig
from volmap_ros.data.bank import BankError, ObjectBank, sensor_origins
from volmap_ros.data.frames import LabelledFrame, sort_by_sensor
from volmap_ros.errors import VolmapError
from volmap_ros.fusion import Points
from volmap_ros.volume import local_ground, UNLABELLED

GRID_M = 0.2
"""Cell of the occupancy and ground grids (m); the ground's sliding minimum runs on 2x it."""

GROUND_WINDOW_M = 3.2
"""Window of the local ground (the geometric floor's ``ground_window_m``)."""


class PasteError(VolmapError, ValueError):
    """A paste option is malformed (a ``--paste`` entry, a class, the bank); names it."""


@dataclass(frozen=True)
class PasteOptions:
    """Paste augmentation of ``volmap train`` (off while ``counts`` is empty).

    Attributes:
        bank: the object bank file (``volmap bank --output``).
        counts: class name -> the most instances of it pasted into one scan.
        probability: the probability that a scan gets pastes at all.
        tries: azimuths tried per instance before it is given up.
        margin_m: the footprint grows by this for the overlap test.
        max_shift_m: the largest z shift onto the scan's ground; more rejects the place.
        tall_m: scan points higher than this above the local ground block a footprint.
        occlusion_bin_deg: azimuth bin of the occlusion test (at least the sensor's
            horizontal resolution).
        min_points: an instance left with fewer visible points is not pasted.
    """

    bank: str = ''
    counts: Mapping[str, int] = field(default_factory=dict)
    probability: float = 1.0
    tries: int = 4
    margin_m: float = 0.2
    max_shift_m: float = 0.3
    tall_m: float = 0.3
    occlusion_bin_deg: float = 0.2
    min_points: int = 5

    @property
    def enabled(self) -> bool:
        return bool(self.bank) and any(n > 0 for n in self.counts.values())


def parse_paste_counts(text: str, class_names: Sequence[str]) -> dict[str, int]:
    """``'pedestrian=6,cyclist=4'`` -> {'pedestrian': 6, 'cyclist': 4}; PasteError names a
    malformed entry, an unknown class or one that is not an object class."""
    objects = list(class_names[1:])
    counts: dict[str, int] = {}
    for entry in (e.strip() for e in text.split(',')):
        if not entry:
            continue
        name, sep, number = (part.strip() for part in entry.partition('='))
        if not sep or not name:
            raise PasteError(f'--paste {entry!r}: expected CLASS=N (e.g. pedestrian=6)')
        try:
            count = int(number)
        except ValueError:
            raise PasteError(f'--paste {entry!r}: {number!r} is not an integer') from None
        if count < 0:
            raise PasteError(f'--paste {entry!r}: the count must be >= 0')
        if name not in objects:
            raise PasteError(f'--paste {entry!r}: unknown class {name!r}; the object classes '
                             f'are {", ".join(objects)}')
        counts[name] = count
    if not counts:
        raise PasteError(f'--paste {text!r}: names no CLASS=N')
    return counts


@dataclass
class PasteResult:
    """A pasted frame and what went into it (K placed instances).

    Attributes:
        frame: the new frame (points sorted by sensor).
        boxes: (K, 7) float64 vehicle-frame boxes: centre xyz, length, width, height, yaw.
        classes: (K,) int64 class of each pasted box.
        instances: (K,) int64 bank index of each.
        pasted_points: points of the pasted instances kept after occlusion.
        removed_points: scan points removed (inside a pasted box or hidden by one).
    """

    frame: LabelledFrame
    boxes: np.ndarray
    classes: np.ndarray
    instances: np.ndarray
    pasted_points: int = 0
    removed_points: int = 0


class ScanGrid:
    """One scan's occupancy and ground over the rig's ROI (grown by 1 m), 0.2 m cells.

    ``blocked`` cells hold an object-class point or one standing more than ``tall_m`` above the
    local ground (pasted footprints are added as they are placed); ``lowest`` is the lowest z
    per cell (inf: empty) and ``ground_cell`` the cells whose lowest point is on the local
    ground.
    """

    def __init__(self, config: VolMapConfig, points: Points, labels: np.ndarray,
                 tall_m: float) -> None:
        g = config.grid
        pad = 1.0
        self.x0, self.y0 = g.x_min - pad, g.y_min - pad
        # Even counts: the ground's sliding minimum runs on 2 x 2 blocks.
        self.rows = 2 * int(math.ceil((g.x_max - g.x_min + 2 * pad) / (2 * GRID_M)))
        self.cols = 2 * int(math.ceil((g.y_max - g.y_min + 2 * pad) / (2 * GRID_M)))
        x, y, z = points.xyz[:, 0], points.xyz[:, 1], points.xyz[:, 2]
        inside = np.flatnonzero((x >= self.x0) & (x < self.x0 + self.rows * GRID_M)
                                & (y >= self.y0) & (y < self.y0 + self.cols * GRID_M))
        cell = ((x[inside] - self.x0) * (1 / GRID_M)).astype(np.int64)
        np.minimum(cell, self.rows - 1, out=cell)
        cell *= self.cols
        cell += np.minimum(((y[inside] - self.y0) * (1 / GRID_M)).astype(np.int64),
                           self.cols - 1)
        self.point_cell = np.full(len(points), -1, np.int64)
        self.point_cell[inside] = cell
        z = z[inside]
        lowest = np.full(self.rows * self.cols, np.inf, np.float32)
        np.minimum.at(lowest, cell, z)
        highest = np.full(self.rows * self.cols, -np.inf, np.float32)
        np.maximum.at(highest, cell, z)
        blocks = (self.rows // 2, 2, self.cols // 2, 2)  # fine cells in the coarse ones
        coarse = lowest.reshape(blocks).min(axis=(1, 3))
        ground = local_ground(coarse.reshape(-1), blocks[0], blocks[2], 2 * GRID_M,
                              GROUND_WINDOW_M).astype(np.float32).reshape(blocks[0], 1,
                                                                          blocks[2], 1)
        self.blocked = (highest.reshape(blocks) - ground > tall_m).reshape(-1)
        object_point = labels[inside]
        self.blocked[cell[(object_point > 0) & (object_point != UNLABELLED)]] = True
        self.lowest = lowest
        with np.errstate(invalid='ignore'):  # inf - inf in empty windows: not ground
            self.ground_cell = (lowest.reshape(blocks) - ground < tall_m).reshape(-1)
        self.box_of_cell = np.full(self.rows * self.cols, -1, np.int32)

    def blocked_at(self, x: float, y: float) -> bool:
        """Whether the cell of a vehicle-frame point (x, y) in the grid is blocked."""
        row, col = int((x - self.x0) / GRID_M), int((y - self.y0) / GRID_M)
        return bool(self.blocked[row * self.cols + col]) \
            if 0 <= row < self.rows and 0 <= col < self.cols else True

    def footprint(self, box: np.ndarray, margin: float) -> np.ndarray | None:
        """Flat cells whose centres lie in the box's footprint grown by ``margin``; None when
        it reaches out of the grid. ``box``: (7,) vehicle frame."""
        cx, cy, _, length, width, _, yaw = box
        half_l, half_w = length / 2 + margin, width / 2 + margin
        cos, sin = math.cos(yaw), math.sin(yaw)
        reach_x = abs(cos) * half_l + abs(sin) * half_w
        reach_y = abs(sin) * half_l + abs(cos) * half_w
        r0, r1 = (int(math.floor((cx - reach_x - self.x0) / GRID_M)),
                  int(math.floor((cx + reach_x - self.x0) / GRID_M)))
        c0, c1 = (int(math.floor((cy - reach_y - self.y0) / GRID_M)),
                  int(math.floor((cy + reach_y - self.y0) / GRID_M)))
        if r0 < 0 or c0 < 0 or r1 >= self.rows or c1 >= self.cols:
            return None
        rows = np.arange(r0, r1 + 1)
        cols = np.arange(c0, c1 + 1)
        dx = (self.x0 + (rows + 0.5) * GRID_M - cx)[:, None]
        dy = (self.y0 + (cols + 0.5) * GRID_M - cy)[None, :]
        inside = ((np.abs(cos * dx + sin * dy) <= half_l)
                  & (np.abs(-sin * dx + cos * dy) <= half_w))
        r, c = np.nonzero(inside)
        return (rows[r] * self.cols + cols[c]).astype(np.int64)

    def ground_near(self, box: np.ndarray, window: float) -> float | None:
        """The median lowest z of the ground cells within ``window`` of the box's footprint;
        None with fewer than three."""
        cx, cy, _, length, width, _, yaw = box
        reach = math.hypot(length, width) / 2 + window
        r0 = max(int((cx - reach - self.x0) / GRID_M), 0)
        r1 = min(int((cx + reach - self.x0) / GRID_M) + 1, self.rows)
        c0 = max(int((cy - reach - self.y0) / GRID_M), 0)
        c1 = min(int((cy + reach - self.y0) / GRID_M) + 1, self.cols)
        if r0 >= r1 or c0 >= c1:
            return None
        shape = (self.rows, self.cols)
        ground = self.ground_cell.reshape(shape)[r0:r1, c0:c1]
        if np.count_nonzero(ground) < 3:
            return None
        heights = self.lowest.reshape(shape)[r0:r1, c0:c1][ground]
        middle = len(heights) // 2
        return float(np.partition(heights, middle)[middle])  # the median (upper for even)


class PasteAugmentation:
    """Pastes bank instances into frames: ``paste(frame, rng)`` (see the module docstring).

    Args:
        bank: the object bank.
        config: the rig of the frames (its ROI, sensors and class names).
        options: counts per class and the placement rules; ``options.bank`` names the bank
            in errors.
    """

    def __init__(self, bank: ObjectBank, config: VolMapConfig, options: PasteOptions) -> None:
        self.config = config
        self.options = options
        self.bank = bank
        names = list(config.class_names)
        where = options.bank or 'the object bank'
        # The bank's class indices -> the rig's (by name; -1: not a class of the rig).
        self.class_map = np.array([names.index(n) if n in names else -1
                                   for n in bank.class_names] + [-1] * 256, np.int64)[:256]
        usable = bank.sensor < len(config.sensors)
        self.pools: list[tuple[int, list[np.ndarray]]] = []
        for name, count in options.counts.items():
            if name not in names[1:]:
                raise PasteError(f'--paste {name}={count}: unknown class {name!r}; the object '
                                 f'classes are {", ".join(names[1:])}')
            if count <= 0:
                continue
            mine = np.flatnonzero(usable & (self.class_map[bank.class_index] == names.index(name)))
            if mine.size == 0:
                raise PasteError(f'--paste {name}={count}: {where} holds no {name} instance '
                                 f'of a sensor of this rig')
            keys, inverse = np.unique(bank.key[mine], return_inverse=True)
            groups = [mine[inverse == k] for k in range(len(keys))]
            self.pools.append((count, groups))
        self.origin = sensor_origins(config).astype(np.float64)
        self.layers = np.array([s.layers for s in config.sensors], np.uint16)
        self.bin_rad = np.deg2rad([max(options.occlusion_bin_deg, s.horizontal_resolution_deg)
                                   for s in config.sensors])
        self.sectors = [self._sector(i) for i in range(len(config.sensors))]
        g = config.grid
        self._half_fov = math.radians(min(g.azimuth_fov_deg, 360.0)) / 2

    def _in_roi(self, x: float, y: float) -> bool:
        """Whether a vehicle-frame point lies in the rig's ROI (as
        :meth:`~volmap_ros.volume.VolumeEncoder.roi` decides, without its cells)."""
        g = self.config.grid
        return (g.x_min <= x < g.x_max and g.y_min <= y < g.y_max
                and (self._half_fov >= math.pi or abs(math.atan2(y, x)) <= self._half_fov))

    def _sector(self, sensor: int) -> tuple[float, float]:
        """(low, high) azimuth (rad, from the sensor) where its instances may go."""
        spec = self.config.sensors[sensor]
        if spec.horizontal_fov_deg < 360.0:
            yaw = math.radians(spec.rotation_rpy_deg[2])
            half = math.radians(spec.horizontal_fov_deg) / 2
            return yaw - half, yaw + half
        half = math.radians(min(self.config.grid.azimuth_fov_deg, 360.0)) / 2
        return -half, half

    def __call__(self, frame: LabelledFrame, rng: np.random.Generator) -> LabelledFrame:
        return self.paste(frame, rng).frame

    def paste(self, frame: LabelledFrame, rng: np.random.Generator) -> PasteResult:
        """``frame`` with bank instances pasted in (drawn from ``rng``)."""
        none = PasteResult(frame, np.zeros((0, 7)), np.zeros(0, np.int64), np.zeros(0, np.int64))
        if not self.pools or not len(frame) or rng.random() >= self.options.probability:
            return none
        grid = ScanGrid(self.config, frame.points, frame.labels, self.options.tall_m)
        placed: list[tuple[int, np.ndarray, float]] = []  # (bank index, box, rotation)
        for count, groups in self.pools:
            for _ in range(count):
                group = groups[int(rng.integers(len(groups)))]
                index = int(group[int(rng.integers(len(group)))])
                spot = self._place(index, grid, rng, len(placed))
                if spot is not None:
                    placed.append((index, *spot))
        if not placed:
            return none
        return self._compose(frame, grid, placed)

    def _place(self, index: int, grid: ScanGrid, rng: np.random.Generator, number: int
               ) -> tuple[np.ndarray, float] | None:
        """A free spot for bank instance ``index``: (its vehicle-frame box, the rotation about
        the sensor), marked in the grid; None after ``tries`` misses."""
        bank, options = self.bank, self.options
        sensor = int(bank.sensor[index])
        box = bank.box[index].astype(np.float64)
        distance = float(bank.range_m[index])
        half_diagonal = math.hypot(box[3], box[4]) / 2
        low, high = self.sectors[sensor]
        # Keep the whole footprint inside the sector: the centre that far from its edges.
        edge = math.asin(min(1.0, half_diagonal / max(distance, 1e-6)))
        low, high = low + edge, high - edge
        if low > high:
            return None
        origin = self.origin[sensor]
        for _ in range(options.tries):
            azimuth = float(rng.uniform(low, high))
            turn = azimuth - float(bank.azimuth[index])
            moved = box.copy()
            moved[0] = distance * math.cos(azimuth) + origin[0]
            moved[1] = distance * math.sin(azimuth) + origin[1]
            moved[2] += origin[2]
            moved[6] += turn
            if not all(self._in_roi(x, y) for x, y in _corners(moved)):
                continue
            if grid.blocked_at(moved[0], moved[1]):
                continue  # the centre's cell: the cheap test of most misses
            cells = grid.footprint(moved, options.margin_m)
            if cells is None or grid.blocked[cells].any():
                continue
            ground = grid.ground_near(moved, max(1.0, 0.1 * distance))
            if ground is None:
                continue
            shift = ground - (moved[2] - moved[5] / 2)
            if abs(shift) > options.max_shift_m:
                continue
            moved[2] += shift
            grid.blocked[cells] = True
            grid.box_of_cell[cells] = number
            return moved, turn
        return None

    def _compose(self, frame: LabelledFrame, grid: ScanGrid,
                 placed: list[tuple[int, np.ndarray, float]]) -> PasteResult:
        """The frame with the placed instances' points, occlusion applied both ways."""
        bank = self.bank
        boxes = np.array([box for _, box, _ in placed])
        parts_xyz, parts_index = [], []
        for number, (index, box, turn) in enumerate(placed):
            part = bank.points(index)
            cos, sin = math.cos(turn), math.sin(turn)
            xyz = bank.xyz[part].astype(np.float64)
            rotated = np.column_stack([cos * xyz[:, 0] - sin * xyz[:, 1],
                                       sin * xyz[:, 0] + cos * xyz[:, 1], xyz[:, 2]])
            # Sensor-relative -> vehicle frame, the box bottom moved onto the ground.
            sensor = int(bank.sensor[index])
            shift = box[2] - (bank.box[index, 2] + self.origin[sensor, 2])
            parts_xyz.append(rotated + self.origin[sensor] + [0.0, 0.0, shift])
            parts_index.append(np.full(part.stop - part.start, number, np.int64))
        owner = np.concatenate(parts_index)
        index_of = np.array([index for index, _, _ in placed], np.int64)
        source = np.concatenate([np.arange(bank.points(i).start, bank.points(i).stop)
                                 for i in index_of])
        sensor = bank.sensor[index_of][owner]
        pasted = Points(np.concatenate(parts_xyz).astype(np.float32),
                        bank.intensity[source].astype(np.float32),
                        np.minimum(bank.ring[source], self.layers[sensor] - 1).astype(np.uint16),
                        sensor.astype(np.uint8), self.layers[sensor])
        pasted_labels = self.class_map[bank.class_index[index_of]][owner].astype(np.uint8)
        scan = frame.points
        holder = _box_of_points(scan.xyz, grid.point_cell, grid.box_of_cell, boxes)
        keep_scan, keep_pasted, shown = self._occlude(scan, holder, pasted, owner, len(placed))
        removed = len(scan) - int(np.count_nonzero(keep_scan))
        kept = np.flatnonzero(keep_pasted)
        points = Points(*(np.concatenate([getattr(scan, f)[keep_scan], getattr(pasted, f)[kept]])
                          for f in ('xyz', 'intensity', 'ring', 'sensor', 'layers')))
        points, labels = sort_by_sensor(points, np.concatenate([frame.labels[keep_scan],
                                                                pasted_labels[kept]]))
        classes = self.class_map[bank.class_index[index_of]]
        return PasteResult(LabelledFrame(points, labels, frame.name), boxes[shown],
                           classes[shown], index_of[shown], len(kept), removed)

    def _columns(self, xyz: np.ndarray, sensor: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(n,) int64 azimuth bin and (n, 3) float32 offset of points (n, 3) from their
        sensors."""
        origin = self.origin[sensor] if len(self.origin) > 1 else self.origin[0]
        offset = xyz - origin.astype(np.float32)
        azimuth = np.arctan2(offset[:, 1], offset[:, 0])
        azimuth += np.float32(math.pi)
        azimuth /= self.bin_rad[sensor].astype(np.float32)
        return azimuth.astype(np.int64), offset

    def _occlude(self, scan: Points, holder: np.ndarray, pasted: Points, owner: np.ndarray,
                 count: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Occlusion both ways, per (sensor, ring, azimuth bin), given the pasted box that holds
        each scan point (``holder`` (N,), -1: none) and the instance of each pasted point
        (``owner`` (P,), of ``count``): scan points in a pasted box go; pasted points behind the
        nearest scan point of their bin are dropped; an instance left with fewer than
        ``min_points`` is dropped whole (its box keeps its scan points); then scan points
        behind the nearest kept pasted point go. -> (N,) scan points kept, (P,) pasted points
        kept, (count,) instances shown."""
        keep_scan = holder < 0
        pasted_column, pasted_offset = self._columns(pasted.xyz, pasted.sensor)
        pasted_key = (pasted.sensor.astype(np.int64) * 65536 + pasted.ring) * 65536 \
            + pasted_column
        pasted_range = np.sqrt(np.einsum('ij,ij->i', pasted_offset, pasted_offset))
        bins, pasted_bin = np.unique(pasted_key, return_inverse=True)
        # Only the scan points in a pasted instance's azimuth bins can share a bin with it.
        candidates = (np.flatnonzero(np.isin(scan.sensor, np.unique(pasted.sensor)))
                      if len(self.origin) > 1 else np.arange(len(scan)))
        column, offset = self._columns(scan.xyz[candidates], scan.sensor[candidates])
        used = np.zeros((len(self.origin), int(column.max(initial=0)) + 2), bool)
        used[pasted.sensor, np.minimum(pasted_column, used.shape[1] - 1)] = True
        near = np.flatnonzero(used[scan.sensor[candidates], column])
        candidates, column, offset = candidates[near], column[near], offset[near]
        scan_key = (scan.sensor[candidates].astype(np.int64) * 65536
                    + scan.ring[candidates]) * 65536 + column
        scan_range = np.sqrt(np.einsum('ij,ij->i', offset, offset))
        position = np.minimum(np.searchsorted(bins, scan_key), len(bins) - 1)
        shared = bins[position] == scan_key
        occluder = shared & keep_scan[candidates]
        nearest_scan = np.full(len(bins), np.inf, np.float32)
        np.minimum.at(nearest_scan, position[occluder], scan_range[occluder])
        keep_pasted = pasted_range <= nearest_scan[pasted_bin]
        shown = np.bincount(owner[keep_pasted], minlength=count) >= self.options.min_points
        keep_pasted &= shown[owner]
        keep_scan |= (holder >= 0) & ~shown[np.maximum(holder, 0)]
        nearest_pasted = np.full(len(bins), np.inf, np.float32)
        np.minimum.at(nearest_pasted, pasted_bin[keep_pasted], pasted_range[keep_pasted])
        hidden = shared & (scan_range > nearest_pasted[position])
        keep_scan[candidates[hidden]] = False
        return keep_scan, keep_pasted, shown


def _corners(box: np.ndarray) -> list[tuple[float, float]]:
    """(7,) box -> its four footprint corners (x, y)."""
    cx, cy, _, length, width, _, yaw = (float(v) for v in box)
    cos, sin = math.cos(yaw), math.sin(yaw)
    return [(cx + cos * u - sin * v, cy + sin * u + cos * v)
            for u, v in ((length / 2, width / 2), (length / 2, -width / 2),
                         (-length / 2, -width / 2), (-length / 2, width / 2))]


def _box_of_points(xyz: np.ndarray, point_cell: np.ndarray, box_of_cell: np.ndarray,
                   boxes: np.ndarray) -> np.ndarray:
    """(N,) int64: the pasted box (of K, (K, 7)) that holds each point, -1 for none; a point's
    candidate box is the one whose grown footprint holds its cell (footprints do not
    overlap)."""
    candidate = np.where(point_cell >= 0, box_of_cell[np.maximum(point_cell, 0)], -1)
    near = np.flatnonzero(candidate >= 0)
    holder = np.full(len(xyz), -1, np.int64)
    if near.size == 0:
        return holder
    box = boxes[candidate[near]]
    d = xyz[near].astype(np.float64) - box[:, :3]
    cos, sin = np.cos(box[:, 6]), np.sin(box[:, 6])
    inside = ((np.abs(cos * d[:, 0] + sin * d[:, 1]) <= box[:, 3] / 2)
              & (np.abs(-sin * d[:, 0] + cos * d[:, 1]) <= box[:, 4] / 2)
              & (np.abs(d[:, 2]) <= box[:, 5] / 2))
    holder[near[inside]] = candidate[near[inside]]
    return holder


def make_paste(options: PasteOptions, config: VolMapConfig) -> PasteAugmentation | None:
    """The paste transform of the options (None when off); PasteError names a missing bank
    or a class the bank lacks."""
    if not options.enabled:
        return None
    try:
        bank = ObjectBank.load(options.bank)
    except BankError as error:
        raise PasteError(f'--paste-bank {options.bank}: {error}') from None
    return PasteAugmentation(bank, config, options)
