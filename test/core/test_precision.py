"""``model.precision``: the decision from measured trials, the check, the fallbacks, the assets."""

from __future__ import annotations

import importlib.util
import json
import logging
from pathlib import Path
import sys

import numpy as np
import pytest
import yaml

from volmap_ros import inference, precision
from volmap_ros.config import ConfigError, load_preset, PRECISIONS
from volmap_ros.inference import EngineUnavailable, make_engine, PrecisionAssets
from volmap_ros.model import load_weights, shipped_weights_path, VolMapNet, VolMapNetConfig
from volmap_ros.precision import decide, Decision, Trial

REPO = Path(__file__).resolve().parents[2]
TINY = (2, 16, 12)
"""(C, H, W) of the tiny model's grid: a few ms to export and compile."""


def tiny_model(seed: int = 0) -> VolMapNet:
    import torch

    torch.manual_seed(seed)
    return VolMapNet(VolMapNetConfig(in_channels=TINY[0], num_classes=3,
                                     widths=(4, 4, 4, 4))).eval()


def write_check(path: Path, frames: int = 3, seed: int = 0) -> Path:
    """Tiny check frames in the format of tools/precision_assets.py."""
    rng = np.random.default_rng(seed)
    volumes = (rng.random((frames, *TINY)) * (rng.random((frames, *TINY)) < 0.3))
    cells = np.flatnonzero(volumes.max(axis=1).reshape(-1) > 0).astype(np.int32)
    labels = rng.integers(0, 3, cells.size).astype(np.uint8)
    np.savez_compressed(path, volumes=volumes.astype(np.float16), cells=cells, labels=labels,
                        meta=np.array(json.dumps({'shape': list(TINY), 'source': 'test'})))
    return path


@pytest.fixture
def cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.setenv(precision.CACHE_ENV, str(tmp_path / 'cache'))
    return tmp_path / 'cache'


def trials(**values: tuple[float, float, float] | str) -> list[Trial]:
    """precision=(ms, agreement, gap) or precision='error' -> trials."""
    out = []
    for name, value in values.items():
        out.append(Trial(name, error=value) if isinstance(value, str)
                   else Trial(name, *value))
    return out


# --------------------------------------------------------------------------- the decision

def test_auto_takes_the_fastest_within_the_tolerance() -> None:
    got = decide('auto', trials(fp32=(4.0, 1.0, 0.0), bf16=(1.3, 0.999, 0.2),
                                int8=(1.1, 0.98, 4.0)))
    assert got.precision == 'bf16' and not got.fallback
    assert 'bf16 1.30 ms' in got.reason and 'int8 1.10 ms' in got.reason
    assert 'outside the tolerance' in got.reason  # int8's
    got = decide('auto', trials(fp32=(4.0, 1.0, 0.0), bf16=(1.3, 0.999, 0.2),
                                int8=(1.1, 0.998, 0.4)))
    assert got.precision == 'int8'


@pytest.mark.parametrize('bf16', [(1.3, 0.994, 0.1), (1.3, 0.999, 0.51), 'compile failed'])
def test_auto_keeps_fp32_when_nothing_passes(bf16) -> None:
    got = decide('auto', trials(fp32=(4.0, 1.0, 0.0), bf16=bf16))
    assert got.precision == 'fp32' and not got.fallback
    assert 'no reduced precision within the tolerance' in got.reason


def test_named_precision_falls_back_to_fp32_with_the_reason() -> None:
    passing = decide('bf16', trials(fp32=(4.0, 1.0, 0.0), bf16=(1.3, 0.999, 0.2)))
    assert passing.precision == 'bf16' and not passing.fallback
    failing = decide('int8', trials(fp32=(4.0, 1.0, 0.0), int8=(1.1, 0.98, 4.0)))
    assert failing.precision == 'fp32' and failing.fallback
    assert failing.line().startswith('precision fp32 (int8): int8 not used')
    slower = decide('bf16', trials(fp32=(1.0, 1.0, 0.0), bf16=(2.0, 0.999, 0.2)))
    assert slower.precision == 'bf16'  # named: used if it passes, even when slower


def test_candidates_follow_the_cpu_and_the_int8_ir() -> None:
    full = ('fp32', 'bf16', 'int8')
    assert precision.candidates('auto', full, True) == (full, [])
    wanted, notes = precision.candidates('auto', full, False)
    assert wanted == ('fp32', 'bf16') and notes == ['no int8 IR for these weights']
    wanted, notes = precision.candidates('bf16', ('fp32',), True)
    assert wanted == ('fp32',) and 'no bf16 support' in notes[0]
    assert precision.candidates('fp32', full, True) == (('fp32',), [])
    with pytest.raises(precision.PrecisionError, match='model.precision'):
        precision.candidates('fp16', full, True)


def test_precisions_for_flags() -> None:
    assert precision.precisions_for_flags([]) == ('fp32',)  # SSE / AVX only
    assert precision.precisions_for_flags(['avx']) == ('fp32',)
    assert precision.precisions_for_flags(['avx2']) == ('fp32', 'int8')  # AVX2 int8 kernels
    assert precision.precisions_for_flags(['avx2', 'avx512f']) == ('fp32', 'int8')
    assert precision.precisions_for_flags(['avx512_vnni']) == ('fp32', 'int8')
    assert precision.precisions_for_flags(['amx_bf16', 'amx_int8']) == ('fp32', 'bf16', 'int8')
    assert precision.precisions_for_flags(['avx512_bf16']) == ('fp32', 'bf16')


def test_class_iou_and_gap() -> None:
    truth = np.array([0, 0, 1, 1, 2, 255], np.uint8)
    iou = precision.class_iou(np.array([0, 0, 1, 0, 2, 1]), truth, 4)
    np.testing.assert_allclose(iou[:3], [2 / 3, 1 / 2, 1.0])
    assert np.isnan(iou[3])  # neither has class 3
    agreement, gap = precision.compare_to_fp32(np.array([0, 0, 1, 0, 2, 1]),
                                               np.array([0, 0, 1, 1, 2, 1]), truth, 4)
    assert agreement == pytest.approx(5 / 6)
    assert gap == pytest.approx(50.0)  # class 1: 1/2 against 1


@pytest.mark.parametrize('agreement, gap', [
    (1.0, 0.0), (0.9975, 0.1), (0.999, 0.5), (0.995, 0.2), (0.9949, 0.0), (0.999, 0.51)])
def test_tolerance_usage_is_at_most_one_where_it_passes(agreement: float, gap: float) -> None:
    """What the int8 recipe bounds (a share of the tolerance) agrees with the check."""
    usage = precision.TOLERANCE.usage(agreement, gap)
    assert (usage <= 1.0) == Trial('int8', 1.0, agreement, gap).passes()
    assert usage >= 0.0 and precision.TOLERANCE.usage(1.0, 0.0) == 0.0
    assert precision.TOLERANCE.usage(agreement, 2 * gap) >= usage


def test_selected_check_frames_keep_their_cells_and_points(tmp_path: Path) -> None:
    """select() renumbers the chosen frames and keeps each one's cells, labels and points, so
    the labels checked on a selection are those of the same frames in the whole set."""
    rng = np.random.default_rng(3)
    path = write_check(tmp_path / 't.check.npz', frames=4)
    frames = precision.load_check_frames(path)
    per_frame = TINY[1] * TINY[2]
    points = frames.cells[rng.permutation(frames.cells.size)[:40]]
    whole = precision.CheckFrames(frames.volumes, frames.cells, frames.labels,
                                  point_features=rng.random((points.size, 3), np.float32),
                                  point_cells=points, point_labels=frames.labels[:40])

    def engine(volume: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        label = np.argmax(volume, axis=0).astype(np.uint8)
        return label, np.zeros(label.shape, np.float32)

    labels, truth = precision.checked_labels(engine, whole)
    chosen = [2, 0]
    part = whole.select(chosen)
    assert part.volumes.shape[0] == 2 and part.has_points
    np.testing.assert_array_equal(part.volumes, whole.volumes[chosen])
    got, got_truth = precision.checked_labels(engine, part)
    frame_of = whole.cells // per_frame
    order = np.concatenate([np.flatnonzero(frame_of == f) for f in chosen])
    np.testing.assert_array_equal(got, labels[order])
    np.testing.assert_array_equal(got_truth, truth[order])
    np.testing.assert_array_equal(part.cells % per_frame, whole.cells[order] % per_frame)
    point_order = np.concatenate([np.flatnonzero(whole.point_cells // per_frame == f)
                                  for f in chosen])
    np.testing.assert_array_equal(part.point_cells % per_frame,
                                  whole.point_cells[point_order] % per_frame)
    np.testing.assert_array_equal(part.point_cells // per_frame,
                                  (whole.point_cells[point_order] // per_frame == 0).astype(int))
    np.testing.assert_array_equal(part.point_features, whole.point_features[point_order])


def _assets_tool(monkeypatch: pytest.MonkeyPatch):
    spec = importlib.util.spec_from_file_location('precision_assets',
                                                  REPO / 'tools' / 'precision_assets.py')
    tool = importlib.util.module_from_spec(spec)
    monkeypatch.setitem(sys.modules, 'precision_assets', tool)  # for its dataclasses
    spec.loader.exec_module(tool)
    return tool


def test_assets_tool_reads_frames_as_the_start_up_check_does(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """tools/precision_assets.py: the int8 recipe's validation frames are check frames, read
    through the same loader as the shipped ones (points included)."""
    tool = _assets_tool(monkeypatch)
    frames = tool.read_check_frames('cocoon', 'toy:0:2')
    assert frames.volumes.shape[0] == 2 and frames.shape == load_preset('cocoon').grid.shape
    assert frames.has_points and frames.cells.size == frames.labels.size
    assert set(tool.RECIPES) == set(tool.CHECK_SEEDS)
    assert all(r.control in ('agreement', 'tolerance') for r in tool.RECIPES.values())
    assert set(tool.QAT_DATA) == set(tool.CHECK_SEEDS)


def test_assets_tool_spread_resamples_frames(monkeypatch: pytest.MonkeyPatch) -> None:
    """``spread``'s bootstrap: a candidate equal to fp32 has no gap in any draw, one that
    differs on a single frame has a 90th percentile above its 10th, and every frame count is
    there."""
    tool = _assets_tool(monkeypatch)
    frame_of = np.repeat(np.arange(8), 50)
    truth = np.tile(np.arange(2, dtype=np.uint8), 200)
    off = truth.copy()
    off[:10] = 1 - off[:10]  # frame 0 only
    spread = tool.bootstrap_gaps({'fp32': truth, 'same': truth.copy(), 'off': off}, truth,
                                 frame_of, 2, draws=20, seed=0)
    assert list(spread) == list(tool.SPREAD_FRAMES)
    for percentiles in spread.values():
        assert percentiles['same'] == (0.0, 0.0, 0.0)
        low, mid, high = percentiles['off']
        assert 0 <= low <= mid <= high and high > 0


@pytest.mark.slow
@pytest.mark.skipif(importlib.util.find_spec('nncf') is None,
                    reason="int8 IRs are made with nncf (pip install -e '.[quantize]')")
def test_assets_tool_qat_writes_an_ir_that_the_engine_takes(
        monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    """``int8 --qat``, one fine-tuning step: the IR it writes names the shipped weights, records
    its recipe and chosen step, and loads and runs as the int8 engine's graph."""
    import openvino as ov

    tool = _assets_tool(monkeypatch)
    out = tmp_path / 'cocoon.int8.xml'
    tool.build_int8_qat('cocoon', 'toy:0:2', ['toy:2:2'], 'toy:1:2', out,
                        tool.QatRecipe(steps=1, evaluate_every=1))
    recipe = json.loads(ov.Core().read_model(str(out)).get_rt_info(['volmap', 'recipe'])
                        .astype(str))
    assert recipe['qat']['train'] == ['toy:2:2'] and recipe['qat']['chosen_step'] in (0, 1)
    config = load_preset('cocoon')
    model = load_weights(config)[0]
    # the engine's own loader (weights digest, input shape), without its agreement check: two
    # toy volumes do not calibrate the ranges of real frames
    engine = inference.OpenVinoEngine(model, config.grid.shape, 'int8', int8_ir=out)
    label, _probability = engine(np.zeros(config.grid.shape, np.float32))
    assert engine.precision == 'int8' and label.shape == config.grid.shape[1:]


def test_cache_round_trip(cache: Path) -> None:
    key = precision.cache_key({'weights': 'abc', 'threads': 2})
    assert precision.read_cached(key, ['fp32']) is None
    precision.write_cached(key, trials(fp32=(4.0, 1.0, 0.0), bf16='no'))
    got = precision.read_cached(key, ['fp32', 'bf16'])
    assert got is not None and got[0].ms == 4.0 and got[1].error == 'no'
    assert precision.read_cached(key, ['int8']) is None
    assert precision.cache_key({'weights': 'abc', 'threads': 1}) != key


# --------------------------------------------------------------------------- assets and config

@pytest.mark.parametrize('preset', ['cocoon', 'kitti'])
def test_shipped_check_frames_fit_the_preset(preset: str) -> None:
    config = load_preset(preset)
    path = shipped_weights_path(preset).with_suffix('.check.npz')
    frames = precision.load_check_frames(path)
    assert frames.shape == config.grid.shape
    assert precision.check_frames_header(path) == (frames.digest, config.grid.shape)
    assert frames.volumes.shape[0] >= 32 and frames.cells.size == frames.labels.size
    assert 'sim:7000' in frames.source  # neither training nor test seeds
    labelled = frames.labels[frames.labels < len(config.class_names)]
    assert np.unique(labelled).size == len(config.class_names)


def test_bad_check_frames_name_the_file(tmp_path: Path) -> None:
    bad = tmp_path / 'x.check.npz'
    np.savez(bad, volumes=np.zeros((1, 2, 3, 4)))
    with pytest.raises(precision.PrecisionError, match='x.check.npz'):
        precision.load_check_frames(bad)


def test_precision_key_in_the_presets() -> None:
    for name in ('cocoon', 'kitti'):
        params = yaml.safe_load((REPO / 'config' / f'{name}.yaml').read_text())
        assert params['/**']['ros__parameters']['model']['precision'] == 'auto'
        assert load_preset(name).model.precision == 'auto'
    assert PRECISIONS == ('auto', 'fp32', 'bf16', 'int8')
    with pytest.raises(ConfigError, match='model.precision'):
        from volmap_ros.config import apply_overrides
        apply_overrides(load_preset('cocoon'), ['model.precision:=fp16'])


# --------------------------------------------------------------------------- engines

needs_openvino = pytest.mark.skipif(importlib.util.find_spec('openvino') is None,
                                    reason='openvino not installed')


def test_eager_runs_fp32_and_says_so(caplog: pytest.LogCaptureFixture) -> None:
    with caplog.at_level(logging.WARNING, logger='volmap_ros.inference'):
        engine = make_engine(tiny_model(), 'eager', TINY, precision='bf16')
    assert engine.decision.precision == 'fp32' and engine.decision.fallback
    assert 'applies to the openvino engine' in caplog.text
    assert not make_engine(tiny_model(), 'eager', TINY).decision.fallback


@needs_openvino
def test_missing_isa_falls_back_to_fp32(monkeypatch: pytest.MonkeyPatch, tmp_path: Path,
                                        cache: Path, caplog: pytest.LogCaptureFixture) -> None:
    monkeypatch.setattr(inference, 'cpu_precisions', lambda: ('fp32',))  # as inference sees it
    assets = PrecisionAssets(check=write_check(tmp_path / 't.check.npz'))
    with caplog.at_level(logging.WARNING, logger='volmap_ros.inference'):
        engine = make_engine(tiny_model(), 'openvino', TINY, precision='bf16', assets=assets)
    assert engine.name == 'openvino' and engine.precision == 'fp32'
    assert engine.decision.fallback and 'no bf16 support' in engine.decision.reason
    assert 'bf16 not used, running fp32' in caplog.text
    auto = make_engine(tiny_model(), 'openvino', TINY, precision='auto', assets=assets)
    assert auto.precision == 'fp32' and not auto.decision.fallback
    with pytest.raises(EngineUnavailable, match='no bf16 support'):
        make_engine(tiny_model(), 'openvino', TINY, precision='bf16', assets=assets,
                    strict=True)


@needs_openvino
def test_auto_on_this_cpu_with_its_own_kernels(tmp_path: Path, cache: Path) -> None:
    """Whatever this CPU is: the real kernels, and a decision that says what it measured."""
    assets = PrecisionAssets(check=write_check(tmp_path / 't.check.npz'))
    engine = make_engine(tiny_model(), 'openvino', TINY, precision='auto', assets=assets)
    decision = engine.decision
    assert engine.precision == decision.precision and not decision.fallback
    wanted, _notes = precision.candidates('auto', inference.cpu_precisions(), False)
    if wanted == ('fp32',):
        # Nothing below fp32 to try here (no int8 IR for the tiny model, and no bf16 or no
        # AVX2): nothing is measured, and the line says why.
        assert decision.precision == 'fp32' and decision.trials == ()
        assert 'no reduced precision to try' in decision.reason
        assert 'no int8' in decision.reason
        if 'bf16' not in inference.cpu_precisions():
            assert 'no bf16 support' in decision.reason
        return
    measured = {t.precision: t for t in decision.trials}
    assert measured['fp32'].agreement == 1.0 and measured['fp32'].iou_gap == 0.0
    assert decision.precision == decide('auto', decision.trials).precision
    if 'bf16' in measured and not measured['bf16'].error:
        assert 0.0 <= measured['bf16'].agreement <= 1.0 and measured['bf16'].ms > 0


class StandInEngine(inference.OpenVinoEngine):
    """fp32 kernels under a reduced precision's name: what a CPU would decide, on any CPU."""

    def __init__(self, model, input_shape, precision='fp32', threads=None, *, int8_ir=None,
                 onnx=None, digest=None) -> None:
        super().__init__(model, input_shape, 'fp32', threads, onnx=onnx, digest=digest)
        self.precision = precision
        self.name = 'openvino' if precision == 'fp32' else f'openvino-{precision}'


def as_cpu(monkeypatch: pytest.MonkeyPatch, flags: tuple[str, ...]) -> None:
    """Make the engine factory see a CPU with these /proc/cpuinfo flags."""
    monkeypatch.setattr(inference, 'cpu_flags', lambda: flags)
    monkeypatch.setattr(inference, 'cpu_precisions',
                        lambda: precision.precisions_for_flags(flags))


def stand_in_assets(folder: Path) -> PrecisionAssets:
    """Check frames and a placeholder int8 IR (the stand-ins never read it)."""
    int8 = folder / 't.int8.xml'
    int8.write_text('stand-in')
    int8.with_suffix('.bin').write_bytes(b'stand-in')
    return PrecisionAssets(check=write_check(folder / 't.check.npz'), int8=int8)


STAND_IN = {'fp32': (4.0, 1.0, 0.0), 'bf16': (1.5, 0.999, 0.2), 'int8': (2.5, 0.998, 0.3)}
"""(median ms, agreement, IoU gap) the stand-ins report: bf16 fastest, then int8 (as on an AMX
Xeon), both within the tolerance."""

AVX2 = ('avx', 'avx2', 'fma', 'sse4_2')
AVX512 = AVX2 + ('avx512f', 'avx512bw', 'avx512vl')
ZEN4 = AVX512 + ('avx512_bf16', 'avx512_vnni')
SAPPHIRE_RAPIDS = ZEN4 + ('avx_vnni', 'amx_bf16', 'amx_int8', 'amx_tile')

CPUS = {
    # name: (/proc/cpuinfo flags, changes to STAND_IN, the precisions measured, what auto picks)
    'sse only (no avx2: Atom, Xeon Westmere)': (('sse4_2',), {}, (), 'fp32'),
    'avx without avx2 (Xeon Ivy Bridge)': (('avx', 'sse4_2'), {}, (), 'fp32'),
    'avx2-only (AMD EPYC Zen 2/3), int8 faster': (AVX2, {}, ('fp32', 'int8'), 'int8'),
    'avx2-only, int8 below the agreement': (AVX2, {'int8': (2.5, 0.994, 0.3)},
                                            ('fp32', 'int8'), 'fp32'),
    'avx2-only, int8 off in a class IoU': (AVX2, {'int8': (2.5, 0.998, 0.51)},
                                           ('fp32', 'int8'), 'fp32'),
    'avx2-only, int8 slower': (AVX2, {'int8': (4.4, 0.998, 0.3)}, ('fp32', 'int8'), 'fp32'),
    'avx512 without bf16 or vnni (Xeon Skylake)': (AVX512, {}, ('fp32', 'int8'), 'int8'),
    'avx512 + vnni, no bf16 (Xeon Cascade Lake)': (AVX512 + ('avx512_vnni',), {},
                                                   ('fp32', 'int8'), 'int8'),
    'avx512 + bf16 + vnni (AMD EPYC Zen 4)': (ZEN4, {}, ('fp32', 'bf16', 'int8'), 'bf16'),
    'amx (Xeon Sapphire Rapids)': (SAPPHIRE_RAPIDS, {}, ('fp32', 'bf16', 'int8'), 'bf16'),
}


@needs_openvino
@pytest.mark.parametrize('cpu', list(CPUS))
def test_auto_decides_as_each_cpu_would(cpu: str, monkeypatch: pytest.MonkeyPatch,
                                        tmp_path: Path, cache: Path) -> None:
    """The decision logic under injected CPU flags (not the kernels: fp32 stand-ins with
    fixed figures), candidates, measurement, choice, log line and cache included."""
    flags, changes, measured, chosen = CPUS[cpu]
    figures = {**STAND_IN, **changes}
    as_cpu(monkeypatch, flags)
    monkeypatch.setattr(inference, 'OpenVinoEngine', StandInEngine)
    real_measure = inference.measure

    def timed(*args, **kwargs) -> list[Trial]:
        got = real_measure(*args, **kwargs)
        assert all(t.agreement == 1.0 and t.iou_gap == 0.0 for t in got)  # fp32 kernels
        for trial in got:
            trial.ms, trial.agreement, trial.iou_gap = figures[trial.precision]
        return got

    monkeypatch.setattr(inference, 'measure', timed)
    assets = stand_in_assets(tmp_path)

    engine = make_engine(tiny_model(), 'openvino', TINY, precision='auto', assets=assets)
    decision = engine.decision
    assert (decision.precision, engine.precision) == (chosen, chosen)
    assert tuple(t.precision for t in decision.trials) == measured
    assert not decision.fallback and not decision.cached
    for missing in {'bf16', 'int8'} - set(measured):
        assert f'no {missing} support' in decision.reason
    if 'int8' not in measured:
        assert 'needs AVX2, VNNI or AMX-INT8' in decision.reason
    if not measured:
        assert 'no reduced precision to try' in decision.reason
        return
    # The line says what was measured, and which one missed the tolerance.
    for trial in decision.trials:
        assert f'{trial.precision} {trial.ms:.2f} ms' in decision.reason
    outside = [t for t in decision.trials if not t.passes()]
    assert decision.reason.count('(outside the tolerance)') == len(outside)
    assert ('no reduced precision within the tolerance' if outside
            else 'fastest within the tolerance') in decision.reason
    if not cpu.startswith(('amx', 'avx2-only (')):
        return  # the cache twice is enough (each start costs an export)
    # The second start reads the decision: nothing is measured again.
    monkeypatch.setattr(inference, 'measure', lambda *a, **k: pytest.fail('measured again'))
    again = make_engine(tiny_model(), 'openvino', TINY, precision='auto', assets=assets)
    assert again.decision.cached and again.precision == chosen
    # Other weights, or another CPU, are another key.
    monkeypatch.setattr(inference, 'measure', timed)
    other = make_engine(tiny_model(seed=1), 'openvino', TINY, precision='auto', assets=assets)
    assert not other.decision.cached
    as_cpu(monkeypatch, flags + ('amx_fp16',))
    moved = make_engine(tiny_model(), 'openvino', TINY, precision='auto', assets=assets)
    assert not moved.decision.cached and moved.precision == chosen


@needs_openvino
@pytest.mark.parametrize('flags, named, needs', [
    (AVX2, 'bf16', 'needs AVX512-BF16 or AMX'),
    (('avx', 'sse4_2'), 'int8', 'needs AVX2, VNNI or AMX-INT8')])
def test_named_precision_the_cpu_lacks_is_not_built(
        flags: tuple[str, ...], named: str, needs: str, monkeypatch: pytest.MonkeyPatch,
        tmp_path: Path, cache: Path) -> None:
    """bf16 asked for by name on an AVX2-only CPU, int8 on one without AVX2: fp32 with the
    reason, no engine of that precision."""
    as_cpu(monkeypatch, flags)
    built = []

    class Recording(StandInEngine):
        def __init__(self, model, input_shape, precision='fp32', *args, **kwargs) -> None:
            built.append(precision)
            super().__init__(model, input_shape, precision, *args, **kwargs)

    monkeypatch.setattr(inference, 'OpenVinoEngine', Recording)
    assets = stand_in_assets(tmp_path)
    engine = make_engine(tiny_model(), 'openvino', TINY, precision=named, assets=assets)
    assert engine.precision == 'fp32' and engine.decision.fallback
    assert needs in engine.decision.reason
    assert built and named not in built


@needs_openvino
def test_shipped_int8_ir_loads_for_its_weights_only() -> None:
    path = shipped_weights_path('cocoon').with_suffix('.int8.xml')
    if not path.is_file():
        pytest.skip(f'no int8 IR at {path}')
    config = load_preset('cocoon')
    model, _checkpoint, _path = load_weights(config)
    try:
        engine = inference.OpenVinoEngine(model, config.grid.shape, 'int8', int8_ir=path)
    except EngineUnavailable as exc:
        pytest.skip(f'int8 does not compile here: {exc}')
    label, probability = engine(np.zeros(config.grid.shape, np.float32))
    assert label.shape == config.grid.shape[1:] and probability.dtype == np.float32
    with pytest.raises(EngineUnavailable, match='other weights'):
        inference.OpenVinoEngine(tiny_model(), config.grid.shape, 'int8', int8_ir=path)
    assert inference.precision_assets(config).int8 == path


def test_decision_serialises() -> None:
    decision = Decision('bf16', 'auto', 'why', trials=tuple(trials(fp32=(1.0, 1.0, 0.0))))
    assert json.loads(json.dumps(decision.to_dict()))['trials'][0]['precision'] == 'fp32'
