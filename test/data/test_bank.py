"""The object bank: instances cut from constructed and real frames, the file, ``volmap bank``."""

import math

import numpy as np
import pytest

from helpers import REAL_DATA
from volmap_ros.cli import main
from volmap_ros.config import load_preset
from volmap_ros.data.bank import (BankError, box_from_points, build_bank, cut_instances,
                                  ObjectBank)
from volmap_ros.data.kitti import points_in_boxes, read_velodyne
from volmap_ros.data.kitti_tracking import KittiTrackingSequence
from volmap_ros.fusion import Points
from volmap_ros.volume import UNLABELLED

KITTI = load_preset('kitti')
CLASS = {name: i for i, name in enumerate(KITTI.class_names)}
HEIGHT = KITTI.sensors[0].translation[2]
TRACKING = REAL_DATA / 'kitti_tracking'
SEMANTICKITTI = REAL_DATA / 'semantickitti' / 'sequences' / '00'


def constructed():
    """A frame of five instances (car 50 points, pedestrian 8, a background 'instance' 20, an
    unlabelled one 20, cyclist 30) among 100 background points; -> points, labels, instance,
    boxes, classes."""
    rng = np.random.default_rng(0)
    sizes = [50, 8, 20, 20, 30]
    classes = np.array([CLASS['car'], CLASS['pedestrian'], 0, UNLABELLED, CLASS['cyclist']])
    centres = np.array([[10.0, 2.0, 0.8], [8.0, -3.0, 0.9], [20.0, 0.0, 1.0], [25.0, 5.0, 1.0],
                        [15.0, -5.0, 0.9]])
    xyz = [rng.uniform(-0.4, 0.4, (n, 3)) + c for n, c in zip(sizes, centres)]
    xyz.append(np.column_stack([rng.uniform(5, 30, 100), rng.uniform(-10, 10, 100),
                                np.zeros(100)]))
    xyz = np.concatenate(xyz).astype(np.float32)
    instance = np.concatenate([np.full(n, i) for i, n in enumerate(sizes)] + [np.full(100, -1)])
    labels = np.where(instance >= 0, classes[np.maximum(instance, 0)], 0).astype(np.uint8)
    n = len(xyz)
    points = Points(xyz, rng.uniform(0, 1, n).astype(np.float32),
                    rng.integers(0, 64, n).astype(np.uint16), np.zeros(n, np.uint8),
                    np.full(n, 64, np.uint16))
    boxes = np.column_stack([centres, np.full((5, 3), 0.8), np.full(5, 0.3)])
    return points, labels, instance, boxes, classes


def test_a_constructed_frame_gives_its_instances_points_and_classes():
    points, labels, instance, boxes, classes = constructed()
    cut = cut_instances(points, labels, instance, KITTI, 10, boxes, classes,
                        [f'k{i}' for i in range(5)])
    # The pedestrian has too few points; background and unlabelled are never banked.
    assert cut.class_index.tolist() == [CLASS['car'], CLASS['cyclist']]
    assert cut.counts.tolist() == [50, 30]
    assert cut.key == ['k0', 'k4']
    car = np.flatnonzero(instance == 0)
    assert np.allclose(cut.xyz[:50], points.xyz[car] - [0, 0, HEIGHT])
    assert np.array_equal(cut.intensity[:50], points.intensity[car])
    assert np.array_equal(cut.ring[:50], points.ring[car])
    assert np.allclose(cut.box[0, :3], boxes[0, :3] - [0, 0, HEIGHT])
    bank = ObjectBank.from_cuts([(cut, 'constructed', 0)], KITTI.class_names, {})
    assert np.allclose(bank.range_m, np.hypot(boxes[[0, 4], 0], boxes[[0, 4], 1]))
    assert np.allclose(bank.azimuth, np.arctan2(boxes[[0, 4], 1], boxes[[0, 4], 0]))
    assert np.array_equal(bank.xyz[bank.points(1)], cut.xyz[50:])
    # Without classes, an instance takes its points' class.
    again = cut_instances(points, labels, instance, KITTI, 10, boxes)
    assert again.class_index.tolist() == [CLASS['car'], CLASS['cyclist']]


def test_a_box_from_points_is_oriented_along_them():
    rng = np.random.default_rng(1)
    yaw = math.radians(30)
    u, v, z = rng.uniform(-2, 2, 500), rng.uniform(-0.8, 0.8, 500), rng.uniform(0, 1.5, 500)
    xyz = np.column_stack([5 + math.cos(yaw) * u - math.sin(yaw) * v,
                           1 + math.sin(yaw) * u + math.cos(yaw) * v, z])
    box = box_from_points(xyz)
    assert abs(math.sin(box[6] - yaw)) < 0.05
    assert box[3] == pytest.approx(4.0, abs=0.1) and box[4] == pytest.approx(1.6, abs=0.1)
    assert box[:3] == pytest.approx([5, 1, 0.75], abs=0.1)


def test_the_file_round_trips_without_pickle(tmp_path):
    points, labels, instance, boxes, classes = constructed()
    cut = cut_instances(points, labels, instance, KITTI, 10, boxes, classes)
    bank = ObjectBank.from_cuts([(cut, 'constructed:0', 0)], KITTI.class_names,
                                {'specs': ['constructed']})
    path = tmp_path / 'bank.npz'
    bank.save(path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ['bank.npz']
    loaded = ObjectBank.load(path)
    for name in ('xyz', 'intensity', 'ring', 'offsets', 'sensor', 'class_index', 'box', 'count',
                 'frame', 'key', 'spec_index'):
        assert np.array_equal(getattr(loaded, name), getattr(bank, name)), name
    assert loaded.class_names == KITTI.class_names
    assert loaded.metadata['specs'] == ['constructed'] and loaded.metadata['version'] == 1


def test_a_missing_or_foreign_file_is_named(tmp_path):
    with pytest.raises(BankError, match='nope.npz'):
        ObjectBank.load(tmp_path / 'nope.npz')
    (tmp_path / 'text.npz').write_text('not a bank')
    with pytest.raises(BankError, match='text.npz'):
        ObjectBank.load(tmp_path / 'text.npz')
    np.savez(tmp_path / 'other.npz', xyz=np.zeros((0, 3)))
    with pytest.raises(BankError, match='no intensity array'):
        ObjectBank.load(tmp_path / 'other.npz')


def semantickitti_sequence(folder):
    """A SemanticKITTI sequence of one scan: two cars (instances 1 and 2), a person (3), road
    (instance 0); -> the folder."""
    rng = np.random.default_rng(2)
    parts = [(np.array([12.0, 3.0, -1.0]), 10, 1, 60), (np.array([20.0, -4.0, -1.0]), 10, 2, 40),
             (np.array([8.0, -1.0, -0.9]), 30, 3, 25), (np.array([15.0, 0.0, -1.73]), 40, 0, 200)]
    xyz, raw = [], []
    for centre, semantic, instance, n in parts:
        spread = [6.0, 6.0, 0.01] if semantic == 40 else [1.5, 0.7, 0.6]
        xyz.append(centre + rng.uniform(-1, 1, (n, 3)) * spread)
        raw.append(np.full(n, semantic | (instance << 16), np.uint32))
    (folder / 'velodyne').mkdir(parents=True)
    (folder / 'labels').mkdir()
    cloud = np.column_stack([np.concatenate(xyz), rng.uniform(0, 1, 325)]).astype('<f4')
    cloud.tofile(folder / 'velodyne' / '000000.bin')
    np.concatenate(raw).astype('<u4').tofile(folder / 'labels' / '000000.label')
    return folder


def test_semantickitti_instances_by_instance_id(tmp_path):
    folder = semantickitti_sequence(tmp_path / '00')
    bank = build_bank([f'semantickitti:{folder}'], KITTI, 10)
    assert sorted(zip(bank.class_index.tolist(), bank.count.tolist())) == \
        [(CLASS['car'], 40), (CLASS['car'], 60), (CLASS['pedestrian'], 25)]
    assert set(bank.key.tolist()) == {'000000#1', '000000#2', '000000#3'}
    assert (bank.frame == 'semantickitti:000000').all()


def test_volmap_bank_writes_one_file_and_prints_its_table(tmp_path, capsys):
    folder = semantickitti_sequence(tmp_path / '00')
    output = tmp_path / 'out' / 'bank.npz'
    assert main(['bank', '--preset', 'kitti', '--data', f'semantickitti:{folder}',
                 '--output', str(output), '--quiet']) == 0
    table = capsys.readouterr().out
    assert 'car' in table and 'pedestrian' in table and 'semantickitti 2' in table
    bank = ObjectBank.load(output)
    assert len(bank) == 3 and bank.metadata['specs'] == [f'semantickitti:{folder}']
    assert main(['bank', '--data', 'toy:1:1', '--output', str(output)]) == 2
    assert "'toy'" in capsys.readouterr().err
    assert main(['bank', '--data', f'semantickitti:{folder}', '--output', 'bank.txt']) == 2
    assert 'bank.txt' in capsys.readouterr().err


@pytest.fixture(scope='module')
def sequence():
    if not (TRACKING / 'training' / 'velodyne' / '0000').is_dir():
        pytest.skip(f'real KITTI tracking sweeps not found at {TRACKING} (expected '
                    '../shared/data/real beside the repository)')
    return KittiTrackingSequence(TRACKING, '0000', frames=[0, 1, 2])


def test_kitti_tracking_instances_are_the_label_files_boxes_with_enough_points(sequence):
    bank = build_bank([f'kitti-tracking:{TRACKING}::0-2'], KITTI, 10)
    expected = 0
    for frame in (0, 1, 2):
        cloud = read_velodyne(sequence.root / 'velodyne' / '0000' / f'{frame:06d}.bin')
        xyz = np.stack([cloud[a] for a in 'xyz'], axis=1).astype(np.float64)
        objects, tracks = sequence.labels.for_frame(frame)
        inside = points_in_boxes(sequence.calib.velo_to_rect(xyz), objects)
        kept = np.isin(objects.types, ['Car', 'Van', 'Truck', 'Pedestrian', 'Person_sitting',
                                       'Cyclist']) & (inside.sum(axis=0) >= 10)
        expected += int(kept.sum())
        mine = bank.frame == f'kitti-tracking:0000/{frame:06d}'
        assert sorted(bank.key[mine].tolist()) == sorted(f'0000#{t}' for t in tracks[kept])
        assert sorted(bank.count[mine].tolist()) == sorted(inside.sum(axis=0)[kept].tolist())
    assert len(bank) == expected > 0


def test_semantickitti_real_scan_holds_the_readmes_cars():
    if not (SEMANTICKITTI / 'labels' / '000000.label').is_file():
        pytest.skip(f'real SemanticKITTI scan not found at {SEMANTICKITTI} (expected '
                    '../shared/data/real beside the repository)')
    bank = build_bank([f'semantickitti:{SEMANTICKITTI}:0'], KITTI, 1)
    cars = bank.class_index == CLASS['car']
    # The README: 4,234 car points in 13 instances.
    assert int(cars.sum()) == 13 and int(bank.count[cars].sum()) == 4234
