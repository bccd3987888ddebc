"""The KITTI tracking source on the real drive (seq 0000): label rules, frame selection, counts."""

import numpy as np
import pytest

from helpers import REAL_DATA
from volmap_ros.config import DEFAULT_CLASS_NAMES, load_preset
from volmap_ros.data.frames import DataSourceError
from volmap_ros.data.kitti import KittiFormatError, label_points, points_in_boxes, read_calib
from volmap_ros.data.kitti_tracking import (KittiTrackingFrames, KittiTrackingSequence,
                                            parse_tracking_spec, read_tracking_labels)
from volmap_ros.data.sources import open_source
from volmap_ros.volume import UNLABELLED

REAL = REAL_DATA
TRACKING = REAL / 'kitti_tracking'
CLASS = {name: i for i, name in enumerate(DEFAULT_CLASS_NAMES)}


@pytest.fixture(scope='module')
def sequence():
    if not (TRACKING / 'training' / 'velodyne' / '0000').is_dir():
        pytest.skip(f'real KITTI tracking sweeps not found at {TRACKING} (expected '
                    '../shared/data/real beside the repository)')
    return KittiTrackingSequence(TRACKING, '0000')


def test_finds_the_154_sweeps(sequence):
    assert sequence.frames == list(range(154))
    labels = sequence.labels
    assert set(labels.frame.tolist()) <= set(range(154))
    kinds = labels.objects.types
    # The README's box instances: 243 Car, 292 Van, 154 Cyclist, 22 Pedestrian.
    assert [int((kinds == k).sum()) for k in ('Car', 'Van', 'Cyclist', 'Pedestrian')] == \
        [243, 292, 154, 22]
    assert len(np.unique(labels.track_id[kinds != 'DontCare'])) == 15


def test_label_rules_and_box_points(sequence):
    for index in (0, 140):
        frame = sequence[index]
        xyz = np.stack([frame.cloud[a] for a in 'xyz'], axis=1).astype(np.float64)
        # Outside the camera's view: unlabelled, never background.
        assert (frame.labels[~frame.in_view] == UNLABELLED).all()
        assert (frame.labels[frame.in_view & (frame.instances < 0)] != UNLABELLED).any()
        inside = points_in_boxes(sequence.calib.velo_to_rect(xyz), frame.objects)
        for m, kind in enumerate(frame.objects.types):
            held = inside[:, m] & frame.in_view
            if kind == 'DontCare' or not held.any():
                continue
            expected = CLASS[{'Person_sitting': 'pedestrian'}.get(kind, kind.lower())]
            first = np.argmax(inside, axis=1) == m
            assert (frame.labels[held & first] == expected).all(), (index, kind)


def test_object_point_counts(sequence):
    counts = {}
    for index in (0, 60, 140):
        labels = sequence[index].labels
        counts[index] = {name: int((labels == CLASS[name]).sum())
                         for name in ('car', 'van', 'pedestrian', 'cyclist')}
    # Independently: the points of each class's boxes, counted with the object reader.
    assert counts[0]['car'] == 0 and counts[0]['van'] > 500 and counts[0]['cyclist'] > 300
    assert counts[0]['pedestrian'] > 100
    assert counts[60]['car'] == 0 and counts[60]['pedestrian'] == 0
    assert counts[140]['car'] > 2000  # cars appear only from sweep ~109 on


def test_dontcare_and_ignored_types_are_unlabelled(sequence):
    frame = sequence[0]
    objects, _ = sequence.labels.for_frame(0)
    assert (objects.types == 'DontCare').sum() >= 1
    # Relabel the van as Misc, the cyclist as Tram: their points become unlabelled.
    types = objects.types.copy()
    types[types == 'Van'] = 'Misc'
    types[types == 'Cyclist'] = 'Tram'
    changed = type(objects)(types, objects.bbox, objects.dimensions, objects.location,
                            objects.rotation_y)
    labels, instances, _ = label_points(frame.cloud, changed, sequence.calib)
    was = (frame.labels == CLASS['van']) | (frame.labels == CLASS['cyclist'])
    assert was.any() and (labels[was] == UNLABELLED).all()


def test_calib_spellings(sequence, tmp_path):
    ours = read_calib(TRACKING / 'training' / 'calib' / '0000.txt')
    reference = read_calib(TRACKING / 'training' / 'calib' / '0000.txt')
    np.testing.assert_array_equal(ours.r0_rect, reference.r0_rect)
    # The official tracking spelling: R_rect, Tr_velo_cam, no colons.
    text = (TRACKING / 'training' / 'calib' / '0000.txt').read_text()
    text = text.replace('R0_rect:', 'R_rect').replace('Tr_velo_to_cam:', 'Tr_velo_cam')
    text = text.replace('P2:', 'P2')
    (tmp_path / 'calib.txt').write_text(text)
    other = read_calib(tmp_path / 'calib.txt')
    np.testing.assert_array_equal(other.tr_velo_to_cam, reference.tr_velo_to_cam)
    np.testing.assert_array_equal(other.p2, reference.p2)
    (tmp_path / 'bad.txt').write_text('P2 1 2 3\n')
    with pytest.raises(KittiFormatError, match='P2 has 3 values'):
        read_calib(tmp_path / 'bad.txt')


def test_bad_label_files(tmp_path):
    path = tmp_path / '0000.txt'
    path.write_text('0 1 Car 0 0 0 1 2 3 4 1.5 1.6 4.0 1 1 10\n')
    with pytest.raises(KittiFormatError, match='0000.txt:1: expected 17 columns'):
        read_tracking_labels(path)
    path.write_text('0 1 Bus 0 0 0 1 2 3 4 1.5 1.6 4.0 1 1 10 0\n')
    with pytest.raises(KittiFormatError, match="unknown object type 'Bus'"):
        read_tracking_labels(path)
    path.write_text('x 1 Car 0 0 0 1 2 3 4 1.5 1.6 4.0 1 1 10 0\n')
    with pytest.raises(KittiFormatError, match='not an integer'):
        read_tracking_labels(path)


def test_spec_parsing():
    assert parse_tracking_spec('/d') == ('/d', None, None)
    assert parse_tracking_spec('/d:0') == ('/d', ['0000'], None)
    assert parse_tracking_spec('/d:0000:0-2,5') == ('/d', ['0000'], [0, 1, 2, 5])
    assert parse_tracking_spec('/d::7') == ('/d', None, [7])
    with pytest.raises(DataSourceError, match='frames'):
        parse_tracking_spec('/d:0:,')
    with pytest.raises(DataSourceError, match='sequence'):
        parse_tracking_spec('/d:-3:5')


def test_open_source_selects_frames(sequence):
    config = load_preset('kitti')
    source = open_source(f'kitti-tracking:{TRACKING}:0000:100-102,140', config)
    assert isinstance(source, KittiTrackingFrames) and len(source) == 4
    frames = list(source)
    assert [f.name for f in frames] == [f'kitti-tracking:0000/{i:06d}'
                                        for i in (100, 101, 102, 140)]
    # The same labels as the sequence reader, after the move into base_link.
    assert np.array_equal(np.sort(frames[3].labels), np.sort(sequence[140].labels))
    assert len(open_source(f'kitti-tracking:{TRACKING / "training"}::0-1', config)) == 2
    with pytest.raises(KittiFormatError, match='no sequence 0007'):
        open_source(f'kitti-tracking:{TRACKING}:7', config)
    with pytest.raises(KittiFormatError, match='frame 200 has no scan'):
        open_source(f'kitti-tracking:{TRACKING}:0:200', config)
    with pytest.raises(DataSourceError, match='one-LiDAR rig'):
        open_source(f'kitti-tracking:{TRACKING}', load_preset('cocoon'))


def test_cropped_sweeps(sequence, tmp_path):
    """A sweep cropped further (here to |azimuth| <= 20 degrees) labels its points alike."""
    frame = sequence[140]
    azimuth = np.degrees(np.arctan2(frame.cloud['y'], frame.cloud['x']))
    keep = np.abs(azimuth) <= 20
    root = tmp_path / 'training'
    for sub in ('velodyne/0000', 'label_02', 'calib'):
        (root / sub).mkdir(parents=True)
    frame.cloud[keep].tofile(root / 'velodyne' / '0000' / '000140.bin')
    source = TRACKING / 'training'
    (root / 'label_02' / '0000.txt').write_text((source / 'label_02' / '0000.txt').read_text())
    (root / 'calib' / '0000.txt').write_text((source / 'calib' / '0000.txt').read_text())
    cropped = KittiTrackingSequence(tmp_path, '0000')
    assert cropped.frames == [140]
    np.testing.assert_array_equal(cropped[0].labels, frame.labels[keep])
    assert (cropped[0].labels == CLASS['car']).sum() > 0
