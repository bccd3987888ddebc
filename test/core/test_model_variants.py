"""VolMapNet's cheaper variants (issue #25): today's network unchanged by default, each variant
built, counted, saved, trained and run on every engine; the sweep and Pareto tools."""

from __future__ import annotations

import dataclasses
import importlib.util
import json
from pathlib import Path
import sys

import numpy as np
import pytest
import torch
from torch.utils.flop_counter import FlopCounterMode

from volmap_ros.config import config_to_dict, load_preset
from volmap_ros.inference import make_engine, PrecisionAssets
from volmap_ros.model import (load_model, load_weights, network_section, NetworkConfigError,
                              save_checkpoint, VARIANT_FIELDS,
                              variant_fields, VolMapNet, VolMapNetConfig, with_point_head)

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / 'tools'))

import pareto_plot  # noqa: E402, I100 - the tools folder, put on the path above
import sweep_latency  # noqa: E402

VARIANTS = {
    'separable': {'conv': 'separable'},
    'groups2': {'groups': 2, 'widths': (4, 8, 8, 16)},
    'stem2': {'stem_stride': 2},
    'level_convs': {'level_convs': (1, 2, 3, 1)},
    'reduce_first': {'reduce_first': True},
    'all': {'conv': 'separable', 'stem_stride': 2, 'level_convs': (1, 1, 2, 2),
            'reduce_first': True},
}


def small(in_channels: int = 4, point_head: bool = False, **fields) -> VolMapNet:
    torch.manual_seed(0)
    fields.setdefault('widths', (4, 8, 8, 16))
    model = VolMapNet(VolMapNetConfig(in_channels=in_channels, num_classes=6, **fields))
    return (with_point_head(model) if point_head else model).eval()


def test_defaults_are_todays_network_and_its_checkpoint_section():
    net = VolMapNetConfig()
    assert (net.conv, net.groups, net.stem_stride, net.level_convs, net.reduce_first) == (
        'full', 1, 1, (2, 2, 2, 2), False)
    section = network_section(VolMapNet())
    assert not set(VARIANT_FIELDS) & set(section)  # the model_config of before the variants
    assert VolMapNetConfig.from_section(section) == net
    model = VolMapNet()
    assert model.stem is None and len(model.enc0) == 2 and len(model.up0.fuse) == 2


def test_shipped_weights_load_strictly_and_keep_their_section():
    config = load_preset('kitti')
    model, checkpoint, _path = load_weights(config)
    assert network_section(model) == checkpoint['model_config']
    # load_state_dict is strict: every key of the shipped weights is a key of today's network.
    assert set(model.state_dict()) == set(checkpoint['state_dict'])


@pytest.mark.parametrize('name', sorted(VARIANTS))
@pytest.mark.parametrize('height, width', [(37, 23), (16, 16), (1, 1)])
def test_variants_keep_any_size_and_the_full_resolution_outputs(name, height, width):
    model = small(point_head=True, **VARIANTS[name])
    x = torch.rand(2, 4, height, width)
    with torch.no_grad():
        logits, features = model(x, return_features=True)
        cell_logits, cell_term = model.head_inputs(x)
    assert logits.shape == (2, 6, height, width)
    assert features.shape == (2, model.config.widths[0], height, width)
    assert cell_term.shape == (2, height, width, model.config.point_hidden)
    assert torch.equal(cell_logits, logits)


@pytest.mark.parametrize('name', sorted(VARIANTS))
def test_gflop_matches_an_independent_count(name):
    model = small(in_channels=10, **VARIANTS[name])
    with FlopCounterMode(display=False) as counter, torch.no_grad():
        model(torch.zeros(1, 10, 37, 23))
    assert model.gflop(37, 23) == pytest.approx(counter.get_total_flops() / 1e9, rel=1e-9)


def test_variants_cost_less_where_they_should():
    base = VolMapNet(VolMapNetConfig(in_channels=10)).gflop(160, 112)
    for fields in ({'conv': 'separable'}, {'groups': 2}, {'stem_stride': 2},
                   {'level_convs': (1, 2, 2, 2)}, {'reduce_first': True},
                   {'widths': (8, 16, 32, 64)}):
        assert VolMapNet(VolMapNetConfig(in_channels=10, **fields)).gflop(160, 112) < base
    separable = VolMapNet(VolMapNetConfig(conv='separable'))
    assert any(m.groups == m.in_channels > 1 for m in separable.modules()
               if isinstance(m, torch.nn.Conv2d))  # depthwise
    grouped = VolMapNet(VolMapNetConfig(in_channels=10, groups=2))
    assert grouped.enc0[0][0].groups == 2 and grouped.enc1[0][0].groups == 2
    assert VolMapNet(VolMapNetConfig(in_channels=5, groups=2)).enc0[0][0].groups == 1


@pytest.mark.parametrize('fields, field', [
    ({'conv': 'winograd'}, 'conv'), ({'groups': 5}, 'groups'),
    ({'groups': 2, 'conv': 'separable'}, 'groups'), ({'stem_stride': 4}, 'stem_stride'),
    ({'level_convs': (2, 2, 2)}, 'level_convs'), ({'level_convs': (0, 2, 2, 2)}, 'level_convs'),
    ({'widths': (8, 16, 32)}, 'widths')])
def test_bad_fields_are_named(fields, field):
    with pytest.raises(NetworkConfigError, match=field):
        VolMapNetConfig(**fields)


def test_variant_fields_of_the_train_flag():
    assert variant_fields({'conv': 'separable', 'level_convs': [1, 2, 2, 2]}) == {
        'conv': 'separable', 'level_convs': (1, 2, 2, 2)}
    with pytest.raises(NetworkConfigError, match='kernel'):
        variant_fields({'kernel': 5})
    with pytest.raises(NetworkConfigError, match='stem_stride'):
        variant_fields({'stem_stride': 3})


def test_variant_checkpoint_round_trip(tmp_path):
    config = load_preset('cocoon')
    model = small(point_head=True, **VARIANTS['all'])
    path = tmp_path / 'variant.pt'
    save_checkpoint(path, model, class_names=config.class_names, rig=config_to_dict(config))
    loaded, checkpoint = load_model(path)
    assert loaded.config == model.config
    section = checkpoint['model_config']
    assert section['conv'] == 'separable' and section['stem_stride'] == 2
    assert 'groups' not in section  # a default variant field stays out
    x = torch.rand(1, 4, 21, 30)
    with torch.no_grad():
        assert torch.equal(loaded(x), model(x))


ENGINES = [('eager', 'fp32'), ('onnxruntime', 'fp32'), ('openvino', 'fp32'),
           ('openvino', 'bf16')]


@pytest.mark.parametrize('backend, precision', ENGINES)
def test_variants_run_on_every_engine_with_the_point_head(backend, precision):
    from volmap_ros.inference import available_backends
    from volmap_ros.precision import cpu_precisions

    if backend not in available_backends() or precision not in ('fp32', *cpu_precisions()):
        pytest.skip(f'{backend} at {precision} cannot run on this machine')
    shape = (4, 24, 20)
    for name in ('all', 'groups2'):
        model = small(point_head=True, **VARIANTS[name])
        # strict: an engine that disagrees with eager on the check volume raises
        engine = make_engine(model, backend, shape, strict=True, precision=precision)
        assert engine.precision == precision
        label, probability, cell_term = engine.point_inputs(
            np.random.default_rng(0).random(shape, dtype=np.float32))
        assert label.shape == probability.shape == shape[1:]
        assert cell_term.shape[-1] == model.config.point_hidden


@pytest.mark.skipif(importlib.util.find_spec('nncf') is None, reason='int8 needs nncf')
def test_int8_of_a_variant_through_the_export_path(tmp_path):
    shape = (4, 24, 20)
    model = small(point_head=True, **VARIANTS['all'])
    volumes = [np.random.default_rng(i).random(shape, dtype=np.float32) for i in range(4)]
    ir = sweep_latency.quantized_ir(model, shape, volumes, tmp_path, 'all')
    engine = make_engine(model, 'openvino', shape, precision='int8',
                         assets=PrecisionAssets(int8=ir))
    assert engine.precision == 'int8' and len(engine.point_inputs(volumes[0])) == 3


def test_train_records_the_variant(tmp_path, capsys):
    from volmap_ros import cli

    run = tmp_path / 'run'
    assert cli.main(['train', '--preset', 'cocoon', '--data', 'toy:1:2', '--epochs', '1',
                     '--batch-size', '2', '--threads', '1', '--no-cache', '--widths',
                     '2,2,2,2', '--net-option', 'conv=separable', '--net-option',
                     'level_convs=[1, 2, 2, 2]', '--net-option', 'stem_stride=2',
                     '--point-head', 'joint', '--output', str(run)]) == 0
    model, checkpoint = load_model(run / 'model.pt')
    assert (model.config.conv, model.config.level_convs, model.config.stem_stride) == (
        'separable', (1, 2, 2, 2), 2)
    assert model.config.has_point_head
    assert checkpoint['model_config']['conv'] == 'separable'
    assert cli.main(['train', '--preset', 'cocoon', '--data', 'toy:1:2', '--net-option',
                     'kernel=5', '--output', str(tmp_path / 'bad')]) == 2
    # A resume under another variant is refused by name, not by a state_dict mismatch.
    resumed = ['train', '--preset', 'cocoon', '--data', 'toy:1:2', '--epochs', '2',
               '--batch-size', '2', '--threads', '1', '--no-cache', '--widths', '2,2,2,2',
               '--point-head', 'joint', '--resume', str(run / 'last.pt'),
               '--output', str(tmp_path / 'resumed')]
    capsys.readouterr()
    assert cli.main(resumed + ['--net-option', 'conv=separable']) == 2
    assert 'network variant' in capsys.readouterr().err
    assert cli.main(resumed) == 2
    assert "'stem_stride': 2" in capsys.readouterr().err


def test_sweep_variants_file_and_table(tmp_path):
    path = tmp_path / 'variants.yaml'
    path.write_text('today: {}\nsmall:\n  widths: [8, 16, 32, 64]\n  reduce_first: true\n'
                    'trained:\n  weights: {cocoon: x.pt}\n')
    variants = sweep_latency.read_variants(path)
    assert [v.name for v in variants] == ['today', 'small', 'trained']
    assert variants[1].fields == {'widths': (8, 16, 32, 64), 'reduce_first': True}
    assert variants[2].weights == {'cocoon': 'x.pt'}
    path.write_text('bad:\n  kernel: 5\n')
    with pytest.raises(sweep_latency.BenchError, match='kernel'):
        sweep_latency.read_variants(path)
    assert {v.name for v in sweep_latency.read_variants(None)} >= {'today', 'separable', 'stem2'}


def test_sweep_times_variants_interleaved_on_a_preset():
    import argparse

    variants = [sweep_latency.Variant('today', {'widths': (4, 4, 8, 8)}, {}),
                sweep_latency.Variant('sep', {'widths': (4, 4, 8, 8), 'conv': 'separable'}, {})]
    options = argparse.Namespace(frames=1, seed=0, point_head='on', cycles=2, warmup=0,
                                 block=1)
    entry = sweep_latency.sweep_preset('cocoon', variants, ['eager', 'openvino'], options)
    for name in ('today', 'sep'):
        row = entry['variants'][name]
        assert row['point_head'] and row['gflop'] > 0
        for engine in ('eager', 'openvino'):
            assert row['engines'][engine]['total']['cycles'] == 2
    assert entry['variants']['sep']['gflop'] < entry['variants']['today']['gflop']
    results = {'presets': ['cocoon'], 'engines': ['eager', 'openvino'], 'cycles': 2,
               'threads': 1, 'cpu': 'test', 'env': {}, 'cocoon': entry}
    table = sweep_latency.format_table(results)
    assert 'sep' in table and 'openvino' in table


def sweep_document(latencies: dict[str, float]) -> dict:
    return {'presets': ['kitti'], 'cpu': 'test', 'env': {}, 'kitti': {'variants': {
        name: {'gflop': ms / 10, 'engines': {'openvino': {'total': {
            'median_ms': ms, 'p95_ms': ms * 1.2}}}} for name, ms in latencies.items()}}}


def test_pareto_front_and_the_fastest_within_half_a_point(tmp_path):
    sweep = sweep_document({'today': 10.0, 'a': 6.0, 'b': 7.0, 'c': 8.0, 'slow': 12.0})
    ious = tmp_path / 'ious.csv'
    ious.write_text('variant,preset,miou,car,pedestrian\n'
                    'today,kitti,60,80,40\n'  # percent
                    'a,kitti,0.50,0.70,0.30\n'
                    'b,kitti,0.598,0.799,0.396\n'  # within 0.5 points per class
                    'c,kitti,0.61,0.82,0.40\n'
                    'slow,kitti,0.59,0.79,0.39\n')
    table = pareto_plot.read_ious(ious)
    assert table['today']['kitti']['classes']['car'] == pytest.approx(0.8)
    rows = pareto_plot.points(sweep, table, 'kitti', 'openvino')
    assert pareto_plot.pareto_front(rows) == ['a', 'b', 'c']
    assert pareto_plot.fastest_within(rows, 0.5) == 'b'
    assert pareto_plot.fastest_within(rows, 0.1) == 'c'


def test_retrainings_of_today_give_the_floor_per_class(tmp_path):
    sweep = sweep_document({'today': 10.0, 'a': 6.0, 'b': 7.0})
    ious = tmp_path / 'ious.csv'
    ious.write_text('variant,preset,miou,car,pedestrian\n'
                    'today,kitti,60,80,40\n'
                    'today@seed1,kitti,58,76,44\n'  # no latency: not a variant of its own
                    'a,kitti,57,77,39\n'  # pedestrian below both trainings
                    'b,kitti,59,76,41\n')
    table = pareto_plot.read_ious(ious)
    rows = pareto_plot.points(sweep, table, 'kitti', 'openvino')
    assert [r['variant'] for r in rows] == ['a', 'b', 'today']
    trainings = pareto_plot.retrainings(table, 'kitti')
    assert [t['variant'] for t in trainings] == ['today', 'today@seed1']
    floor = pareto_plot.training_floor(trainings)
    assert floor == pytest.approx({'car': 0.76, 'pedestrian': 0.40, 'miou': 0.58})
    assert pareto_plot.fastest_above(rows, floor) == 'b'
    assert pareto_plot.fastest_within(rows, 0.5) == 'today'
    text = pareto_plot.format_table(sweep, table, 'openvino', 0.5)
    assert 'car 76.0-80.0, pedestrian 40.0-44.0' in text
    assert 'fastest at or above the lowest of those per class: b' in text
    assert pareto_plot.retrainings({'today': table['today']}, 'kitti') == []


@pytest.mark.skipif(importlib.util.find_spec('matplotlib') is None,
                    reason='the plot needs matplotlib (test extras)')
def test_pareto_plot_writes_a_png(tmp_path):
    sweep = tmp_path / 'sweep.json'
    sweep.write_text(json.dumps(sweep_document({'today': 10.0, 'a': 6.0})))
    ious = tmp_path / 'ious.json'
    ious.write_text(json.dumps({'today': {'kitti': {'miou': 0.6, 'classes': {'car': 0.8}}},
                                'today@seed1': {'kitti': 0.58}, 'a': {'kitti': 0.55}}))
    out = tmp_path / 'plot.png'
    assert pareto_plot.main([str(sweep), str(ious), '--out', str(out)]) == 0
    assert out.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'


def test_with_point_head_keeps_the_variant():
    model = small(**VARIANTS['all'])
    headed = with_point_head(model)
    assert dataclasses.replace(headed.config, point_hidden=0, point_features=0) == model.config
