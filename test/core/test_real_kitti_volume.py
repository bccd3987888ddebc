"""A real KITTI frame through the kitti preset: volume shape, ROI indexing, exact round trip."""

import numpy as np
import pytest

from helpers import REAL_DATA
from volmap_ros.config import load_preset
from volmap_ros.fusion import SensorFrontend
from volmap_ros.volume import labels_to_points, OUTSIDE_ROI, VolumeEncoder

REAL = REAL_DATA
VELODYNE = REAL / 'kitti_object' / 'training' / 'velodyne'


def kitti_scan(frame):
    path = VELODYNE / f'{frame}.bin'
    if not path.exists():
        pytest.skip(f'real KITTI data not found at {path} (expected ../shared/data/real beside '
                    'the repository)')
    raw = np.fromfile(path, np.float32).reshape(-1, 4)
    cloud = np.zeros(len(raw), [('x', '<f4'), ('y', '<f4'), ('z', '<f4'), ('intensity', '<f4')])
    for i, name in enumerate(('x', 'y', 'z', 'intensity')):
        cloud[name] = raw[:, i]
    return cloud


@pytest.mark.parametrize('frame', ['000000', '000001', '000002'])
def test_kitti_frame_volume_and_round_trip(frame):
    config = load_preset('kitti')
    cloud = kitti_scan(frame)
    points = SensorFrontend(config.sensors[0], 0).to_vehicle(cloud).points
    assert len(points) == len(cloud) > 100_000
    assert points.ring.max() > 50  # rings derived from elevation span the HDL-64E's layers

    encoder = VolumeEncoder(config.grid)
    encoded = encoder.encode(points)
    assert encoded.volume.shape == (10, 160, 112)
    assert encoded.volume.max() <= 1.0 and encoded.volume.min() >= 0.0

    # Independent ROI test in float64: x in [0, 64), y in [-22.4, 22.4), |azimuth| <= 45 deg.
    x = points.xyz[:, 0].astype(np.float64)
    y = points.xyz[:, 1].astype(np.float64)
    in_roi = ((x >= 0) & (x < 64) & (y >= -22.4) & (y < 22.4)
              & (np.abs(np.degrees(np.arctan2(y, x))) <= 45))
    indexed = encoded.cell_index != OUTSIDE_ROI
    boundary = (np.abs(np.abs(np.degrees(np.arctan2(y, x))) - 45) < 1e-4)
    np.testing.assert_array_equal(indexed[~boundary], in_roi[~boundary])
    assert indexed.sum() > 10_000

    # Each indexed point lies inside its cell's bounds.
    rows, cols = np.divmod(encoded.cell_index[indexed], 112)
    cell = config.grid.cell_size
    assert np.all(x[indexed] >= rows * cell - 1e-4)
    assert np.all(x[indexed] < (rows + 1) * cell + 1e-4)
    assert np.all(y[indexed] >= -22.4 + cols * cell - 1e-4)
    assert np.all(y[indexed] < -22.4 + (cols + 1) * cell + 1e-4)

    # Round trip points -> cells -> points: a unique id per cell comes back to every point.
    cell_ids = np.arange(160 * 112, dtype=np.int64)
    back = labels_to_points(cell_ids, encoded.cell_index, -1)
    np.testing.assert_array_equal(back[indexed], encoded.cell_index[indexed])
    assert (back[~indexed] == -1).all()
    # And every occupied cell of the volume holds at least one indexed point.
    occupied = encoded.volume.reshape(10, -1).max(axis=0) > 0
    np.testing.assert_array_equal(np.flatnonzero(occupied),
                                  np.unique(encoded.cell_index[indexed]))
