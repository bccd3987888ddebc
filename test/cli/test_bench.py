"""``volmap bench`` in a tiny configuration: the JSON it writes, not its timings."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import torch

from helpers import REAL_DATA
from volmap_ros import cli
from volmap_ros.benchmark import BenchError, latency_summary
from volmap_ros.cli.bench import parse_weights
from volmap_ros.config import load_preset
from volmap_ros.inference import AUTO_ORDER
from volmap_ros.learning.bench import load_peers, STAGES
from volmap_ros.sim.scans import real_scan_paths, synthetic_scan

pytestmark = [pytest.mark.slow]

TINY = ['--cycles', '5', '--warmup', '1', '--frames', '2', '--peak-size', '256']


@pytest.fixture
def run_bench(tmp_path: Path, capsys: pytest.CaptureFixture):
    """``volmap bench TINY --json FILE OPTIONS`` in this process (the command, not its process,
    is under test: no interpreter and PyTorch start per run); its JSON. The threads it sets
    are this process's again afterwards."""
    threads = torch.get_num_threads()

    def run(*options: str) -> dict:
        out = tmp_path / 'bench.json'
        code = cli.main(['bench', *TINY, '--json', str(out), *options])
        captured = capsys.readouterr()
        assert code == 0, f'{captured.out[-3000:]}\n{captured.err[-3000:]}'
        assert 'GFLOP/s' in captured.out and 'paper' in captured.out
        return json.loads(out.read_text())

    yield run
    torch.set_num_threads(threads)


def check_timing(entry: dict, what: str) -> None:
    assert set(entry) >= {'median_ms', 'p95_ms'}, what
    for key in ('median_ms', 'p95_ms'):
        assert isinstance(entry[key], float) and entry[key] >= 0.0, (what, key)
    assert entry['p95_ms'] >= entry['median_ms'], what


def check_preset(result: dict, preset: str, backends: tuple[str, ...]) -> None:
    r = result[preset]
    assert set(r['stages']) == set(STAGES)
    for stage in STAGES:
        check_timing(r['stages'][stage], f'{preset}.{stage}')
    check_timing(r['total'], f'{preset}.total')
    assert r['total']['median_ms'] >= r['stages']['inference']['median_ms']
    assert isinstance(r['gflop'], float) and 0.01 < r['gflop'] < 100
    assert isinstance(r['gflops'], float) and r['gflops'] > 0
    assert r['peak_share'] == pytest.approx(r['gflops'] / result['peak_gflops'])
    assert r['backend'] in backends
    assert r['model']['source'] in ('checkpoint', 'random-init')
    assert r['cycles'] == 5 and r['warmup'] == 1
    assert r['grid'] == list(load_preset(preset).grid.shape)
    assert r['points'] > 0


def test_bench_json_tiny(tmp_path: Path, run_bench) -> None:
    peers = tmp_path / 'peers.json'
    peers.write_text(json.dumps({'cocoon': {'a': {'median_ms': 40.0}, 'b': 20.0}}))
    # One thread: eager's two threads collapse beside the spinner of --busy-core.
    result = run_bench('--presets', 'cocoon,kitti', '--backend', 'eager',
                       '--peers', str(peers), '--busy-core', '--threads', '1')
    assert {'cocoon', 'kitti', 'peak_gflops', 'threads'} <= set(result)
    cocoon = result['cocoon']
    assert cocoon['best_peer'] == 'b'
    assert cocoon['ratio_to_best_peer'] == pytest.approx(cocoon['total']['median_ms'] / 20.0)
    assert result['kitti']['ratio_to_best_peer'] is None
    point = cocoon['point_stages']
    assert point['median_ms'] > 0 and 0 < point['memory_floor_ms'] < point['median_ms']
    assert set(point['floor_ms']) == set(point['stages']) and result['memcpy_gb_per_s'] > 0
    assert result['peaks']['fp32'] == result['peak_gflops']
    assert set(cocoon['peak_shares']) == set(result['peaks'])
    assert cocoon['busy_core']['ratio_to_idle'] > 0 and result['busy_core']
    assert cocoon['precision_decision']['precision'] == 'fp32'  # eager
    assert isinstance(result['peak_gflops'], float) and result['peak_gflops'] > 0
    assert isinstance(result['threads'], int) and result['threads'] >= 1
    for preset in ('cocoon', 'kitti'):
        check_preset(result, preset, ('eager',))
    assert result['cocoon']['paper_ms'] == 19.8 and result['kitti']['paper_ms'] == 25.7
    assert result['cocoon']['model']['widths'] == [12, 24, 48, 96] or \
        result['cocoon']['model']['source'] == 'checkpoint'


def test_bench_auto_backend_and_checkpoint(weights_path: Path, run_bench) -> None:
    result = run_bench('--presets', 'cocoon', '--threads', '1',
                       '--weights', f'cocoon={weights_path}', '--compare-backends')
    check_preset(result, 'cocoon', AUTO_ORDER + ('openvino-bf16', 'openvino-int8'))
    decision = result['cocoon']['precision_decision']
    assert decision['requested'] == 'auto'
    assert decision['precision'] == result['cocoon']['precision']
    assert result['threads'] == 1
    backends = result['cocoon']['backends']
    assert {'eager', 'eager-unfolded', result['cocoon']['backend']} <= set(backends)
    for name, timing in backends.items():
        check_timing(timing, name)
        assert timing['gflops'] > 0
    model = result['cocoon']['model']
    assert model['source'] == 'checkpoint' and model['path'] == str(weights_path)
    assert len(model['sha256']) == 16


def test_synthetic_scans_have_the_sensor_point_rate() -> None:
    cocoon = load_preset('cocoon')
    rng = np.random.default_rng(0)
    total = sum(synthetic_scan(s, rng).size for s in cocoon.sensors)
    assert 10_500 < total < 12_000  # 5 x 580 columns x 4 layers, minus dropout
    kitti = load_preset('kitti')
    scan = synthetic_scan(kitti.sensors[0], rng)
    assert 115_000 < scan.size < 135_000
    front = np.abs(np.degrees(np.arctan2(scan['y'], scan['x']))) <= 45.0
    assert 0.2 < front.mean() < 0.3
    assert scan['ring'].max() == 63 and np.isfinite(scan['x']).all()


def test_options() -> None:
    assert parse_weights(['a.pt'], ['cocoon', 'kitti']) == {'cocoon': 'a.pt', 'kitti': 'a.pt'}
    assert parse_weights(['kitti=k.pt', 'c.pt'], ['cocoon', 'kitti']) == {
        'kitti': 'k.pt', 'cocoon': 'c.pt'}
    with pytest.raises(BenchError, match='nuscenes'):
        parse_weights(['nuscenes=n.pt'], ['cocoon'])
    summary = latency_summary([1.0, 2.0, 3.0, 4.0])
    assert summary == {'median_ms': 2.5, 'p95_ms': pytest.approx(3.85), 'cycles': 4}


def test_real_kitti_scans(run_bench) -> None:
    if not real_scan_paths(REAL_DATA):
        pytest.skip(f'real KITTI scans not found under {REAL_DATA} (../shared/data/real)')
    # one cycle, no warm-up: the source of the clouds is under test here, not their timing
    result = run_bench('--presets', 'kitti,cocoon', '--backend', 'eager', '--source',
                       'real', '--cycles', '1', '--warmup', '0')
    assert result['kitti']['source'] == 'real' and result['kitti']['points'] > 100_000
    assert result['cocoon']['source'] == 'synthetic'


def test_peers_json_forms(tmp_path: Path) -> None:
    path = tmp_path / 'peers.json'
    path.write_text(json.dumps({'peers': [{'name': 'x', 'preset': 'kitti', 'median_ms': 3}]}))
    assert load_peers(str(path)) == {'kitti': {'x': 3.0}}
    path.write_text(json.dumps({'cocoon': {'y': {'median_ms': 2.5}, 'z': None}}))
    assert load_peers(str(path)) == {'cocoon': {'y': 2.5}}
    compare = tmp_path / 'compare.json'  # what `volmap compare --json` writes
    compare.write_text(json.dumps({'preset': 'kitti', 'latency': [
        {'model': 'volmap', 'kind': 'volmap', 'engine': 'openvino', 'median_ms': 9.0},
        {'model': 'squeezeseg', 'kind': 'squeezeseg', 'engine': 'openvino', 'median_ms': 60.0},
        {'model': 'pointnet2', 'kind': 'pointnet2', 'engine': 'openvino', 'median_ms': None},
        {'model': 'geometric', 'kind': 'geometric', 'engine': 'numpy', 'median_ms': 5.0}]}))
    assert load_peers([str(compare), str(path)]) == {'kitti': {'squeezeseg@openvino': 60.0},
                                                     'cocoon': {'y': 2.5}}
    path.write_text('[{"name": "x"}]')
    with pytest.raises(BenchError, match='--peers'):
        load_peers(str(path))
