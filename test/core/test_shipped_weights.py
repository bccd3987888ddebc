"""The weights shipped in the package: small, self-describing, and as good as the model card says.

The cocoon weights are scored on a freshly simulated held-out sequence: seeds 9100-9111, never
used for training (1000-1999) or for choosing the epoch (5000-5039), and distinct from the model
card's own test seeds (9000-9049). Targets (the paper's cocoon figures): car IoU >= 85 %, truck
IoU >= 65 %, on the raw points.
"""

import numpy as np
import pytest

from helpers import REAL_DATA
from volmap_ros.config import apply_overrides, config_to_dict, load_preset
from volmap_ros.data.sources import open_source, SourceOptions
from volmap_ros.learning.evaluation import evaluate_frames
from volmap_ros.model import load_model, shipped_weights_path
from volmap_ros.pipeline import VolMapPipeline

pytestmark = [pytest.mark.slow]

HELD_OUT = 'sim:9100-9111:5'
TRAINING_SEEDS = range(1000, 2000)
REAL = REAL_DATA


@pytest.mark.parametrize('preset', ['cocoon', 'kitti'])
def test_shipped_weights_are_small_and_describe_themselves(preset):
    path = shipped_weights_path(preset)
    assert path.is_file(), f'no shipped weights at {path}'
    assert path.stat().st_size < 5e6
    model, checkpoint = load_model(path)
    config = load_preset(preset)
    assert tuple(checkpoint['model_config']['widths']) == (12, 24, 48, 96)
    assert checkpoint['class_names'] == list(config.class_names)
    assert checkpoint['rig']['grid'] == config_to_dict(config)['grid']
    assert 'optimizer' not in checkpoint['extra']
    training = checkpoint['extra']['training']
    assert training['sources']['preset'] == preset
    for spec in training['sources']['train']:  # the held-out seeds were never trained on
        if spec.startswith('sim:'):
            first, _, last = spec.split(':')[1].partition('-')
            assert int(last or first) < 9000
    # The node's loader accepts them for the preset (channels, classes); fp32: the precision
    # decision is core/test_precision.py's.
    VolMapPipeline.from_config(apply_overrides(config, ['model.precision:=fp32']))


def test_cocoon_weights_meet_the_paper_targets_on_held_out_frames():
    config = load_preset('cocoon')
    model, _ = load_model(shipped_weights_path('cocoon'))
    frames = list(open_source(HELD_OUT, config, SourceOptions(workers=2)))
    assert len(frames) == 60
    pipeline = VolMapPipeline.from_model(config, model, 'eager')
    result = evaluate_frames({config.sensor_names: pipeline}, frames, config)
    evaluation = result[config.sensor_names]
    iou = dict(zip(config.class_names, evaluation.confusion.iou()))
    table = evaluation.confusion.table(config.class_names)
    assert evaluation.confusion.matrix[config.class_names.index('truck')].sum() > 1000, table
    assert iou['car'] >= 0.85, table
    assert iou['truck'] >= 0.65, table
    for name in ('van', 'pedestrian', 'cyclist'):  # reported, and clearly learnt
        assert np.isnan(iou[name]) or iou[name] > 0.3, table


def test_kitti_weights_segment_a_real_kitti_frame():
    scan = REAL / 'kitti_object' / 'training'
    if not (scan / 'velodyne').is_dir():
        pytest.skip(f'real KITTI object frames not found at {scan} (expected ../shared/data/real '
                    'beside the repository)')
    config = load_preset('kitti')
    model, _ = load_model(shipped_weights_path('kitti'))
    frames = list(open_source(f'kitti:{scan}', config))
    pipeline = VolMapPipeline.from_model(config, model, 'eager')
    evaluation = evaluate_frames({config.sensor_names: pipeline}, frames, config)
    evaluation = evaluation[config.sensor_names]
    # These frames are of drives that training never saw: the figures go to the model card,
    # whatever they are; here the network must at least keep the real background background.
    assert evaluation.confusion.iou()[0] > 0.8, evaluation.confusion.table(config.class_names)


@pytest.mark.parametrize('spec', ['kitti:kitti_object/training',
                                  'semantickitti:semantickitti/sequences/00',
                                  'squeezeseg:squeezeseg'])
def test_kitti_weights_are_above_the_geometric_floor_for_car(spec):
    """The shipped KITTI configuration (kitti.pt with the preset's ground filter) labels cars
    better than the no-learning floor on each real source of other drives (model card)."""
    from volmap_ros.geometric import GeometricPipeline

    kind, _, folder = spec.partition(':')
    if not (REAL / folder).exists():
        pytest.skip(f'real frames not found at {REAL / folder} (../shared/data/real)')
    config = load_preset('kitti')
    model, _ = load_model(shipped_weights_path('kitti'))
    frames = list(open_source(f'{kind}:{REAL / folder}', config))
    pipelines = {'volmap': VolMapPipeline.from_model(config, model, 'eager'),
                 'geometric': GeometricPipeline(config)}
    car = config.class_names.index('car')
    iou = {name: evaluate_frames({config.sensor_names: p}, frames, config)[
        config.sensor_names].confusion.iou()[car] for name, p in pipelines.items()}
    assert iou['volmap'] > iou['geometric'], iou
