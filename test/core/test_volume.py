"""The VolMap encoder on hand-placed points: right cell, right channel, max intensity."""

import numpy as np
import pytest

from volmap_ros.config import GridConfig
from volmap_ros.fusion import Points
from volmap_ros.volume import (cell_labels, labels_to_points, MIN_OCCUPIED_VALUE, OUTSIDE_ROI,
                               UNLABELLED, VolumeEncoder)


def points(xyz, intensity, ring, layers=4):
    n = len(xyz)
    return Points(np.asarray(xyz, np.float32), np.asarray(intensity, np.float32),
                  np.asarray(ring, np.uint16), np.zeros(n, np.uint8),
                  np.full(n, layers, np.uint16))


GRID = GridConfig()  # x [-30, 30], y [-20, 20], 0.4 m, 4 channels


def test_shape_and_hand_placed_cells():
    encoder = VolumeEncoder(GRID)
    p = points([[0.1, 0.1, 0.0], [0.3, 0.35, 1.0], [-29.9, -19.9, 0.0], [29.9, 19.9, 0.0],
                [30.0, 0.0, 0.0], [0.0, -20.01, 0.0]],
               [0.5, 0.9, 0.2, 0.3, 0.4, 0.4], [2, 2, 0, 3, 1, 1])
    encoded = encoder.encode(p)
    assert encoded.volume.shape == (4, 150, 100)
    row, col = 75, 50  # x = 0.1 -> (0.1 + 30) / 0.4 = 75.25; y = 0.1 -> 50.25
    assert encoded.cell_index[:2].tolist() == [row * 100 + col] * 2
    assert encoded.cell_index[2] == 0
    assert encoded.cell_index[3] == 149 * 100 + 99
    assert encoded.cell_index[4:].tolist() == [OUTSIDE_ROI, OUTSIDE_ROI]
    # Max of the two points in the same cell and channel.
    assert encoded.volume[2, row, col] == pytest.approx(0.9)
    assert encoded.volume[3, 149, 99] == pytest.approx(0.3)
    assert np.count_nonzero(encoded.volume) == 3
    assert encoded.occupied.sum() == 3


def test_intensity_normalised_and_zero_intensity_still_occupies():
    encoder = VolumeEncoder(GridConfig(intensity_max=255.0))
    encoded = encoder.encode(points([[1, 1, 0], [2, 2, 0]], [510.0, 0.0], [0, 1]))
    values = sorted(encoded.volume[encoded.volume > 0].tolist())
    assert values == pytest.approx([MIN_OCCUPIED_VALUE, 1.0])


def test_proportional_channel_binning_64_rings_to_10_channels():
    encoder = VolumeEncoder(GridConfig(channels=10))
    rings = np.arange(64)
    channel = encoder.channel(rings, np.full(64, 64))
    assert channel.min() == 0 and channel.max() == 9
    assert np.all(np.diff(channel) >= 0)
    assert np.bincount(channel).tolist() == [7, 6, 7, 6, 6, 7, 6, 7, 6, 6]
    # Identity when the rig has C layers.
    assert VolumeEncoder(GRID).channel(np.arange(4), np.full(4, 4)).tolist() == [0, 1, 2, 3]


def test_azimuth_field_of_view():
    encoder = VolumeEncoder(GridConfig(x_min=0.0, x_max=64.0, y_min=-22.4, y_max=22.4,
                                       channels=10, azimuth_fov_deg=90.0))
    idx = encoder.cell_index(np.array([[10, 9.9, 0], [10, 10.1, 0], [10, -9.9, 0], [-1, 0, 0]],
                                      np.float32))
    assert (idx[[0, 2]] >= 0).all()
    assert idx[[1, 3]].tolist() == [OUTSIDE_ROI, OUTSIDE_ROI]


def test_nan_points_are_outside_and_never_crash():
    encoder = VolumeEncoder(GRID)
    encoded = encoder.encode(points([[np.nan, 0, 0], [np.inf, 1, 0], [1, 1, 0]], [1, 1, 1],
                                    [0, 0, 0]))
    assert encoded.cell_index[:2].tolist() == [OUTSIDE_ROI, OUTSIDE_ROI]
    assert np.isfinite(encoded.volume).all()


def test_buffer_is_reset_between_frames_and_out_is_honoured():
    encoder = VolumeEncoder(GRID)
    encoder.encode(points([[1, 1, 0]], [1.0], [0]))
    second = encoder.encode(points([[5, 5, 0]], [0.5], [1]))
    assert np.count_nonzero(second.volume) == 1
    out = np.full(GRID.shape, 7.0, np.float32)
    encoder.encode(points([[5, 5, 0]], [0.5], [1]), out=out)
    assert np.count_nonzero(out) == 1


def test_cell_labels_majority_and_round_trip_to_points():
    cell = np.array([3, 3, 3, 7, 7, OUTSIDE_ROI, 9])
    labels = np.array([0, 1, 1, 0, 2, 1, UNLABELLED], np.uint8)
    per_cell = cell_labels(cell, labels, num_cells=10, num_classes=6)
    assert per_cell[3] == 1
    assert per_cell[7] == 2  # tie: the object wins over background
    assert per_cell[9] == UNLABELLED and per_cell[0] == UNLABELLED
    back = labels_to_points(per_cell, cell, UNLABELLED)
    assert back.tolist() == [1, 1, 1, 2, 2, UNLABELLED, UNLABELLED]


def _majority_written_plainly(cell, labels, num_cells, num_classes):
    """The vote one cell at a time: a bincount of its labelled points, the last maximum wins."""
    out = np.full(num_cells, UNLABELLED, np.uint8)
    for c in range(num_cells):
        votes = np.bincount(labels[(cell == c) & (labels < num_classes)], minlength=num_classes)
        if votes.any():
            out[c] = np.flatnonzero(votes == votes.max())[-1]
    return out


def test_cell_labels_is_the_majority_vote_on_random_frames():
    """Random frames (few classes, so ties are common): the vote of each cell, ties to the higher
    id, UNLABELLED and any label >= K without a vote, OUTSIDE_ROI points in no cell; the same
    whatever the order of the points or the integer type of the cell index."""
    rng = np.random.default_rng(7)
    ties = 0
    for _ in range(60):
        num_cells, k = int(rng.integers(1, 40)), int(rng.integers(1, 7))
        n = int(rng.integers(0, 300))
        cell = rng.integers(OUTSIDE_ROI, num_cells, n)
        labels = rng.integers(0, k + 2, n).astype(np.uint8)
        labels[rng.random(n) < 0.1] = UNLABELLED
        got = cell_labels(cell, labels, num_cells, k)
        assert got.dtype == np.uint8 and got.shape == (num_cells,)
        np.testing.assert_array_equal(got, _majority_written_plainly(cell, labels, num_cells, k))
        order = rng.permutation(n)
        np.testing.assert_array_equal(cell_labels(cell[order], labels[order], num_cells, k), got)
        np.testing.assert_array_equal(cell_labels(cell.astype(np.int32), labels, num_cells, k),
                                      got)
        for c in range(num_cells):
            votes = np.bincount(labels[(cell == c) & (labels < k)], minlength=k)
            ties += int(votes.any() and np.count_nonzero(votes == votes.max()) > 1)
    assert ties > 20  # the tie rule was exercised, not only clear majorities


def _reference_encode(grid, p):
    """The encoder written plainly: floor per point, arctan2 for the azimuth, an integer
    division per point for the channel, nan_to_num + clip, np.maximum.at."""
    x, y = p.xyz[:, 0], p.xyz[:, 1]
    c, h, w = grid.shape
    with np.errstate(invalid='ignore'):
        rows = np.floor((x - grid.x_min) / grid.cell_size)
        cols = np.floor((y - grid.y_min) / grid.cell_size)
        inside = (rows >= 0) & (rows < h) & (cols >= 0) & (cols < w)
        if grid.azimuth_fov_deg < 360.0:
            inside &= np.abs(np.arctan2(y, x)) <= np.deg2rad(grid.azimuth_fov_deg) / 2.0
    cell = np.where(inside, np.nan_to_num(rows) * w + np.nan_to_num(cols), -1).astype(np.int64)
    channel = np.minimum(p.ring.astype(np.int64) * c // np.maximum(p.layers.astype(np.int64),
                                                                   1), c - 1)
    value = np.clip(np.nan_to_num(p.intensity.astype(np.float32)
                                  * np.float32(1.0 / grid.intensity_max), nan=0.0),
                    MIN_OCCUPIED_VALUE, 1.0)
    volume = np.zeros(grid.shape, np.float32)
    np.maximum.at(volume.reshape(-1), (channel * h * w + cell)[inside], value[inside])
    return volume, cell


@pytest.mark.parametrize('fov', [90.0, 10.0, 200.0, 360.0])
def test_encode_matches_the_plain_reference(fov):
    """ROI by indices, the azimuth by two comparisons (arctan2 only near the edge), channels
    from a table, fmax/fmin, ROI-only back-projection and ground test: the same as the plain
    formulas, bit for bit, on random points crowded at the azimuth limit."""
    from volmap_ros.volume import height_above_ground, low_points, roi_to_points

    rng = np.random.default_rng(11)
    grid = GridConfig(x_min=-8.0, x_max=64.0, y_min=-22.4, y_max=22.4, channels=10,
                      azimuth_fov_deg=fov, intensity_max=255.0 if fov == 10.0 else 1.0)
    n = 6000
    xyz = rng.uniform([-8, -23, -2], [65, 23, 2], (n, 3)).astype(np.float32)
    half = np.deg2rad(fov) / 2 * (1 + rng.normal(0, 1e-6, n // 3)) * rng.choice([-1, 1], n // 3)
    reach = rng.uniform(0.1, 60, n // 3)
    xyz[:n // 3, 0], xyz[:n // 3, 1] = reach * np.cos(half), reach * np.sin(half)
    xyz[-4:] = [[0, 0, 0], [-0.0, 0, 0], [np.nan, 1, 0], [1, np.inf, 0]]
    intensity = (rng.random(n) * 300).astype(np.float32)
    intensity[:3] = [np.nan, np.inf, -np.inf]
    for layers in (np.full(n, 64, np.uint16), rng.choice([4, 64], n).astype(np.uint16)):
        ring = (rng.integers(0, 64, n) % layers).astype(np.uint16)
        p = Points(xyz, intensity, ring, np.zeros(n, np.uint8), layers)
        encoder = VolumeEncoder(grid)
        encoded = encoder.encode(p)
        volume, cell = _reference_encode(grid, p)
        np.testing.assert_array_equal(encoded.cell_index, cell)
        np.testing.assert_array_equal(encoded.volume, volume)
        np.testing.assert_array_equal(encoded.roi_index, np.flatnonzero(cell >= 0))
        np.testing.assert_array_equal(encoded.roi_cell, cell[cell >= 0])
        np.testing.assert_array_equal(encoded.occupied,
                                      np.isin(np.arange(encoder.num_cells), cell))
    values = rng.integers(0, 6, encoder.num_cells).astype(np.uint8)
    np.testing.assert_array_equal(
        roi_to_points(values, encoded.roi_index, encoded.roi_cell, n, UNLABELLED),
        labels_to_points(values, encoded.cell_index, UNLABELLED))
    height = height_above_ground(xyz, encoded.cell_index, encoder.rows, encoder.cols,
                                 grid.cell_size, 3.2)
    low = low_points(xyz[encoded.roi_index, 2], encoded.roi_cell, encoder.rows, encoder.cols,
                     grid.cell_size, 3.2, 0.25)
    np.testing.assert_array_equal(low, height[encoded.roi_index] < 0.25)


def test_sliding_min_by_doubling_is_the_direct_minimum():
    from volmap_ros.volume import sliding_min

    rng = np.random.default_rng(4)
    grid = rng.random((9, 13)).astype(np.float32)
    grid[rng.random(grid.shape) < 0.3] = np.inf
    padded = np.pad(grid, 6, constant_values=np.inf)
    for radius in range(6):
        direct = np.full_like(grid, np.inf)
        for dr in range(-radius, radius + 1):
            for dc in range(-radius, radius + 1):
                direct = np.minimum(direct, padded[6 + dr:6 + dr + 9, 6 + dc:6 + dc + 13])
        np.testing.assert_array_equal(sliding_min(grid, radius), direct)
