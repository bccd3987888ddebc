"""Statistics of a few hundred simulated cocoon frames, printed and bounded by the physics.

Run with ``-s`` to see the printout.
"""

from __future__ import annotations

import numpy as np
import pytest

from volmap_ros.config import load_preset
from volmap_ros.sim import SceneConfig, Simulator
from volmap_ros.sim.stats import SequenceStats

pytestmark = [pytest.mark.slow]

FRAMES = 60


@pytest.fixture(scope='module')
def stats():
    config = load_preset('cocoon')
    sim = Simulator(config, SceneConfig(density=0.5), seed=11)
    collected = SequenceStats(config, sim.ground)
    for frame in sim.frames(FRAMES):
        collected.add(frame)
    print(f'\n{FRAMES} cocoon frames, density 0.5, seed 11\n{collected.format()}')
    return config, collected.summary()


def test_nothing_beyond_max_range_or_closer_than_min_range(stats):
    _, s = stats
    assert s['max_range_excess'] <= 0.0
    assert s['min_range_margin'] >= 0.0
    beyond = [k for k, v in s['range_histogram'].items() if v and float(k.split('-')[0]) >= 80]
    assert not beyond


def test_no_point_below_the_ground_surface(stats):
    _, s = stats
    assert s['below_ground_points'] == 0
    # Only range noise (sigma 2 cm) pushes returns into the surfaces they hit.
    assert s['min_height_above_ground'] > -0.2


def test_points_per_frame_and_per_class(stats):
    config, s = stats
    rays = sum(sen.layers * round(sen.horizontal_fov_deg / sen.horizontal_resolution_deg)
               for sen in config.sensors)
    assert 0.4 * rays < s['points_per_frame'] < rays
    assert s['points_per_frame_min'] > 0.25 * rays
    per_class = s['class_points_per_frame']
    assert per_class['background'] > 0.2 * s['points_per_frame']
    for name in ('car', 'van', 'truck', 'pedestrian', 'cyclist'):
        assert per_class[name] > 0, name
    assert per_class['car'] > per_class['pedestrian']
    # Every sensor contributes about its share.
    shares = np.array(list(s['sensor_points_per_frame'].values())) / s['points_per_frame']
    assert shares.min() > 0.1


def test_objects_are_seen_by_one_or_several_sensors(stats):
    _, s = stats
    assert s['visible_objects_per_frame'] > 10
    assert 0.2 < s['multi_sensor_fraction'] < 0.95
    assert s['near_boxes_seen_fraction'] > 0.6


def test_ranges_follow_the_rig(stats):
    _, s = stats
    hist = np.array(list(s['range_histogram'].values()), dtype=np.float64)
    # Most returns are within 30 m (low-mounted, nearly horizontal layers in traffic) ...
    assert hist[:6].sum() > 0.6 * hist.sum()
    # ... yet the far field to 80 m is populated.
    assert hist[10:16].sum() > 0.01 * hist.sum()
