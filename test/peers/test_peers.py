"""The peer plumbing (issue #13): registry, checkpoints of every kind, PeerPipeline, training
and evaluation with --model. A tiny test peer (test/peer_fixtures.py) stands in for the real
ones; the real peers' smoke trainings run when their modules are in the checkout."""

from __future__ import annotations

import importlib.util

import numpy as np
from peer_fixtures import register, TinyBev, TinyBevConfig
import pytest
import torch

from volmap_ros.config import config_to_dict, load_preset
from volmap_ros.data.frames import split_by_sensor
from volmap_ros.data.toy import toy_frames
from volmap_ros.learning.evaluation import evaluate_model
from volmap_ros.learning.training import train, TrainingError, TrainOptions
from volmap_ros.model import (checkpoint_kind, load_checkpoint, load_model, save_checkpoint,
                              shipped_weights_path, WeightsError)
from volmap_ros.peers import (load_network, load_network_weights, make_peer, MODEL_KINDS,
                              PeerError, PEERS)
from volmap_ros.peers.base import gather_labels, Projected
from volmap_ros.peers.pipeline import PeerPipeline

REAL_PEERS = {'squeezeseg': 'volmap_ros/peers/squeezeseg.py',
              'pointnet2': 'volmap_ros/peers/pointnet2.py'}
TINY_OVERRIDES = {
    'squeezeseg': {'cols': 32, 'squeeze_width': 2, 'crf_iterations': 1},
    'pointnet2': {'num_points': 128, 'npoints': (32, 16, 8, 4), 'nsamples': (4, 4, 4, 4),
                  'sa_mlps': ((8,), (8,), (8,), (8,)), 'fp_mlps': ((8,), (8,), (8,), (8,)),
                  'head_width': 8},
}
"""Smoke sizes of the real peers (fields of their configs; tried on copies of h3's and h4's
files: 1 training step each)."""


@pytest.fixture(scope='module')
def kitti():
    register()
    return load_preset('kitti')


@pytest.fixture(scope='module')
def frames(kitti):
    return toy_frames(kitti, 3, seed=0, ground_points=400)


def options(tmp_path, **overrides):
    values = {'epochs': 1, 'batch_size': 2, 'optimizer': 'adam', 'lr': 1e-2, 'progress': False,
              'output': str(tmp_path / 'run'), 'threads': 1, 'model': 'tinybev'}
    values.update(overrides)
    return TrainOptions(**values)


def test_registry_names_the_peers_and_the_missing_file(kitti):
    assert MODEL_KINDS == ('volmap', 'squeezeseg', 'pointnet2')
    assert 'squeezeseg' in PEERS and 'tinybev' in PEERS and 'volmap' not in PEERS
    with pytest.raises(PeerError, match='unknown peer kind'):
        PEERS['nope']
    for kind, path in REAL_PEERS.items():
        if importlib.util.find_spec(f'volmap_ros.peers.{kind}') is None:
            with pytest.raises(PeerError, match=path):
                PEERS[kind]
    model = make_peer('tinybev', kitti, hidden=3, extent_m=[20.0, 30.0])
    assert model.config.hidden == 3 and model.config.extent_m == (20.0, 30.0)
    with pytest.raises(PeerError, match='widths'):
        make_peer('tinybev', kitti, widths=(1, 2))


def test_checkpoint_round_trip_and_kind_dispatch(tmp_path, kitti, frames):
    model = make_peer('tinybev', kitti, hidden=3).eval()
    path = tmp_path / 'tinybev_kitti.pt'
    save_checkpoint(path, model, class_names=kitti.class_names, rig=config_to_dict(kitti))
    checkpoint = load_checkpoint(path)
    assert checkpoint['model_config']['kind'] == 'tinybev' == checkpoint_kind(checkpoint)
    loaded, _ = load_network(path)
    assert isinstance(loaded, TinyBev) and loaded.config == model.config
    projected = model.project(frames[0].points)
    inputs = torch.from_numpy(projected.inputs)[None]
    extra = {k: torch.from_numpy(v)[None] for k, v in projected.extra.items()}
    with torch.no_grad():
        np.testing.assert_allclose(loaded(inputs, **extra).numpy(),
                                   model(inputs, **extra).numpy(), rtol=1e-6)
    assert load_network_weights(kitti, 'tinybev', path)[0].config == model.config
    with pytest.raises(WeightsError, match="'tinybev' network, not 'volmap'"):
        load_network_weights(kitti, 'volmap', path)
    with pytest.raises(WeightsError, match='--model tinybev'):
        load_model(path)
    # A VolMapNet checkpoint has no kind and loads through the same loader.
    volmap, _ = load_network(shipped_weights_path('kitti'))
    assert type(volmap).__name__ == 'VolMapNet'
    assert shipped_weights_path('kitti', 'squeezeseg').name == 'squeezeseg_kitti.pt'


def test_default_targets_and_backprojection():
    index = np.array([0, 0, 0, 2, -1, 2], np.int64)
    labels = np.array([1, 1, 3, 255, 4, 2], np.uint8)
    # The default target is the package's majority vote (volume.cell_labels), as int64.
    net = TinyBev(TinyBevConfig(num_classes=5))
    target = net.position_targets(Projected(np.zeros((1, 4), np.float32), index), labels)
    assert target.dtype == np.int64
    np.testing.assert_array_equal(target, [1, 255, 2, 255])
    logits = np.array([[0.0, 5.0, 0.0, 0.0], [1.0, 0.0, 0.0, 3.0]], np.float32)
    got, confidence = gather_labels(index, logits)
    np.testing.assert_array_equal(got, [1, 1, 1, 0, 255, 0])
    assert confidence[4] == 0 and np.isclose(confidence[0], 1 / (1 + np.exp(-1)))


def test_pipeline_labels_every_point_on_eager(kitti, frames):
    model = make_peer('tinybev', kitti).eval()
    pipeline = PeerPipeline(kitti, model, 'eager')
    result = pipeline.segment(split_by_sensor(frames[0], kitti))
    assert result.labels.shape == frames[0].labels.shape == result.cell_index.shape
    assert set(result.timings_ms) >= {'fusion', 'projection', 'inference', 'backproject'}
    evaluation = evaluate_model(model, kitti, frames[:1])[kitti.sensor_names]
    assert evaluation.frames == 1 and evaluation.confusion.points > 0


def test_smoke_training_of_the_tiny_peer_and_resume(tmp_path, kitti, frames):
    result = train(kitti, frames, frames[:1], options(tmp_path))
    assert isinstance(result.model, TinyBev)
    assert result.history[0]['val_points'] > 0 and np.isfinite(result.history[0]['loss'])
    checkpoint = load_checkpoint(result.export_path)
    assert checkpoint['model_config']['kind'] == 'tinybev'
    assert checkpoint['extra']['training']['options']['model'] == 'tinybev'
    resumed = train(kitti, frames, frames[:1], options(tmp_path, epochs=2,
                                                       resume=str(result.last_path)))
    assert [h['epoch'] for h in resumed.history] == [0, 1]
    with pytest.raises(TrainingError, match="'tinybev' network, not --model volmap"):
        train(kitti, frames, [], options(tmp_path, model='volmap',
                                         resume=str(result.last_path)))


@pytest.mark.parametrize('kind', sorted(REAL_PEERS))
def test_smoke_training_of_the_real_peers(tmp_path, kitti, frames, kind):
    if importlib.util.find_spec(f'volmap_ros.peers.{kind}') is None:
        pytest.skip(f'{REAL_PEERS[kind]} is not in this checkout (its branch is not merged)')
    result = train(kitti, frames[:2], [], options(tmp_path, model=kind,
                                                  peer=TINY_OVERRIDES[kind]))
    assert type(result.model).KIND == kind  # loaded back from model.pt: the round trip
    assert result.model.config == make_peer(kind, kitti, **TINY_OVERRIDES[kind]).config
    assert np.isfinite(result.history[0]['loss'])


def test_cli_train_evaluate_bench_with_model(tmp_path, kitti, capsys):
    from volmap_ros import cli
    from volmap_ros.learning.bench import BenchOptions, run_peer_bench

    run = tmp_path / 'cli'
    assert cli.main(['train', '--preset', 'cocoon', '--model', 'tinybev', '--peer-option',
                     'hidden=3', '--peer-option', 'extent_m=[30, 30]', '--data', 'toy:1:2',
                     '--epochs', '1', '--batch-size', '2', '--threads', '1', '--no-cache',
                     '--output', str(run)]) == 0
    model, _ = load_network(run / 'model.pt')
    assert model.config.hidden == 3 and model.config.extent_m == (30, 30)
    assert cli.main(['evaluate', '--preset', 'cocoon', '--model', 'tinybev', '--weights',
                     str(run / 'model.pt'), '--data', 'toy:5:1', '--threads', '1',
                     '--backend', 'eager',
                     '--json', str(tmp_path / 'eval.json')]) == 0
    assert 'projection' in capsys.readouterr().out
    assert cli.main(['train', '--preset', 'cocoon', '--peer-option', 'hidden=3', '--data',
                     'toy:1:2', '--output', str(tmp_path / 'bad')]) == 2
    results = run_peer_bench(BenchOptions(
        presets=('cocoon',), cycles=2, warmup=0, threads=1, backend='eager',
        weights={'cocoon': str(run / 'model.pt')}, source='synthetic', frames=1, seed=0,
        model='tinybev'))
    assert results['cocoon']['backend'] == 'eager' and results['cocoon']['total']['cycles'] == 2
    assert set(results['cocoon']['stages']) >= {'decode', 'projection', 'inference'}


def test_the_node_and_segment_bag_pipeline_follows_the_checkpoint_kind(tmp_path, frames):
    import dataclasses

    from volmap_ros.peers.pipeline import pipeline_from_config
    from volmap_ros.pipeline import VolMapPipeline

    kitti = load_preset('kitti')
    path = tmp_path / 'tinybev_kitti.pt'
    save_checkpoint(path, make_peer('tinybev', kitti).eval(), class_names=kitti.class_names,
                    rig=config_to_dict(kitti))
    config = dataclasses.replace(kitti, model=dataclasses.replace(
        kitti.model, weights=str(path), backend='eager', threads=1))
    pipeline = pipeline_from_config(config)
    assert isinstance(pipeline, PeerPipeline) and pipeline.engine.name == 'eager'
    assert pipeline.segment({}).labels.shape == (0,)  # the node's warm-up
    result = pipeline.segment(split_by_sensor(frames[0], kitti))
    assert (result.labels < len(kitti.class_names)).any()
    shipped = dataclasses.replace(config, model=dataclasses.replace(config.model, weights=''))
    assert type(pipeline_from_config(shipped)) is VolMapPipeline
