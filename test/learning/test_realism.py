"""``volmap sim-vs-real``: ring recovery, the statistics on a real and a simulated scan, the
opt-in KITTI sensor model."""

import json

import numpy as np
import pytest

from helpers import REAL_DATA
from volmap_ros.config import load_preset
from volmap_ros.data.kitti import rings_from_scan_order
from volmap_ros.errors import VolmapError
from volmap_ros.fusion import rings_from_elevation_and_offsets
from volmap_ros.learning.realism import (collect, format_report, real_scans, RealismError,
                                         sim_scans)
from volmap_ros.sim.lidar import (kitti_hdl64e, KITTI_VERTICAL_ANGLES_DEG,
                                  KITTI_VERTICAL_OFFSETS_M, LidarModel)
from volmap_ros.sim.scene import kitti_scene, SceneConfig, SceneConfigError

REAL = REAL_DATA
TRACKING = REAL / 'kitti_tracking' / 'training'


def synthetic_scan(layers=8, columns=90, crop=False):
    """A KITTI-ordered scan: top laser first, azimuth rising from 0 with one wrap per laser."""
    azimuth = np.linspace(0.0, 2 * np.pi, columns, endpoint=False) + 0.01
    azimuth = (azimuth + np.pi) % (2 * np.pi) - np.pi
    if crop:
        azimuth = azimuth[np.abs(azimuth) < np.deg2rad(50)]
    laser = np.repeat(np.arange(layers), azimuth.size)
    az = np.tile(azimuth, layers)
    ring = layers - 1 - laser
    elevation = np.deg2rad(-20 + 3 * ring)
    reach = 10.0
    xyz = np.stack([reach * np.cos(az), reach * np.sin(az), reach * np.tan(elevation)], axis=1)
    return xyz.astype(np.float32), ring


@pytest.mark.parametrize('crop', [False, True])
def test_rings_from_scan_order_synthetic(crop):
    xyz, ring = synthetic_scan(crop=crop)
    np.testing.assert_array_equal(rings_from_scan_order(xyz, layers=8), ring)


def test_rings_from_scan_order_wrong_layer_count_marks_unknown():
    xyz, _ = synthetic_scan(layers=8)
    ring = rings_from_scan_order(xyz, layers=6)
    assert (ring == -1).any()


def test_rings_from_elevation_and_offsets_exact():
    rng = np.random.default_rng(0)
    angles = np.asarray(KITTI_VERTICAL_ANGLES_DEG)
    offsets = np.asarray(KITTI_VERTICAL_OFFSETS_M)
    ring = rng.integers(0, 64, 5000)
    reach = rng.uniform(2.0, 80.0, 5000)
    az = rng.uniform(-np.pi, np.pi, 5000)
    z = offsets[ring] + reach * np.tan(np.deg2rad(angles[ring]))
    xyz = np.stack([reach * np.cos(az), reach * np.sin(az), z], axis=1)
    np.testing.assert_array_equal(rings_from_elevation_and_offsets(xyz, angles, offsets), ring)
    with pytest.raises(ValueError, match='offsets_m'):
        rings_from_elevation_and_offsets(xyz, angles, offsets[:3])


def test_kitti_model_is_opt_in():
    assert LidarModel().default_intensity
    assert SceneConfig().ego_hood == ()
    assert not kitti_hdl64e().default_intensity
    scene = kitti_scene(density=0.3)
    scene.validate()
    assert scene.density == 0.3 and not scene.ego_body and scene.ego_hood
    assert SceneConfig().street_clutter == 0.0 < scene.street_clutter
    with pytest.raises(SceneConfigError, match='street_clutter'):
        SceneConfig(street_clutter=-1.0).validate()
    with pytest.raises(SceneConfigError, match='layer_gains'):
        SceneConfig(lidar=LidarModel(layer_gains=(-1.0,))).validate()
    with pytest.raises(SceneConfigError, match='ego_hood'):
        SceneConfig(ego_hood=(1.0, 0.0, 0.0, 1.0, 0.0, 1.0)).validate()
    with pytest.raises(SceneConfigError, match='vertical_offsets_m'):
        SceneConfig(lidar=LidarModel(vertical_angles_deg=(0.0, 1.0),
                                     vertical_offsets_m=(0.1,))).validate()


def test_bad_sources(tmp_path):
    config = load_preset('kitti')
    with pytest.raises(RealismError, match='unknown real kind'):
        next(real_scans('nope:/tmp', config))
    with pytest.raises(RealismError, match='sim:SEEDS'):
        next(sim_scans('kitti:/tmp', config))
    # A number that is not one names the source and the field, as a VolmapError (one line).
    with pytest.raises(RealismError, match=r"'sim:1:x'.*FRAMES must be an integer"):
        next(sim_scans('sim:1:x', config))
    (tmp_path / 'velodyne' / '0000').mkdir(parents=True)
    with pytest.raises(RealismError, match='the stride must be an integer'):
        next(real_scans(f'tracking:{tmp_path}:0000::2x', config))
    (tmp_path / 'velodyne' / '0000' / 'notes.bin').touch()
    with pytest.raises(RealismError, match="a scan name must be an integer, got 'notes'"):
        next(real_scans(f'tracking:{tmp_path}:0000', config))
    assert issubclass(RealismError, VolmapError)


def test_statistics_real_against_sim():
    if not (TRACKING / 'velodyne' / '0000' / '000000.bin').exists():
        pytest.skip(f'real KITTI tracking data not found at {TRACKING} (expected '
                    '../shared/data/real beside the repository)')
    config = load_preset('kitti')
    real = collect(real_scans(f'tracking:{TRACKING}::0', config), config)
    sim = collect(sim_scans('sim:3:1', config, kitti_scene()), config)
    assert real['frames'] == 1 and sim['frames'] == 1
    # The scan order gives all 64 lasers; the measured lasers and offsets find them again,
    # the nominal elevations of the preset almost never do near the car.
    assert sum(v > 0 for v in real['points_per_ring']) == 64
    assert real['ring_from_measured_lasers_correct']['0-10 m'] > 0.99
    assert real['ring_from_elevation_correct']['0-10 m'] < 0.1
    assert sim['ring_from_elevation_correct']['0-10 m'] == 1.0   # the ring field is kept
    assert 1.6 < real['sensor_height_m'] < 1.8
    for side in (real, sim):
        assert 0.2 < side['ground_share'] < 0.9
        assert len(side['occupancy_per_channel']) == config.grid.channels
        for histogram in side['intensity_histogram_by_range'].values():
            assert sum(histogram) == pytest.approx(1.0) or sum(histogram) == 0
    assert sum(v for k, v in real['points_per_class'].items() if k != 'background') > 0
    text = format_report(real, sim, config.sensors[0].vertical_angles_deg)
    assert 'ring 63' in text and 'intensity histogram' in text


def test_command_prints_and_writes_json(tmp_path, capsys):
    if not (TRACKING / 'velodyne' / '0000' / '000000.bin').exists():
        pytest.skip(f'real KITTI tracking data not found at {TRACKING} (expected '
                    '../shared/data/real beside the repository)')
    from volmap_ros.cli import main
    out = tmp_path / 'gap.json'
    assert main(['sim-vs-real', '--preset', 'kitti', '--real', f'tracking:{TRACKING}::10',
                 '--sim', 'sim:4:1', '--realistic', '--json', str(out)]) == 0
    assert 'points per frame in the ROI' in capsys.readouterr().out
    data = json.loads(out.read_text())
    assert data['real']['frames'] == 1 and data['sim']['frames'] == 1
    assert main(['sim-vs-real', '--preset', 'cocoon', '--real', f'tracking:{TRACKING}',
                 '--sim', 'sim:4:1']) == 2


def test_ring_sources_carry_the_scan_order_lasers():
    """kitti-rings: gives every point of a real scan its laser from the scan order."""
    from volmap_ros.data.kitti import read_velodyne, rings_from_scan_order
    from volmap_ros.data.sources import open_source

    scans = REAL / 'kitti_object' / 'training'
    if not (scans / 'velodyne').is_dir():
        pytest.skip(f'real KITTI object frames not found at {scans}')
    config = load_preset('kitti')
    (frame,) = open_source(f'kitti-rings:{scans}:0', config)
    cloud = read_velodyne(scans / 'velodyne' / '000000.bin')
    ring = rings_from_scan_order(np.stack([cloud['x'], cloud['y'], cloud['z']], axis=1), 64)
    assert ring.min() >= 0 and len(frame) == cloud.shape[0]
    np.testing.assert_array_equal(frame.points.ring, ring.astype(np.uint16))
