"""The KITTI object loader on the real frames: box labels, camera view, per-box point counts."""

import numpy as np
import pytest

from helpers import REAL_DATA
from volmap_ros.config import DEFAULT_CLASS_NAMES
from volmap_ros.data.kitti import (box_corners_rect, KittiFormatError, KittiObjectDataset,
                                   points_in_boxes, read_objects)
from volmap_ros.data.semantickitti import read_semantickitti
from volmap_ros.volume import UNLABELLED

REAL = REAL_DATA
KITTI = REAL / 'kitti_object' / 'training'
SEMANTICKITTI = REAL / 'semantickitti' / 'sequences' / '00'


@pytest.fixture(scope='module')
def dataset():
    if not (KITTI / 'velodyne').is_dir():
        pytest.skip(f'real KITTI object frames not found at {KITTI} (expected '
                    '../shared/data/real beside the repository)')
    return KittiObjectDataset(KITTI)


@pytest.fixture(scope='module')
def frames(dataset):
    return [dataset[i] for i in range(len(dataset))]


def test_finds_the_three_frames(dataset):
    assert dataset.frame_ids == ['000000', '000001', '000002']
    assert KittiObjectDataset(KITTI.parent).frame_ids == dataset.frame_ids  # parent folder too


def test_object_points_lie_inside_their_box(frames):
    for frame in frames:
        labelled_object = (frame.labels != 0) & (frame.labels != UNLABELLED)
        assert (frame.instances[labelled_object] >= 0).all()
        # Independent check in the Velodyne frame: each box's corners give its axes.
        xyz = np.stack([frame.cloud[a] for a in 'xyz'], axis=1).astype(np.float64)
        for m in np.unique(frame.instances[frame.instances >= 0]):
            corners = frame.boxes_velo[m]
            origin = corners[0]
            axes = np.stack([corners[3] - origin, corners[1] - origin, corners[4] - origin])
            lengths = np.linalg.norm(axes, axis=1)
            local = (xyz[frame.instances == m] - origin) @ (axes / lengths[:, None]).T
            assert (local >= -1e-6).all() and (local <= lengths + 1e-6).all(), frame.frame_id
            kind = frame.objects.types[m]
            expected = (UNLABELLED if kind in ('Misc', 'Tram') else DEFAULT_CLASS_NAMES.index(
                {'Person_sitting': 'pedestrian'}.get(kind, kind.lower())))
            assert (frame.labels[frame.instances == m] == expected).all()


def test_outside_the_camera_view_is_unlabelled(frames):
    for frame in frames:
        x, y = frame.cloud['x'], frame.cloud['y']
        azimuth = np.degrees(np.arctan2(y, x))
        assert (frame.labels[~frame.in_view] == UNLABELLED).all()
        assert (frame.instances[~frame.in_view] == -1).all()
        # The camera sees about 80 degrees ahead: nothing behind or far to the side is in view.
        assert not frame.in_view[(x < 0) | (np.abs(azimuth) > 50)].any()
        ahead = (x > 5) & (np.abs(azimuth) < 30) & (frame.cloud['z'] > -1.5)
        assert frame.in_view[ahead].mean() > 0.95
        # Most in-view points are background (labelled 0), not unknown.
        assert (frame.labels[frame.in_view] == 0).mean() > 0.9


def test_per_box_point_counts_are_plausible(frames):
    counts = {(f.frame_id, f.objects.types[m]): int((f.instances == m).sum())
              for f in frames for m in range(len(f.objects))}
    # 000000: one pedestrian 8 m ahead, about 376 points (the data README's figure).
    assert 300 <= counts[('000000', 'Pedestrian')] <= 450
    # 000002: a car 34 m ahead gets a few dozen points, the Misc object 8.5 m ahead many more.
    assert 20 <= counts[('000002', 'Car')] <= 200
    assert counts[('000002', 'Misc')] > 500
    # 000001: distant objects (45-70 m) get few points but some; DontCare has no 3D box.
    for kind in ('Truck', 'Car', 'Cyclist'):
        assert 1 <= counts[('000001', kind)] <= 300
    assert counts[('000001', 'DontCare')] == 0
    # Ignored types (Misc) are unlabelled, not background.
    misc = frames[2].instances == list(frames[2].objects.types).index('Misc')
    assert (frames[2].labels[misc] == UNLABELLED).all()


def test_corners_and_inside_test_agree(frames):
    frame = frames[0]
    corners = box_corners_rect(frame.objects)  # (M, 8, 3)
    centre = corners[0].mean(axis=0, keepdims=True)
    assert points_in_boxes(centre, frame.objects)[0, 0]
    far = centre + np.array([[0.0, 0.0, 10.0]])
    assert not points_in_boxes(far, frame.objects)[0, 0]


def test_malformed_label_names_the_line(tmp_path):
    bad = tmp_path / 'bad.txt'
    bad.write_text('Car 0 0 0 1 2 3\n')
    with pytest.raises(KittiFormatError, match=r'bad.txt:1: expected 15 columns'):
        read_objects(bad)
    bad.write_text('Boat 0 0 0 1 2 3 4 1 1 1 0 0 5 0\n')
    with pytest.raises(KittiFormatError, match='Boat'):
        read_objects(bad)


def test_semantickitti_mapping():
    scan = SEMANTICKITTI / 'velodyne' / '000000.bin'
    if not scan.exists():
        pytest.skip(f'real SemanticKITTI scan not found at {scan}')
    cloud, labels = read_semantickitti(scan, SEMANTICKITTI / 'labels' / '000000.label')
    assert len(cloud) == len(labels) == 124_668
    assert (labels == DEFAULT_CLASS_NAMES.index('car')).sum() == 4234
    # Unlabelled (2184), outliers (4) and the moving motorcyclist (88) are ignored.
    assert (labels == UNLABELLED).sum() == 2184 + 4 + 88


def test_squeezeseg_frames():
    path = REAL / 'squeezeseg' / '2011_09_26_0001_0000000010.npy'
    if not path.exists():
        pytest.skip(f'real SqueezeSeg frames not found at {path}')
    from volmap_ros.data.squeezeseg import read_squeezeseg
    cloud, labels = read_squeezeseg(path)
    assert len(cloud) == 28_500
    assert (labels == DEFAULT_CLASS_NAMES.index('car')).sum() == 1858
    assert set(np.unique(labels)) <= {0, 1, 4, 5}
    assert cloud['x'].max() > 20 and cloud['intensity'].max() <= 1.0
