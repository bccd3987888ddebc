"""Geometry of the simulated scans: objects where they are, occlusion, field of view and range."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from volmap_ros.config import load_preset, VolMapConfig
from volmap_ros.fusion import Extrinsic
from volmap_ros.sim import POINT_DTYPE, SceneConfig, Simulator
from volmap_ros.sim.ground import Ground, RoadLayout
from volmap_ros.sim.lidar import RigScanner
from volmap_ros.sim.parts import CAR, PartBuilder, Parts, PEDESTRIAN, TRUCK
from volmap_ros.sim.raycast import (intersect_boxes, intersect_cylinders, intersect_ellipsoids,
                                    intersect_ground)


@pytest.fixture(scope='module')
def cocoon() -> VolMapConfig:
    return load_preset('cocoon')


def noise_free(config: VolMapConfig) -> VolMapConfig:
    sensors = tuple(dataclasses.replace(s, range_noise_std=0.0, dropout=0.0)
                    for s in config.sensors)
    return dataclasses.replace(config, sensors=sensors)


def scan(config: VolMapConfig, parts: Parts, ground: Ground | None = None, seed: int = 0):
    """Scan a static scene with the ego at the world origin (base_link = world)."""
    scanner = RigScanner(config)
    count = len(config.sensors)
    return scanner.scan([parts] * count, [np.eye(4)] * count,
                        Ground.flat() if ground is None else ground,
                        np.random.default_rng(seed))


def in_base(config: VolMapConfig, index: int, points: np.ndarray) -> np.ndarray:
    xyz = np.stack([points['x'], points['y'], points['z']], axis=1)
    return Extrinsic.from_sensor(config.sensors[index]).apply(xyz).astype(np.float64)


def box_parts(center, size, label=CAR, instance=7) -> Parts:
    builder = PartBuilder()
    builder.box(center, size, 0.5, label, instance)
    return builder.build()


def test_a_box_shows_up_on_its_face_in_the_sensors_that_face_it(cocoon):
    config = noise_free(cocoon)
    results = scan(config, box_parts((12.0, 0.0, 0.75), (4.0, 1.8, 1.5)))
    seen = {s.name for s, r in zip(config.sensors, results) if (r.instances == 7).any()}
    assert seen == {'S1', 'S5'}
    for index, result in enumerate(results):
        on_box = result.instances == 7
        assert (result.labels[on_box] == CAR).all()
        if not on_box.any():
            continue
        xyz = in_base(config, index, result.points[on_box])
        # The front sensors see the rear face x = 10 only (below its top, between its sides).
        np.testing.assert_allclose(xyz[:, 0], 10.0, atol=2e-4)
        assert np.abs(xyz[:, 1]).max() <= 0.9 + 1e-4
        assert xyz[:, 2].min() >= -1e-4 and xyz[:, 2].max() <= 1.5 + 1e-4
        # Every ray that geometrically hits the face returned a point: 4 layers x the columns.
        origin = np.asarray(config.sensors[index].translation)
        span = (np.arctan2(0.9 - origin[1], 10.0 - origin[0])
                - np.arctan2(-0.9 - origin[1], 10.0 - origin[0]))
        columns = span / np.deg2rad(config.sensors[index].horizontal_resolution_deg)
        heights = origin[2] + (10.0 - origin[0]) * np.tan(
            np.deg2rad(config.sensors[index].vertical_angles_deg))
        expected = columns * np.count_nonzero((heights > 0) & (heights < 1.5))
        assert abs(on_box.sum() - expected) <= 2 * config.sensors[index].layers


def test_with_noise_the_box_points_stay_on_the_box(cocoon):
    results = scan(cocoon, box_parts((12.0, 0.0, 0.75), (4.0, 1.8, 1.5)), seed=3)
    for index, result in enumerate(results):
        on_box = result.instances == 7
        xyz = in_base(cocoon, index, result.points[on_box])
        assert np.all(np.abs(xyz[:, 0] - 10.0) <= 6 * cocoon.sensors[index].range_noise_std)


@pytest.mark.parametrize('center, expected', [
    ((12.0, 0.0), {'S1', 'S5'}),
    ((0.5, 10.0), {'S1', 'S2'}),
    ((0.5, -10.0), {'S4', 'S5'}),
    ((-12.0, 0.0), {'S2', 'S3', 'S4'}),
    ((8.0, 15.0), {'S1'}),
    ((-10.0, 12.0), {'S2', 'S3'}),
    ((95.0, 0.0), set()),
])
def test_each_sensor_that_sees_a_box_has_its_points(cocoon, center, expected):
    results = scan(cocoon, box_parts((center[0], center[1], 0.8), (1.0, 1.0, 1.6),
                                     PEDESTRIAN, 3))
    seen = {s.name for s, r in zip(cocoon.sensors, results) if (r.instances == 3).any()}
    assert seen == expected
    # The FOV geometry agrees: the box centre's azimuth in each sensor frame.
    for sensor in cocoon.sensors:
        local = Extrinsic.from_sensor(sensor).inverse_apply(
            np.array([[center[0], center[1], 0.8]]))[0]
        azimuth = np.degrees(np.arctan2(local[1], local[0]))
        inside = abs(azimuth) < sensor.horizontal_fov_deg / 2 and np.hypot(*local[:2]) < 80
        assert inside == (sensor.name in expected)


def test_hidden_objects_get_no_points(cocoon):
    pedestrian = PartBuilder()
    pedestrian.cylinder(20.0, 0.0, 0.0, 1.8, 0.3, 0.4, PEDESTRIAN, 5)
    wall = box_parts((10.0, 0.0, 1.5), (0.3, 4.0, 3.0), 0, 0)
    open_view = scan(cocoon, pedestrian.build())
    assert sum(int((r.instances == 5).sum()) for r in open_view) > 50
    hidden = scan(cocoon, Parts.concat([pedestrian.build(), wall]))
    assert sum(int((r.instances == 5).sum()) for r in hidden) == 0
    assert sum(int((r.labels == 0).sum()) for r in hidden) > 100   # the wall itself


def test_a_nearer_object_occludes_a_farther_one_in_part(cocoon):
    near = box_parts((8.0, 2.0, 0.75), (4.0, 1.8, 1.5), CAR, 1)
    far = box_parts((20.0, 2.0, 1.6), (10.0, 2.5, 3.2), TRUCK, 2)
    results = scan(noise_free(cocoon), Parts.concat([near, far]))
    s1 = results[0]
    xyz = in_base(cocoon, 0, s1.points)
    # No truck point lies behind the car's silhouette as seen from S1 at its lower layers.
    truck = s1.instances == 2
    assert truck.any() and (s1.instances == 1).any()
    origin = np.asarray(cocoon.sensors[0].translation)
    rays = xyz[truck] - origin
    t = (6.0 - origin[0]) / rays[:, 0]           # where the ray crosses the car's rear face
    cross = origin + t[:, None] * rays
    blocked = (np.abs(cross[:, 1] - 2.0) < 0.9) & (cross[:, 2] < 1.5) & (cross[:, 2] > 0)
    assert not blocked.any()


def test_a_sensor_inside_a_part_sees_out_of_it(cocoon):
    # A long box around S1's mount (like the ego body) gives S1 no points; S5 sees it.
    shell = box_parts((7.0, 0.8, 0.6), (8.0, 1.0, 1.0), 0, 9)
    results = scan(noise_free(cocoon), shell)
    assert not (results[0].instances == 9).any()
    assert (results[4].instances == 9).sum() > 20


def test_flat_ground_rings_land_at_their_ranges(cocoon):
    config = noise_free(cocoon)
    results = scan(config, Parts.empty())
    for sensor, result in zip(config.sensors, results):
        height = sensor.translation[2]
        for ring, elevation in enumerate(sensor.vertical_angles_deg):
            points = result.points[result.points['ring'] == ring]
            if elevation >= 0:
                assert points.size == 0
                continue
            rng = np.sqrt(points['x'] ** 2 + points['y'] ** 2 + points['z'] ** 2)
            np.testing.assert_allclose(rng, height / np.sin(np.deg2rad(-elevation)), rtol=1e-4)
            assert points.size >= sensor.horizontal_fov_deg / sensor.horizontal_resolution_deg - 1
        np.testing.assert_allclose(in_base(config, 0, results[0].points)[:, 2], 0.0, atol=1e-4)


def test_points_lie_within_each_sensors_field_of_view_and_range(cocoon):
    sim = Simulator(cocoon, SceneConfig(density=0.8), seed=2)
    for frame in sim.frames(3):
        for sensor, cloud in zip(cocoon.sensors, frame.clouds):
            p = cloud.points
            assert p.dtype == POINT_DTYPE and len(cloud) > 500
            rng = np.sqrt(p['x'].astype(float) ** 2 + p['y'] ** 2 + p['z'] ** 2)
            assert rng.min() >= sensor.min_range and rng.max() <= sensor.max_range
            azimuth = np.degrees(np.arctan2(p['y'], p['x']))
            res = sensor.horizontal_resolution_deg
            assert np.abs(azimuth).max() <= sensor.horizontal_fov_deg / 2 + res
            elevation = np.degrees(np.arcsin(p['z'] / rng))
            angles = np.asarray(sensor.vertical_angles_deg)
            np.testing.assert_allclose(elevation, angles[p['ring']], atol=1e-3)
            sweep = sensor.horizontal_fov_deg / 360 * sim.scene.lidar.spin_period
            assert p['time'].min() >= 0 and p['time'].max() <= sweep
            assert np.all(np.diff(p['time']) >= 0)       # ordered by column (firing time)
            assert cloud.labels.shape == cloud.instances.shape == p.shape


def test_the_kitti_preset_scans_64_rings_all_around():
    config = load_preset('kitti')
    frame = next(Simulator(config, SceneConfig(density=0.5), seed=1).frames(1))
    (cloud,) = frame.clouds
    rings = np.unique(cloud.points['ring'])
    assert rings.size > 50 and rings.max() <= 63
    azimuth = np.degrees(np.arctan2(cloud.points['y'], cloud.points['x']))
    assert np.histogram(azimuth, bins=8, range=(-180, 180))[0].min() > 1000
    assert len(cloud) > 60_000


def test_narrow_phase_matches_closed_forms():
    o = np.array([[0.0, 0.0, 1.0]] * 3)
    d = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [np.sqrt(0.5), np.sqrt(0.5), 0.0]])
    near, far = intersect_boxes(o, d, np.array([[5.0, 0.0, 1.0]] * 3),
                                np.array([[1.0, 1.0, 1.0]] * 3), np.zeros(3))
    assert near[0] == pytest.approx(4.0) and far[0] == pytest.approx(6.0)
    assert np.isinf(near[1]) and np.isinf(near[2])
    # A box yawed by 45 degrees presents its corner: x = 5 - sqrt(2).
    near, _ = intersect_boxes(o[:1], d[:1], np.array([[5.0, 0.0, 1.0]]),
                              np.array([[1.0, 1.0, 1.0]]), np.array([np.pi / 4]))
    assert near[0] == pytest.approx(5 - np.sqrt(2))
    near, far = intersect_cylinders(o[:1], d[:1], np.array([[5.0, 0.0, 1.0]]),
                                    np.array([[0.5, 0.5, 1.0]]))
    assert (near[0], far[0]) == (pytest.approx(4.5), pytest.approx(5.5))
    near, _ = intersect_ellipsoids(o[:1], d[:1], np.array([[5.0, 0.0, 1.0]]),
                                   np.array([[2.0, 1.0, 1.0]]), np.array([np.pi / 2]))
    assert near[0] == pytest.approx(4.0)     # yawed 90 degrees: the 1 m semi-axis faces x
    ground = Ground.flat()
    t = intersect_ground(np.array([[0.0, 0.0, 2.0]]), np.array([[0.6, 0.0, -0.8]]),
                         np.array([0.3]), np.array([80.0]), ground)
    assert t[0] == pytest.approx(2.5, abs=1e-6)


def test_a_grazing_ray_finds_the_first_ground_crossing():
    rng = np.random.default_rng(0)
    ground = Ground.sample(rng, RoadLayout.simple())
    n = 400
    o = np.stack([rng.uniform(-50, 50, n), rng.uniform(-6, 6, n), np.zeros(n)], axis=1)
    o[:, 2] = ground.height(o[:, 0], o[:, 1]) + 0.5
    angle = rng.uniform(0, 2 * np.pi, n)
    el = np.deg2rad(rng.uniform(-2.0, 0.5, n))
    d = np.stack([np.cos(el) * np.cos(angle), np.cos(el) * np.sin(angle), np.sin(el)], axis=1)
    t = intersect_ground(o, d, np.full(n, 0.3), np.full(n, 80.0), ground)
    fine = np.linspace(0.3, 80.0, 8000)
    pts = o[:, None] + fine[None, :, None] * d[:, None]
    below = pts[..., 2] - ground.height(pts[..., 0], pts[..., 1]) <= 0
    truth = np.where(below.any(axis=1), fine[below.argmax(axis=1)], np.inf)
    hit = np.isfinite(truth)
    assert np.array_equal(np.isfinite(t), hit)
    np.testing.assert_allclose(t[hit], truth[hit], atol=80.0 / 8000 + 1e-3)
