"""The no-learning floor: connected components, a synthetic street, a real scan, the CLI."""

import json

import numpy as np
import pytest

from helpers import REAL_DATA
from volmap_ros.config import DEFAULT_CLASS_NAMES, load_preset
from volmap_ros.data.frames import split_by_sensor
from volmap_ros.data.sources import open_source
from volmap_ros.fusion import Points
from volmap_ros.geometric import connected_components, GeometricPipeline
from volmap_ros.learning.evaluation import scored_truth
from volmap_ros.metrics import ConfusionMatrix
from volmap_ros.volume import sliding_min, UNLABELLED

REAL = REAL_DATA
SEMANTICKITTI = REAL / 'semantickitti' / 'sequences' / '00'
CLASS = {name: i for i, name in enumerate(DEFAULT_CLASS_NAMES)}


def test_connected_components_8_neighbours():
    grid = np.zeros((5, 7), bool)
    grid[0, 0] = grid[1, 1] = True          # diagonal neighbours: one component
    grid[3, :] = True                       # a row
    grid[0, 6] = True                       # alone
    labels = connected_components(grid)
    assert labels[0, 0] == labels[1, 1] == 0
    assert (labels[3] == 21).all() and labels[0, 6] == 6
    assert (labels[~grid] == -1).all()
    spiral = np.zeros((9, 9), bool)
    spiral[0, :] = spiral[:, 8] = spiral[8, :] = spiral[2:, 0] = spiral[2, :7] = True
    assert len(np.unique(connected_components(spiral)[spiral])) == 1


def test_sliding_min():
    grid = np.full((4, 5), np.inf)
    grid[1, 2] = -1.0
    out = sliding_min(grid, 1)
    assert (out[0:3, 1:4] == -1.0).all() and np.isinf(out[3]).all()


def _box(rng, centre, size, count, z0=0.0):
    low = np.array([centre[0] - size[0] / 2, centre[1] - size[1] / 2, z0 + 0.05])
    return low + rng.uniform(0, 1, (count, 3)) * np.array([size[0], size[1], size[2] - 0.05])


def test_synthetic_street():
    """A sloping road with a car, a pedestrian, a cyclist and a long high wall."""
    rng = np.random.default_rng(3)
    config = load_preset('kitti')
    ground = np.stack([rng.uniform(2, 60, 20000), rng.uniform(-20, 20, 20000)], axis=1)
    slope = 0.02 * ground[:, 0]  # the road climbs 2 %
    parts = [np.column_stack([ground, slope + rng.normal(0, 0.02, ground.shape[0])])]
    labels = [np.zeros(ground.shape[0], np.uint8)]
    objects = [((20.0, 3.0), (4.3, 1.8, 1.5), 'car'),
               ((15.0, -4.0), (0.6, 0.6, 1.75), 'pedestrian'),
               ((30.0, -6.0), (1.8, 0.6, 1.7), 'cyclist'),
               ((40.0, 12.0), (20.0, 0.4, 3.0), 'background')]
    for centre, size, name in objects:
        points = _box(rng, centre, size, 600, z0=0.02 * centre[0])
        parts.append(points)
        labels.append(np.full(points.shape[0], CLASS[name], np.uint8))
    xyz = np.concatenate(parts).astype(np.float32)
    truth = np.concatenate(labels)
    n = xyz.shape[0]
    points = Points(xyz, np.full(n, 0.3, np.float32), np.zeros(n, np.uint16),
                    np.zeros(n, np.uint8), np.full(n, 64, np.uint16))
    result = GeometricPipeline(config).segment({config.sensor_names[0]: points})
    inside = result.cell_index >= 0
    assert (result.labels[~inside] == UNLABELLED).all()
    raised = xyz[:, 2] > 0.02 * xyz[:, 0] + 0.3  # above the ground band (0.25 m)
    for name in ('car', 'pedestrian', 'cyclist'):
        mine = truth == CLASS[name]
        assert (result.labels[mine & raised] == CLASS[name]).all(), name
        assert (result.labels[mine] == CLASS[name]).mean() > 0.8, name
    wall = (truth == 0) & raised
    assert wall.sum() > 500 and (result.labels[wall] == 0).all()
    road = truth == 0
    assert (result.labels[road & inside] == 0).mean() > 0.99


def test_real_scan():
    if not (SEMANTICKITTI / 'velodyne').is_dir():
        pytest.skip(f'real SemanticKITTI scan not found at {SEMANTICKITTI} (expected '
                    '../shared/data/real beside the repository)')
    config = load_preset('kitti')
    pipeline = GeometricPipeline(config)
    confusion = ConfusionMatrix(len(config.class_names))
    for frame in open_source(f'semantickitti:{SEMANTICKITTI}', config):
        result = pipeline.segment(split_by_sensor(frame, config))
        confusion.update(scored_truth(frame, result), result.labels)
    iou = confusion.iou()
    assert iou[0] > 0.9 and iou[CLASS['car']] > 0.3  # a floor: well below a trained model


def test_evaluate_cli_geometric(tmp_path):
    from volmap_ros.cli import main
    out = tmp_path / 'geometric.json'
    assert main(['evaluate', '--preset', 'kitti', '--model', 'geometric', '--data', 'toy:1:2',
                 '--threads', '1', '--workers', '1', '--json', str(out)]) == 0
    document = json.loads(out.read_text())
    assert document['weights'] == 'geometric' and document['frames'] == 2
    assert set(document['iou']) == set(DEFAULT_CLASS_NAMES)


def test_ground_filter_relabels_road_points():
    """A stand-in network that calls every cell car: with ``model.ground_filter`` the pipeline
    makes the road background and keeps the box above it car; without, everything is car."""
    import dataclasses

    from volmap_ros.pipeline import VolMapPipeline

    kitti = load_preset('kitti')
    rng = np.random.default_rng(4)
    road = np.column_stack([rng.uniform(5, 40, 3000), rng.uniform(-5, 5, 3000),
                            rng.normal(0, 0.02, 3000)])
    car = _box(rng, (20.0, 0.0), (4.0, 1.8, 1.5), 500)
    xyz = np.concatenate([road, car]).astype(np.float32)
    n = xyz.shape[0]
    points = Points(xyz, np.zeros(n, np.float32), np.zeros(n, np.uint16),
                    np.zeros(n, np.uint8), np.full(n, 64, np.uint16))

    class AllCar:
        name = 'all-car'

        def __call__(self, volume):
            shape = volume.shape[1:]
            return np.full(shape, CLASS['car'], np.uint8), np.ones(shape, np.float32)

    def run(ground_filter):
        config = dataclasses.replace(kitti, model=dataclasses.replace(
            kitti.model, ground_filter=ground_filter))
        return VolMapPipeline(config, AllCar()).segment({kitti.sensor_names[0]: points})

    plain, filtered = run(0.0), run(0.25)
    assert (plain.labels[plain.cell_index >= 0] == CLASS['car']).all()
    assert 'ground_filter' not in plain.timings_ms
    assert (filtered.labels[:3000] == 0).mean() > 0.99
    assert (filtered.labels[3000:][car[:, 2] > 0.3] == CLASS['car']).all()
    assert 'ground_filter' in filtered.timings_ms
