"""Paste augmentation: placement on the scan's ground, no overlap, occlusion both ways, the same
seed the same scan, off by default, and the errors that name the bad value."""

import dataclasses
import math

import numpy as np
import pytest

from volmap_ros.cli import main
from volmap_ros.config import load_preset
from volmap_ros.data.bank import cut_instances, ObjectBank
from volmap_ros.data.dataset import VolumeDataset
from volmap_ros.data.frames import LabelledFrame
from volmap_ros.data.paste import (make_paste, parse_paste_counts, PasteAugmentation,
                                   PasteError, PasteOptions)
from volmap_ros.fusion import Points
from volmap_ros.learning.training import TrainOptions

KITTI = load_preset('kitti')
CLASS = {name: i for i, name in enumerate(KITTI.class_names)}
SENSOR = np.array(KITTI.sensors[0].translation)
ELEVATIONS = np.deg2rad(KITTI.sensors[0].vertical_angles_deg)


def narrow(config, fov_deg):
    """The rig with an ROI of +-fov/2: pastes go to azimuths within it."""
    return dataclasses.replace(config, grid=dataclasses.replace(config.grid,
                                                                azimuth_fov_deg=fov_deg))


def cast(boxes, ground=0.0, half_fov_deg=30.0, step_deg=0.2):
    """A scan of the kitti rig's sensor: each (ring, azimuth) ray's first hit on the ground
    plane z = ``ground`` or on an axis-aligned box (x0, x1, y0, y1, z0, z1, class);
    -> (LabelledFrame, (N,) int64 box of each point, -1 for the ground)."""
    azimuth = np.deg2rad(np.arange(-half_fov_deg, half_fov_deg, step_deg) + step_deg / 2)
    ring, column = np.meshgrid(np.arange(len(ELEVATIONS)), np.arange(len(azimuth)),
                               indexing='ij')
    ring, column = ring.ravel(), column.ravel()
    elevation = ELEVATIONS[ring]
    direction = np.column_stack([np.cos(elevation) * np.cos(azimuth[column]),
                                 np.cos(elevation) * np.sin(azimuth[column]),
                                 np.sin(elevation)])
    with np.errstate(divide='ignore', invalid='ignore'):
        distance = np.where(direction[:, 2] < 0, (ground - SENSOR[2]) / direction[:, 2], np.inf)
        hit = np.full(len(ring), -1)
        for index, box in enumerate(boxes):
            low = (np.array(box[0:6:2]) - SENSOR) / direction
            high = (np.array(box[1:6:2]) - SENSOR) / direction
            enter = np.nanmax(np.minimum(low, high), axis=1)
            leave = np.nanmin(np.maximum(low, high), axis=1)
            closer = (enter <= leave) & (enter > 0) & (enter < distance)
            distance[closer], hit[closer] = enter[closer], index
    seen = np.isfinite(distance) & (distance < 80)
    xyz = (SENSOR + direction * distance[:, None])[seen].astype(np.float32)
    hit = hit[seen]
    labels = np.array([box[6] for box in boxes] + [0], np.uint8)[hit]
    n = len(xyz)
    points = Points(xyz, np.full(n, 0.3, np.float32), ring[seen].astype(np.uint16),
                    np.zeros(n, np.uint8), np.full(n, 64, np.uint16))
    return LabelledFrame(points, labels, 'cast'), hit


def box7(box, grow=0.02):
    """An axis-aligned (x0, x1, y0, y1, z0, z1) box -> (7,) centre, size (grown by ``grow``:
    the cast points lie on the surface), yaw 0."""
    x0, x1, y0, y1, z0, z1 = box[:6]
    return np.array([(x0 + x1) / 2, (y0 + y1) / 2, (z0 + z1) / 2, x1 - x0 + grow,
                     y1 - y0 + grow, z1 - z0 + grow, 0])


PEDESTRIAN = (9.7, 10.3, -0.4, 0.4, 0.0, 1.75, CLASS['pedestrian'])
CAR = (14.0, 18.0, -0.9, 0.9, 0.0, 1.5, CLASS['car'])


def make_bank(objects=(PEDESTRIAN, CAR), config=KITTI):
    """A bank of the objects as the sensor sees them alone on flat ground."""
    cuts = []
    for number, obj in enumerate(objects):
        frame, hit = cast([obj])
        instance = np.where(hit == 0, 0, -1)
        cuts.append((cut_instances(frame.points, frame.labels, instance, config, 10,
                                   box7(obj)[None], np.array([obj[6]]), [f'obj{number}']),
                     f'cast:{number}', 0))
    return ObjectBank.from_cuts(cuts, config.class_names, {'specs': ['cast']})


def in_box(xyz, box):
    """(N,) bool: points inside a (7,) box."""
    d = xyz.astype(np.float64) - box[:3]
    cos, sin = math.cos(box[6]), math.sin(box[6])
    return ((np.abs(cos * d[:, 0] + sin * d[:, 1]) <= box[3] / 2)
            & (np.abs(-sin * d[:, 0] + cos * d[:, 1]) <= box[4] / 2)
            & (np.abs(d[:, 2]) <= box[5] / 2))


def bins(points):
    """(n,) (ring, 0.2-degree azimuth bin) and (n,) range from the sensor."""
    offset = points.xyz.astype(np.float64) - SENSOR
    column = np.floor((np.arctan2(offset[:, 1], offset[:, 0]) + math.pi) / np.deg2rad(0.2))
    return points.ring.astype(np.int64) * 100000 + column.astype(np.int64), \
        np.linalg.norm(offset, axis=1)


@pytest.fixture(scope='module')
def bank():
    return make_bank()


def test_no_point_in_two_boxes_and_pasted_points_carry_their_class(bank):
    scan_boxes = [(20.0, 24.0, 3.0, 4.8, 0.0, 1.5, CLASS['car']),
                  (12.0, 16.0, -6.0, -4.2, 0.0, 1.5, CLASS['car'])]
    frame, _ = cast(scan_boxes)
    paste = PasteAugmentation(bank, KITTI, PasteOptions(counts={'pedestrian': 4, 'car': 2}))
    placed = 0
    for seed in range(6):
        result = paste.paste(frame, np.random.default_rng(seed))
        points, labels = result.frame.points, result.frame.labels
        boxes = [box7(b) for b in scan_boxes] + list(result.boxes)
        inside = np.stack([in_box(points.xyz, b) for b in boxes])
        assert inside.sum(axis=0).max() <= 1
        for box, cls in zip(result.boxes, result.classes):
            # A pasted box holds its instance's points only, all of its class.
            assert (labels[in_box(points.xyz, box)] == cls).all()
            assert np.count_nonzero(in_box(points.xyz, box)) > 0
        pedestrians = np.count_nonzero(labels == CLASS['pedestrian'])
        assert pedestrians == sum(np.count_nonzero(in_box(points.xyz, b))
                                  for b, c in zip(result.boxes, result.classes)
                                  if c == CLASS['pedestrian'])
        assert np.all(np.diff(points.sensor.astype(int)) >= 0)
        placed += len(result.boxes)
    assert placed > 0


def test_placed_on_the_scans_own_ground_or_not_at_all(bank):
    paste = PasteAugmentation(bank, KITTI, PasteOptions(counts={'pedestrian': 3}))
    raised, _ = cast([], ground=0.2)
    result = paste.paste(raised, np.random.default_rng(0))
    assert len(result.boxes) > 0
    bottoms = result.boxes[:, 2] - result.boxes[:, 5] / 2
    assert np.allclose(bottoms, 0.2, atol=0.05)
    # Ground 0.5 m above the instance's own: a shift over 0.3 m, so no place.
    kerb, _ = cast([], ground=0.5)
    assert len(paste.paste(kerb, np.random.default_rng(0)).boxes) == 0


def test_occlusion_a_wall_behind_the_pedestrian_loses_its_hidden_points(bank):
    wall = (25.0, 25.5, -20.0, 20.0, 0.0, 4.0, 0)
    frame, hit = cast([wall])
    config = narrow(KITTI, 6.0)  # the pedestrian goes within +-3 degrees, before the wall
    paste = PasteAugmentation(bank, config, PasteOptions(counts={'pedestrian': 1}))
    result = paste.paste(frame, np.random.default_rng(1))
    assert len(result.boxes) == 1
    out = result.frame
    pasted = out.labels == CLASS['pedestrian']
    key, distance = bins(out.points)
    nearest_pasted = {}
    for k, d in zip(key[pasted], distance[pasted]):
        nearest_pasted[k] = min(d, nearest_pasted.get(k, np.inf))
    # No scan point is left behind a pasted point in its bin ...
    assert all(d <= nearest_pasted.get(k, np.inf) for k, d in zip(key[~pasted],
                                                                  distance[~pasted]))
    # ... and the wall lost exactly its points in the pasted bins.
    wall_key, _ = bins(frame.points.select(hit == 0))
    lost = np.count_nonzero(np.isin(wall_key, key[pasted]))
    kept_wall = np.count_nonzero((out.points.xyz[:, 0] >= 25.0) & ~pasted)
    assert lost > 20
    assert kept_wall == np.count_nonzero(hit == 0) - lost


def test_occlusion_a_pasted_instance_behind_a_near_object_loses_its_hidden_points(bank):
    # Narrow, so that the ground beside its shadow still carries the pedestrian.
    barrier = (6.0, 6.5, -0.6, 0.6, 0.0, 1.0, CLASS['car'])
    frame, _ = cast([barrier])
    config = narrow(KITTI, 6.0)
    paste = PasteAugmentation(bank, config, PasteOptions(counts={'pedestrian': 1}))
    result = paste.paste(frame, np.random.default_rng(2))
    assert len(result.boxes) == 1
    whole = int(bank.count[0])
    assert 0 < result.pasted_points < whole
    out = result.frame
    pasted = out.labels == CLASS['pedestrian']
    key, distance = bins(out.points)
    nearest_scan = {}
    for k, d in zip(key[~pasted], distance[~pasted]):
        nearest_scan[k] = min(d, nearest_scan.get(k, np.inf))
    assert all(d <= nearest_scan.get(k, np.inf) for k, d in zip(key[pasted], distance[pasted]))
    # What is left is the part above the line of sight over the barrier.
    sight = SENSOR[2] + (1.0 - SENSOR[2]) * 10.3 / 6.5
    assert out.points.xyz[pasted, 2].min() > sight - 0.2


def test_an_instance_hidden_whole_is_not_pasted_and_the_scan_stays(bank):
    pole = (6.0, 6.5, -0.6, 0.6, 0.0, 3.0, 0)  # tall and narrow: ground beside its shadow
    frame, _ = cast([pole])
    paste = PasteAugmentation(bank, narrow(KITTI, 6.0), PasteOptions(counts={'pedestrian': 1}))
    result = paste.paste(frame, np.random.default_rng(2))
    assert len(result.boxes) == 0 and result.pasted_points == 0
    assert np.array_equal(result.frame.points.xyz, frame.points.xyz)
    assert np.array_equal(result.frame.labels, frame.labels)


def test_the_same_seed_gives_the_same_scan_another_seed_another(bank):
    frame, _ = cast([CAR])
    paste = PasteAugmentation(bank, KITTI, PasteOptions(counts={'pedestrian': 3, 'car': 1}))
    first = paste(frame, np.random.default_rng((0, 0, 5, 2)))
    again = paste(frame, np.random.default_rng((0, 0, 5, 2)))
    other = paste(frame, np.random.default_rng((1, 0, 5, 2)))
    assert np.array_equal(first.points.xyz, again.points.xyz)
    assert np.array_equal(first.labels, again.labels)
    assert not (len(first) == len(other) and np.array_equal(first.points.xyz, other.points.xyz))


def test_the_dataset_pastes_by_seed_epoch_and_index_and_is_off_by_default(bank):
    frame, _ = cast([CAR])
    assert not TrainOptions().paste.enabled
    assert make_paste(TrainOptions().paste, KITTI) is None
    plain = VolumeDataset([frame], KITTI)
    assert plain.augmented_frame(0) is frame
    paste = PasteAugmentation(bank, KITTI, PasteOptions(counts={'pedestrian': 4}))
    dataset = VolumeDataset([frame], KITTI, seed=3, paste=paste)
    once, twice = dataset.augmented_frame(0), dataset.augmented_frame(0)
    assert np.array_equal(once.points.xyz, twice.points.xyz) and len(once) != len(frame)
    dataset.set_epoch(1)
    assert not np.array_equal(dataset.augmented_frame(0).points.xyz, once.points.xyz)
    never = PasteAugmentation(bank, KITTI, PasteOptions(counts={'pedestrian': 4},
                                                        probability=0.0))
    assert never(frame, np.random.default_rng(0)) is frame


def test_the_options_are_recorded_in_the_training_options():
    options = TrainOptions(paste=PasteOptions('bank.npz', {'pedestrian': 6, 'cyclist': 4}, 0.5))
    assert options.to_dict()['paste'] == {**options.to_dict()['paste'], 'bank': 'bank.npz',
                                          'counts': {'pedestrian': 6, 'cyclist': 4},
                                          'probability': 0.5}


def test_a_multi_sensor_rig_takes_only_instances_of_its_sensors():
    # Two copies of the HDL-64E at the same place: the left half of the scan is the second's.
    velodyne = KITTI.sensors[0]
    twin = dataclasses.replace(KITTI, sensors=(velodyne, dataclasses.replace(
        velodyne, name='velodyne_left', topic='/left', frame_id='left')))
    frame, _ = cast([])
    frame.points.sensor = (frame.points.xyz[:, 1] > 0).astype(np.uint8)
    order = np.argsort(frame.points.sensor, kind='stable')
    frame = LabelledFrame(frame.points.select(order), frame.labels[order])
    pedestrian = make_bank((PEDESTRIAN,), twin)
    pedestrian.sensor[:] = 2  # a sensor the rig lacks
    with pytest.raises(PasteError, match='pedestrian'):
        PasteAugmentation(pedestrian, twin, PasteOptions(counts={'pedestrian': 1}))
    pedestrian.sensor[:] = 1
    paste = PasteAugmentation(pedestrian, twin, PasteOptions(counts={'pedestrian': 2}))
    pasted = 0
    for seed in range(4):
        result = paste.paste(frame, np.random.default_rng(seed))
        out = result.frame
        assert np.all(np.diff(out.points.sensor.astype(int)) >= 0)
        assert (out.points.sensor[out.labels == CLASS['pedestrian']] == 1).all()
        pasted += result.pasted_points
    assert pasted > 0


@pytest.mark.parametrize('text, named', [
    ('pedestrian6', 'pedestrian6'), ('pedestrain=3', 'pedestrain'), ('car=x', "'x'"),
    ('background=2', 'background'), ('car=-1', 'car=-1'), (',', "','")])
def test_bad_paste_text_names_the_bad_value(text, named):
    with pytest.raises(PasteError, match=named):
        parse_paste_counts(text, KITTI.class_names)


def test_a_missing_bank_or_a_class_it_lacks_is_named(bank, tmp_path):
    with pytest.raises(PasteError, match='nope.npz'):
        make_paste(PasteOptions(str(tmp_path / 'nope.npz'), {'car': 1}), KITTI)
    with pytest.raises(PasteError, match='cyclist'):
        PasteAugmentation(bank, KITTI, PasteOptions('b.npz', {'cyclist': 1}))


def test_train_names_a_missing_bank_and_a_lone_paste(capsys, tmp_path):
    base = ['train', '--data', 'toy:1:1', '--output', str(tmp_path / 'run')]
    assert main(base + ['--paste', 'car=1', '--paste-bank', str(tmp_path / 'nope.npz')]) == 2
    assert 'nope.npz' in capsys.readouterr().err
    assert main(base + ['--paste', 'car=1']) == 2
    assert '--paste-bank' in capsys.readouterr().err
