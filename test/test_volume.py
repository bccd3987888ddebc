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
