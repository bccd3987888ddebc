"""volmap_ros.benchmark and the bench's library: the one timing loop (turns, blocks, settling
calls), the one latency summary, the one memory floor (the same for ``volmap bench`` and
tools/bench_points.py), the options as a dataclass, and tools/ free of the CLI."""

from __future__ import annotations

import argparse
import ast
import dataclasses
import time

import numpy as np
import pytest

from helpers import REPO
from volmap_ros import benchmark
from volmap_ros.benchmark import (BenchError, check_speed, copy_bandwidth, latency_summary,
                                  measure_peak, measure_peaks, memory_floor_ms,
                                  point_stage_bytes, SlowKernel, time_interleaved)
from volmap_ros.config import load_preset


class _Result:
    def __init__(self, timings: dict[str, float]) -> None:
        self.timings_ms = timings


class _Recorder:
    """A pipeline that records (name, input) per call and reports fixed stage timings."""

    def __init__(self, name: str, calls: list, timings: dict[str, float] | None = None) -> None:
        self.name, self.calls, self.timings = name, calls, timings or {'inference': 1.0}

    def segment_messages(self, frame: int) -> _Result:
        self.calls.append((self.name, frame))
        return _Result(dict(self.timings))


def test_blocks_settle_and_warmup_of_the_timing_loop() -> None:
    calls: list = []
    pipelines = {name: _Recorder(name, calls) for name in ('a', 'b')}
    samples = time_interleaved(pipelines, [0, 1, 2, 3, 4, 5, 6], cycles=5, warmup=1, block=2,
                               settle=1)
    assert {name: len(s['total']) for name, s in samples.items()} == {'a': 5, 'b': 5}
    assert all(len(s['inference']) == 5 for s in samples.values())
    # warm-up: one cycle each; then turns of 1 settling + 2 timed cycles (the last 1 + 1),
    # both pipelines on the same inputs, the first of a turn rotating.
    assert calls == [('a', 0), ('b', 0),
                     ('b', 1), ('b', 2), ('b', 3), ('a', 1), ('a', 2), ('a', 3),
                     ('a', 4), ('a', 5), ('a', 6), ('b', 4), ('b', 5), ('b', 6),
                     ('b', 0), ('b', 1), ('a', 0), ('a', 1)]


def test_a_result_with_its_own_total_is_recorded_with_it() -> None:
    calls: list = []
    pipeline = _Recorder('a', calls, {'volume': 2.0, 'total': 7.5})
    samples = time_interleaved({'a': pipeline}, [0], cycles=3)['a']
    assert samples == {'total': [7.5] * 3, 'volume': [2.0] * 3}


def test_the_timing_loop_times_any_callable() -> None:
    volumes = [np.zeros(3)]
    samples = time_interleaved({'sum': np.sum}, volumes, cycles=4, call='__call__')
    assert len(samples['sum']['total']) == 4 and set(samples['sum']) == {'total'}


@pytest.mark.parametrize('options', [{'cycles': 0}, {'warmup': -1}, {'block': 0},
                                     {'settle': -1}])
def test_impossible_timing_options(options: dict) -> None:
    arguments = {'cycles': 2, **options}
    with pytest.raises(BenchError, match='need cycles >= 1'):
        time_interleaved({'a': _Recorder('a', [])}, [0], **arguments)
    with pytest.raises(BenchError, match='0 inputs'):
        time_interleaved({'a': _Recorder('a', [])}, [], 2)


def test_latency_summary() -> None:
    summary = latency_summary([4.0, 1.0, 3.0, 2.0])
    assert summary == {'median_ms': 2.5, 'p95_ms': pytest.approx(3.85), 'cycles': 4}


def test_the_memory_floor_counts_the_least_bytes_each_stage_moves() -> None:
    grid = (10, 160, 112)
    one = point_stage_bytes(1000, 1, grid, has_ring=True, ground_filter=True)
    assert list(one) == ['decode', 'to_vehicle', 'fusion', 'volume', 'backproject',
                         'ground_filter', 'encode']
    assert one['decode'] == one['fusion'] == 0  # a view of the message; no copy needed
    double = point_stage_bytes(2000, 1, grid, has_ring=True, ground_filter=True)
    cells = 4 * int(np.prod(grid))  # the float32 volume does not grow with the points
    assert double['volume'] - cells == 2 * (one['volume'] - cells)
    for stage in ('to_vehicle', 'backproject', 'ground_filter', 'encode'):
        assert double[stage] == 2 * one[stage], stage
    no_ring = point_stage_bytes(1000, 1, grid, has_ring=False, ground_filter=False)
    assert one['to_vehicle'] - no_ring['to_vehicle'] == 2 * 1000  # the uint16 ring read
    assert no_ring['ground_filter'] == 0
    several = point_stage_bytes(1000, 5, grid, has_ring=True, ground_filter=True)
    assert several['encode'] - one['encode'] == 1000  # the sensor index is read too
    floor = memory_floor_ms({'a': 2_000_000, 'b': 0}, bandwidth=1e9)
    assert floor == {'a': pytest.approx(2.0), 'b': 0.0}
    assert copy_bandwidth(1 << 16, repeats=3) > 0


def test_bench_and_bench_points_estimate_the_same_floor() -> None:
    import importlib.util

    from volmap_ros.learning.bench import make_frames, point_stages, POINT_STAGES

    config = load_preset('kitti')
    messages = make_frames(config, 'synthetic', 1, seed=0)[0]  # the tool's scan
    samples = {stage: [1.0, 2.0] for stage in POINT_STAGES}
    bench = point_stages(config, messages, samples, bandwidth=50e9)
    spec = importlib.util.spec_from_file_location('bench_points', REPO / 'tools' /
                                                  'bench_points.py')
    tool = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tool)
    clouds = tool.make_inputs(config, 'kitti', None)[0][1]
    points = sum(c.size for c in clouds.values())
    tool_floor = memory_floor_ms(point_stage_bytes(points, 1, config.grid.shape, True,
                                                   config.model.ground_filter > 0), 50e9)
    assert bench['memory_floor_ms'] == pytest.approx(sum(tool_floor.values()))
    assert bench['floor_ms']['decode'] == pytest.approx(tool_floor['to_vehicle'])
    assert set(bench['floor_ms']) == set(POINT_STAGES)
    assert bench['median_ms'] == 1.5 * len(POINT_STAGES)


def test_bench_options_are_the_flags() -> None:
    from volmap_ros.cli import bench as command
    from volmap_ros.learning.bench import BenchOptions

    parser = argparse.ArgumentParser()
    command.add_arguments(parser)
    args = parser.parse_args(['--presets', 'kitti', '--widths', '4,8,8,8', '--weights', 'k.pt',
                              '--cycles', '3', '--compare-backends'])
    options = command.bench_options(args)
    assert options == BenchOptions(presets=('kitti',), widths=(4, 8, 8, 8),
                                   weights={'kitti': 'k.pt'}, cycles=3, compare_backends=True,
                                   real_data=args.real_data)
    defaults = command.bench_options(parser.parse_args([]))
    for field in dataclasses.fields(BenchOptions):  # every field has its flag and default
        if field.name not in ('real_data', 'weights', 'peers'):
            assert getattr(defaults, field.name) == getattr(BenchOptions(), field.name), field
    with pytest.raises(BenchError, match='--widths'):
        command.bench_options(parser.parse_args(['--widths', 'wide']))
    with pytest.raises(BenchError, match='--presets'):
        command.bench_options(parser.parse_args(['--presets', ' , ']))
    with pytest.raises(BenchError, match='--cycles >= 1'):
        BenchOptions(cycles=0)


def test_tools_do_not_import_the_cli() -> None:
    offenders = []
    for path in sorted((REPO / 'tools').glob('*.py')):
        for node in ast.walk(ast.parse(path.read_text())):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import)
                     else [node.module or ''] if isinstance(node, ast.ImportFrom) else [])
            offenders += [f'{path.name}: {n}' for n in names if n.startswith('volmap_ros.cli')]
    assert not offenders


def test_a_precision_without_a_fast_kernel_gets_no_peak(monkeypatch, caplog) -> None:
    """bf16 under ONEDNN_MAX_CPU_ISA=AVX2 on a CPU that says bf16: oneDNN's reference kernel,
    100 times slower than fp32; its 2048 peak would take minutes, so it is left out, and
    says why."""
    rates = {'fp32': 50.0, 'bf16': 0.5, 'int8': 60.0}
    monkeypatch.setattr(benchmark, 'probe_rate', lambda dtype, size=256: rates[dtype])
    monkeypatch.setenv('ONEDNN_MAX_CPU_ISA', 'AVX2')
    notes: dict[str, str] = {}
    with caplog.at_level('WARNING', logger='volmap_ros.benchmark'):
        peaks = measure_peaks(64, ('fp32', 'bf16', 'int8'), seconds=0.01, notes=notes)
    assert set(peaks) == {'fp32', 'int8'} and all(p['best'] > 0 for p in peaks.values())
    assert set(notes) == {'bf16'} and 'ONEDNN_MAX_CPU_ISA=AVX2' in notes['bf16']
    assert 'bf16 matmul peak: not measured' in caplog.text


def test_a_peak_that_would_outrun_its_cap_is_not_measured(monkeypatch) -> None:
    monkeypatch.setattr(benchmark, 'probe_rate', lambda dtype, size=256: 2.0)
    with pytest.raises(SlowKernel, match='over the cap of 10 s'):
        check_speed('int8', 2048, fp32_probe=4.0, cap_s=10.0)  # 7 x 17 GOP at 2 G/s
    check_speed('int8', 512, fp32_probe=4.0, cap_s=10.0)  # 2 GOP: 1 s


def test_fp32_is_measured_even_where_its_probe_is_slow(monkeypatch) -> None:
    monkeypatch.setattr(benchmark, 'probe_rate', lambda dtype, size=256: 1e-3)
    assert set(measure_peaks(64, ('fp32', 'int8'), seconds=0.01, cap_s=1.0)) == {'fp32'}


def test_the_peak_stops_at_its_deadline(monkeypatch) -> None:
    monkeypatch.setattr(benchmark, 'probe_rate', lambda dtype, size=256: 1e6)  # "fast"
    start = time.perf_counter()
    peak = measure_peak(128, seconds=5.0, cap_s=0.05)
    assert time.perf_counter() - start < 2.0 and peak['best'] >= peak['median'] > 0
