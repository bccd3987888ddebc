"""Fusion: extrinsics on hand-placed points, ring from elevation, NaN handling."""

import numpy as np
import pytest

from volmap_ros.config import load_preset, SensorConfig
from volmap_ros.fusion import (Extrinsic, fuse, PointFieldError, quaternion_from_rpy,
                               rings_from_elevation, rotation_from_rpy, SensorFrontend)


def sensor(**overrides):
    fields = {'name': 'L', 'topic': '/l', 'frame_id': 'l',
              'vertical_angles_deg': (-1.6, -0.8, 0.0, 0.8)}
    fields.update(overrides)
    return SensorConfig(**fields)


def cloud(xyz, **extra):
    dtype = [('x', '<f4'), ('y', '<f4'), ('z', '<f4')] + [(k, v.dtype) for k, v in extra.items()]
    out = np.zeros(len(xyz), dtype)
    xyz = np.asarray(xyz, np.float32)
    out['x'], out['y'], out['z'] = xyz.T
    for key, value in extra.items():
        out[key] = value
    return out


def test_point_in_front_of_a_sensor_yawed_90_degrees_lands_to_its_left():
    frontend = SensorFrontend(sensor(translation=(1.0, 2.0, 0.5),
                                     rotation_rpy_deg=(0.0, 0.0, 90.0)), 3)
    result = frontend.to_vehicle(cloud([[1.0, 0.0, 0.0]]))
    np.testing.assert_allclose(result.points.xyz, [[1.0, 3.0, 0.5]], atol=1e-6)
    assert result.points.sensor.tolist() == [3]


def test_pitch_and_roll_follow_rep103():
    # Pitch down 10 deg (positive pitch about y tips x towards -z).
    r = rotation_from_rpy(0.0, np.deg2rad(10.0), 0.0)
    forward = r @ [1.0, 0.0, 0.0]
    assert forward[2] == pytest.approx(-np.sin(np.deg2rad(10.0)))
    # Roll 90 deg: the sensor's y axis becomes the vehicle's z axis.
    np.testing.assert_allclose(rotation_from_rpy(np.pi / 2, 0.0, 0.0) @ [0, 1, 0], [0, 0, 1],
                               atol=1e-12)


def test_quaternion_matches_matrix():
    rpy = (0.1, -0.2, 2.5)
    x, y, z, w = quaternion_from_rpy(*rpy)
    q_matrix = np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])
    np.testing.assert_allclose(q_matrix, rotation_from_rpy(*rpy), atol=1e-12)


def test_inverse_apply_round_trips():
    extrinsic = Extrinsic.from_sensor(sensor(translation=(3.6, 0.8, 0.5),
                                             rotation_rpy_deg=(1.0, -2.0, 45.0)))
    xyz = np.random.default_rng(0).uniform(-20, 20, (50, 3)).astype(np.float32)
    np.testing.assert_allclose(extrinsic.inverse_apply(extrinsic.apply(xyz)), xyz, atol=1e-4)


def test_ring_from_elevation_matches_nearest_configured_angle():
    angles = np.deg2rad([-1.6, -0.8, 0.0, 0.8, -1.5, 0.5, 5.0, -9.0])
    xyz = np.stack([10 * np.cos(angles), np.zeros_like(angles), 10 * np.sin(angles)], axis=1)
    rings = rings_from_elevation(xyz, (-1.6, -0.8, 0.0, 0.8))
    assert rings.tolist() == [0, 1, 2, 3, 0, 3, 3, 0]


def test_ring_field_is_used_when_present_and_clipped():
    frontend = SensorFrontend(sensor(), 0)
    result = frontend.to_vehicle(cloud([[5, 0, 0], [5, 0, 0]], ring=np.array([1, 9], np.uint16)))
    assert result.points.ring.tolist() == [1, 3]


def test_elevation_rings_are_taken_in_the_sensor_frame():
    # A sensor pitched down 10 deg: a ray on its 0.8 deg layer points down in the vehicle frame.
    frontend = SensorFrontend(sensor(rotation_rpy_deg=(0.0, 10.0, 0.0),
                                     translation=(0.0, 0.0, 2.0)), 0)
    elevation = np.deg2rad(0.8)
    result = frontend.to_vehicle(cloud([[10 * np.cos(elevation), 0, 10 * np.sin(elevation)]]))
    assert result.points.ring.tolist() == [3]
    assert result.points.xyz[0, 2] < 2.0


def test_nonfinite_points_are_dropped_and_counted():
    frontend = SensorFrontend(sensor(), 0)
    xyz = [[1, 0, 0], [np.nan, 0, 0], [0, np.inf, 0], [2, 0, 0]]
    result = frontend.to_vehicle(cloud(xyz, intensity=np.array([0.1, 0.2, 0.3, np.nan],
                                                               np.float32)))
    assert result.dropped_nonfinite == 2
    assert len(result.points) == 2
    assert result.points.intensity.tolist() == pytest.approx([0.1, 0.0])


def test_missing_xyz_and_float64_coordinates():
    frontend = SensorFrontend(sensor(), 0)
    with pytest.raises(PointFieldError, match='z'):
        frontend.to_vehicle(np.zeros(3, [('x', '<f4'), ('y', '<f4')]))
    xyz64 = np.zeros(2, [('x', '<f8'), ('y', '<f8'), ('z', '<f8')])
    xyz64['x'] = [1.0, 2.0]
    result = frontend.to_vehicle(xyz64)
    assert result.points.xyz.dtype == np.float32
    assert result.points.intensity.tolist() == [0.0, 0.0]


def test_fuse_concatenates_in_rig_order_and_skips_missing():
    config = load_preset('cocoon')
    frontends = [SensorFrontend(s, i) for i, s in enumerate(config.sensors)]
    parts = [f.to_vehicle(cloud([[1, 0, 0]] * (i + 1))).points for i, f in enumerate(frontends)]
    parts[2] = None
    fused = fuse(parts)
    assert fused.sensor.tolist() == [0, 1, 1, 3, 3, 3, 3, 4, 4, 4, 4, 4]
    assert len(fuse([None, None])) == 0


def test_ring_table_matches_the_boundary_comparison() -> None:
    """The lookup gives the nearest configured angle, as comparing each slope with the
    boundaries does (ties within float32 rounding of a boundary may go either way)."""
    from volmap_ros.config import load_preset
    from volmap_ros.fusion import RingTable

    rng = np.random.default_rng(3)
    xyz = rng.normal(0.0, 10.0, (100_000, 3)).astype(np.float32)
    xyz[:5] = 0.0  # points at the origin: elevation 0
    for preset in ('kitti', 'cocoon'):
        angles = np.asarray(load_preset(preset).sensors[0].vertical_angles_deg)
        elevation = np.degrees(np.arctan2(xyz[:, 2].astype(np.float64),
                                          np.hypot(xyz[:, 0], xyz[:, 1]).astype(np.float64)))
        expected = np.searchsorted((angles[1:] + angles[:-1]) / 2, elevation)
        ring = RingTable(angles)(*(np.ascontiguousarray(xyz[:, i]) for i in range(3)))
        assert ring.dtype == np.uint16
        wrong = np.flatnonzero(ring != expected)
        assert wrong.size <= 2, wrong.size
        assert np.all(np.abs(ring[wrong].astype(int) - expected[wrong]) == 1)
    assert not RingTable([0.0])(*xyz.T.copy()).any()
