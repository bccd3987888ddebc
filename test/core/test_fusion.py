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


def _specials(rng: np.random.Generator, n: int) -> np.ndarray:
    """(n, 3) float32 sensor-frame points: random, zeros of both signs, infinities, NaN."""
    xyz = rng.normal(0.0, 10.0, (n, 3)).astype(np.float32)
    xyz[:8] = [[0, 0, 0], [-0.0, 0, -0.0], [0, -0.0, 5], [np.inf, 0, 1], [0, 0, np.inf],
               [0, 0, -np.inf], [np.nan, 1, 1], [3.0e38, 3.0e38, 1]]
    return xyz


def test_ring_table_is_the_binary_search_bit_for_bit() -> None:
    """Every float32 key bin that holds a layer boundary is resolved exactly: the lookup is
    searchsorted(boundaries, key) for every point, specials included (NaN key: elevation 0)."""
    from volmap_ros.fusion import RingTable

    rng = np.random.default_rng(5)
    for preset in ('kitti', 'cocoon'):
        table = RingTable(load_preset(preset).sensors[0].vertical_angles_deg)
        xyz = _specials(rng, 20_000)
        # Points whose key is a boundary or its float32 neighbours.
        key = np.repeat(table.boundaries, 3)
        key = np.nextafter(key, np.tile([-np.inf, 0.0, np.inf], table.boundaries.size)
                           ).astype(np.float32)
        xyz[8:8 + key.size] = np.stack([np.ones_like(key), np.zeros_like(key),
                                        np.copysign(np.sqrt(np.abs(key)), key)], axis=1)
        x, y, z = (np.ascontiguousarray(xyz[:, i]) for i in range(3))
        with np.errstate(all='ignore'):
            ring = table(x, y, z)
            np.testing.assert_array_equal(ring, table.exact(x, y, z))
        assert ring.dtype == np.uint16


def _reference_to_vehicle(frontend: SensorFrontend, cloud: np.ndarray) -> tuple:
    """The transform written plainly: contiguous float32 columns, NaN/Inf dropped, all nine
    products and the translation, ring by binary search, intensity NaN/Inf -> 0."""
    x, y, z = (np.ascontiguousarray(cloud[a], np.float32) for a in 'xyz')
    keep = np.isfinite(x) & np.isfinite(y) & np.isfinite(z)
    x, y, z, cloud = x[keep], y[keep], z[keep], cloud[keep]
    rotation = frontend.extrinsic.rotation.astype(np.float32)
    translation = frontend.extrinsic.translation.astype(np.float32)
    with np.errstate(all='ignore'):
        xyz = np.stack([x * r[0] + y * r[1] + z * r[2] + t
                        for r, t in zip(rotation, translation)], axis=1)
    names = cloud.dtype.names
    if 'ring' in names:
        ring = np.clip(cloud['ring'].astype(np.int64), 0, frontend.sensor.layers - 1)
    else:
        ring = frontend.rings.exact(x, y, z)
    intensity = (np.nan_to_num(cloud['intensity'].astype(np.float32), nan=0.0, posinf=0.0,
                               neginf=0.0) if 'intensity' in names else np.zeros(len(x)))
    good = np.isfinite(xyz).all(axis=1)
    return xyz[good], ring[good].astype(np.uint16), intensity[good].astype(np.float32)


@pytest.mark.parametrize('rpy,translation', [((0, 0, 0), (0, 0, 1.73)), ((0, 0, 0), (0, 0, 0)),
                                             ((0, 0, 90), (1, 2, 0.5)),
                                             ((1.5, -2.0, 47.0), (3.6, 0.8, 0.5))])
def test_to_vehicle_matches_the_plain_reference(rpy, translation) -> None:
    """Fields read as strided views, identity terms left out, one finiteness test: the same
    points, bit for bit, as the plain transform, with and without a ring field, for float32
    fields at odd offsets with padding and for float64 fields."""
    rng = np.random.default_rng(7)
    frontend = SensorFrontend(sensor(vertical_angles_deg=tuple(np.linspace(-25, 3, 64)),
                                     translation=translation, rotation_rpy_deg=rpy), 2)
    xyz = _specials(rng, 3000)
    intensity = rng.random(3000).astype(np.float32)
    intensity[[10, 11]] = [np.nan, np.inf]
    padded = np.dtype({'names': ['intensity', 'z', 'x', 'y', 'ring'],
                       'formats': ['<f4', '<f4', '<f4', '<f4', '<u2'],
                       'offsets': [20, 2, 6, 10, 14], 'itemsize': 26})
    for dtype, with_ring in ((padded, True), (padded, False), (np.dtype([
            ('x', '<f8'), ('y', '<f8'), ('z', '<f8'), ('intensity', '<f4')]), False)):
        cloud = np.zeros(len(xyz), dtype)
        cloud['x'], cloud['y'], cloud['z'] = xyz.T
        cloud['intensity'] = intensity
        if with_ring:
            cloud['ring'] = rng.integers(0, 70, len(xyz))
        else:
            cloud = cloud[[n for n in cloud.dtype.names if n != 'ring']]
        with np.errstate(all='ignore'):
            result = frontend.to_vehicle(cloud)
            expected = _reference_to_vehicle(frontend, cloud)
        points = result.points
        assert result.dropped_nonfinite == len(xyz) - len(points)
        np.testing.assert_array_equal(points.xyz, expected[0])
        np.testing.assert_array_equal(points.ring, expected[1])
        np.testing.assert_array_equal(points.intensity, expected[2])
        assert points.sensor.tolist() == [2] * len(points)
