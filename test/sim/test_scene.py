"""The simulated scenes and sequences: knobs, shapes and sizes, motion, stamps, ground truth."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from volmap_ros.config import load_preset, VolMapConfig
from volmap_ros.sim import BOX_DTYPE, SceneConfig, SceneConfigError, Simulator
from volmap_ros.sim.objects import add_object, sample_size, SIZE_STATS
from volmap_ros.sim.parts import CAR, CYCLIST, PartBuilder, PEDESTRIAN, TRUCK, VAN


@pytest.fixture(scope='module')
def cocoon() -> VolMapConfig:
    return load_preset('cocoon')


@pytest.fixture(scope='module')
def drive(cocoon):
    """Twelve frames of a dense scene."""
    sim = Simulator(cocoon, SceneConfig(density=0.8), seed=4)
    return sim, list(sim.frames(12))


@pytest.mark.parametrize('knob, value', [
    ('density', -0.1), ('density', 1.5), ('ego_speed', -1.0), ('segment_mix', (0, 0, 0)),
    ('parking_occupancy', 2.0), ('frame_period', 0.0), ('vehicles_per_km', -5.0),
])
def test_scene_knobs_out_of_range_are_named(cocoon, knob, value):
    with pytest.raises(SceneConfigError, match=knob):
        Simulator(cocoon, SceneConfig(**{knob: value}))


@pytest.mark.parametrize('class_id', [CAR, VAN, TRUCK, PEDESTRIAN, CYCLIST])
def test_sizes_follow_the_kitti_class_means(class_id):
    rng = np.random.default_rng(class_id)
    sizes = np.array([sample_size(rng, class_id) for _ in range(2000)])
    mean, std = (np.asarray(v) for v in SIZE_STATS[class_id])
    np.testing.assert_allclose(sizes.mean(axis=0), mean, rtol=0.03)
    assert np.all(sizes.std(axis=0) > 0.5 * std)
    assert np.all(np.abs(sizes - mean) <= 2.5 * std + 1e-9)


@pytest.mark.parametrize('class_id', [CAR, VAN, TRUCK, PEDESTRIAN, CYCLIST])
def test_object_shapes_are_several_parts_inside_their_box(class_id):
    rng = np.random.default_rng(0)
    size = SIZE_STATS[class_id][0]
    builder = PartBuilder()
    add_object(builder, class_id, size, 11, rng)
    parts = builder.build()
    assert len(parts) >= 4
    assert set(parts.label.tolist()) == {class_id} and set(parts.instance.tolist()) == {11}
    assert (parts.yaw == 0).all()   # parts in the object's frame are axis-aligned
    lo = parts.center - parts.half  # boxes: half sizes; cylinders (r, r, h / 2); ellipsoid radii
    hi = parts.center + parts.half
    length, width, height = size
    tol = 0.05
    assert lo[:, 0].min() >= -length / 2 - tol and hi[:, 0].max() <= length / 2 + tol
    assert lo[:, 1].min() >= -width / 2 - tol and hi[:, 1].max() <= width / 2 + tol
    assert lo[:, 2].min() >= -tol and hi[:, 2].max() <= height + tol


def test_density_zero_is_an_empty_road(cocoon):
    sim = Simulator(cocoon, SceneConfig(density=0.0), seed=4)
    for frame in sim.frames(3):
        assert frame.boxes.size == 0
        assert all((c.labels == 0).all() and (c.instances == 0).all() for c in frame.clouds)
        assert frame.num_points > 1000   # the ground and the clutter


def test_density_scales_the_traffic(cocoon):
    def count(density: float) -> int:
        return next(Simulator(cocoon, SceneConfig(density=density), seed=9).frames(1)).boxes.size

    sparse, medium, dense = count(0.1), count(0.5), count(1.0)
    assert 0 < sparse < medium < dense
    assert dense > 80


def test_frames_are_10_hz_and_sensor_stamps_carry_their_offsets(cocoon, drive):
    sim, frames = drive
    start = sim.scene.start_time_ns
    for i, frame in enumerate(frames):
        assert frame.index == i
        assert frame.stamp_ns == start + i * 100_000_000
        assert [c.sensor for c in frame.clouds] == list(cocoon.sensor_names)
        for sensor, cloud in zip(cocoon.sensors, frame.clouds):
            assert cloud.stamp_ns == frame.stamp_ns + round(sensor.stamp_offset * 1e9)
            assert cloud.frame_id == sensor.frame_id
        assert frame.boxes.dtype == BOX_DTYPE


def test_the_ego_and_the_traffic_move_between_frames(drive):
    sim, frames = drive
    steps = np.array([np.linalg.norm(b.world_from_base[:3, 3] - a.world_from_base[:3, 3])
                      for a, b in zip(frames, frames[1:])])
    assert np.all(steps > 0.2) and np.all(steps < 4.0)   # 2 to 40 m/s at 10 Hz
    # Moving objects keep their instance id and move; parked ones stay put in the world.
    first, last = frames[0], frames[-1]

    def world_centres(frame):
        pose = frame.world_from_base
        return {int(b['instance']): pose[:3, :3] @ b['center'] + pose[:3, 3]
                for b in frame.boxes}

    a, b = world_centres(first), world_centres(last)
    common = sorted(set(a) & set(b))
    moved = np.array([np.linalg.norm(b[i][:2] - a[i][:2]) for i in common])
    assert (moved > 1.0).sum() >= 5 and (moved < 0.05).sum() >= 5


def test_labels_and_instances_agree_with_the_boxes(drive):
    sim, frames = drive
    for frame in frames:
        boxes = {int(b['instance']): b for b in frame.boxes}
        base = frame.world_from_base
        for cloud in frame.clouds:
            assert ((cloud.labels > 0) == (cloud.instances > 0)).all()
            p = cloud.points
            xyz = np.stack([p['x'], p['y'], p['z']], axis=1).astype(np.float64)
            world = xyz @ cloud.world_from_sensor[:3, :3].T + cloud.world_from_sensor[:3, 3]
            local_base = (world - base[:3, 3]) @ base[:3, :3]
            for instance in np.unique(cloud.instances[cloud.instances > 0]).tolist():
                box = boxes[instance]
                mine = cloud.instances == instance
                assert (cloud.labels[mine] == box['class_id']).all()
                # Inside the box (margin: range noise and motion during the sensor offset).
                c, s = np.cos(box['yaw']), np.sin(box['yaw'])
                rel = local_base[mine] - box['center']
                along = c * rel[:, 0] + s * rel[:, 1]
                across = -s * rel[:, 0] + c * rel[:, 1]
                margin = 0.45
                assert np.all(np.abs(along) <= box['size'][0] / 2 + margin)
                assert np.all(np.abs(across) <= box['size'][1] / 2 + margin)
                assert np.all(np.abs(rel[:, 2]) <= box['size'][2] / 2 + margin)


def test_same_seed_same_frames_other_seed_other_frames(cocoon):
    def run(seed):
        return list(Simulator(cocoon, SceneConfig(density=0.6), seed=seed).frames(3))

    a, b, c = run(21), run(21), run(22)
    for fa, fb in zip(a, b):
        np.testing.assert_array_equal(fa.boxes, fb.boxes)
        for ca, cb in zip(fa.clouds, fb.clouds):
            np.testing.assert_array_equal(ca.points, cb.points)
            np.testing.assert_array_equal(ca.labels, cb.labels)
            np.testing.assert_array_equal(ca.instances, cb.instances)
    assert any(len(x) != len(y) or not np.array_equal(x.points, y.points)
               for x, y in zip(a[0].clouds, c[0].clouds))


def test_frames_continue_where_the_last_call_stopped(cocoon):
    one = Simulator(cocoon, SceneConfig(density=0.3), seed=5)
    first = list(one.frames(2)) + list(one.frames(2))
    two = list(Simulator(cocoon, SceneConfig(density=0.3), seed=5).frames(4))
    assert [f.index for f in first] == [0, 1, 2, 3]
    for fa, fb in zip(first, two):
        np.testing.assert_array_equal(fa.clouds[2].points, fb.clouds[2].points)


def test_a_renamed_class_list_maps_labels_by_name(cocoon):
    names = ('background', 'pedestrian', 'car')
    config = dataclasses.replace(cocoon, class_names=names)
    frame = next(Simulator(config, SceneConfig(density=1.0), seed=3).frames(1))
    labels = np.concatenate([c.labels for c in frame.clouds])
    assert labels.max() <= 2 and (labels == 2).any()
    assert set(frame.boxes['class_id'].tolist()) <= {0, 1, 2}


def test_vehicles_and_cyclists_do_not_overlap(cocoon):
    """Over 60 frames of a dense scene. The boxes do not depend on the rays (the traffic and the
    scan draw from random streams of their own): a rig of 12 azimuths a layer gives the same
    boxes as the full one (frame 0 checked here; all 60 were when this test was written) and
    casts a fifth of the CPU time."""
    sparse = dataclasses.replace(cocoon, sensors=tuple(
        dataclasses.replace(sensor, horizontal_resolution_deg=30.0) for sensor in cocoon.sensors))
    sim = Simulator(sparse, SceneConfig(density=1.0), seed=6)
    full = next(Simulator(cocoon, SceneConfig(density=1.0), seed=6).frames(1))
    for frame in sim.frames(60):
        if frame.index == 0:
            assert frame.boxes.tobytes() == full.boxes.tobytes()
        if frame.index % 20:
            continue
        boxes = frame.boxes[frame.boxes['class_id'] != 4]   # pedestrians may brush past
        c = boxes['center']
        dx = np.abs(c[:, None, 0] - c[None, :, 0])
        dy = np.abs(c[:, None, 1] - c[None, :, 1])
        length = (boxes['size'][:, None, 0] + boxes['size'][None, :, 0]) / 2
        width = (boxes['size'][:, None, 1] + boxes['size'][None, :, 1]) / 2
        overlap = (dx < length - 0.2) & (dy < width - 0.2)
        np.fill_diagonal(overlap, False)
        assert not overlap.any(), frame.index
