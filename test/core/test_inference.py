"""Inference engines against eager PyTorch on random-init VolMapNets, and the fallbacks."""

from __future__ import annotations

import importlib.util
import logging

import numpy as np
import pytest
import torch
from torch import nn

from volmap_ros import inference
from volmap_ros.inference import (AUTO_ORDER, BACKENDS, check_volume, DeferredEngine, EagerEngine,
                                  EngineUnavailable, fold_batchnorm, make_engine)
from volmap_ros.model import VolMapNet, VolMapNetConfig

WIDTHS = (12, 24, 48, 96)
# (C, H, W): the cocoon and kitti grids, and an odd size (pooling rounds up).
SHAPES = ((4, 150, 100), (10, 160, 112), (3, 37, 29))
PACKAGES = {'onnxruntime': ('onnx', 'onnxruntime'), 'openvino': ('openvino',),
            'openvino-bf16': ('openvino',)}


def random_model(channels: int, seed: int = 0, widths: tuple[int, ...] = WIDTHS) -> VolMapNet:
    """A random-init network whose BatchNorms have non-trivial statistics (eval mode)."""
    torch.manual_seed(seed)
    model = VolMapNet(VolMapNetConfig(in_channels=channels, num_classes=6, widths=widths))
    generator = torch.Generator().manual_seed(seed)
    for module in model.modules():
        if isinstance(module, nn.BatchNorm2d):
            size = module.num_features
            module.running_mean.copy_(torch.rand(size, generator=generator) - 0.5)
            module.running_var.copy_(torch.rand(size, generator=generator) + 0.5)
            with torch.no_grad():
                module.weight.copy_(torch.rand(size, generator=generator) + 0.5)
                module.bias.copy_(torch.rand(size, generator=generator) * 0.4 - 0.2)
    return model.eval()


def skip_unless_installed(backend: str) -> None:
    missing = [p for p in PACKAGES.get(backend, ()) if importlib.util.find_spec(p) is None]
    if missing:
        pytest.skip(f'backend {backend}: Python package {", ".join(missing)} not installed')


def build(model: nn.Module, backend: str, shape: tuple[int, ...]):
    skip_unless_installed(backend)
    try:
        return make_engine(model, backend, shape, strict=True)
    except EngineUnavailable as exc:
        if backend == 'openvino-bf16' and 'no bf16 support' in str(exc):
            pytest.skip(f'{backend}: {exc}')
        raise


@pytest.mark.parametrize('shape', SHAPES, ids=lambda s: 'x'.join(map(str, s)))
@pytest.mark.parametrize('backend', ['eager', 'onnxruntime', 'openvino', 'openvino-bf16'])
def test_engine_matches_eager(backend: str, shape: tuple[int, ...]) -> None:
    model = random_model(shape[0])
    engine = build(model, backend, shape)
    assert engine.name == backend
    reference = EagerEngine(random_model(shape[0]))
    for seed in (1, 2):
        volume = check_volume(shape, seed)
        label, probability = engine(volume)
        ref_label, ref_probability = reference(volume)
        assert label.shape == probability.shape == shape[1:]
        assert label.dtype == np.uint8 and probability.dtype == np.float32
        same = np.mean(label == ref_label)
        diff = np.abs(probability - ref_probability).max()
        if engine.precision == 'fp32':
            assert same >= 0.9999, f'{backend}: {same:.4%} of cells have the eager class'
            assert diff < 1e-4, f'{backend}: probability differs from eager by {diff}'
        else:
            assert same >= 0.98, f'{backend}: {same:.4%} of cells have the eager class'
            assert diff < 0.05
        assert np.all((probability > 0) & (probability <= 1.0 + 1e-6))


@pytest.mark.parametrize('backend', ['onnxruntime', 'openvino', 'openvino-bf16'])
def test_outputs_are_not_reused(backend: str) -> None:
    """A result stays valid after the next call (engines must not hand out their buffers)."""
    shape = (4, 40, 30)
    engine = build(random_model(4), backend, shape)
    first_label, first_probability = engine(check_volume(shape, 1))
    kept = first_label.copy(), first_probability.copy()
    engine(check_volume(shape, 2))
    np.testing.assert_array_equal(first_label, kept[0])
    np.testing.assert_array_equal(first_probability, kept[1])


def test_fold_batchnorm_is_exact_and_leaves_the_model_alone() -> None:
    model = random_model(4).train()
    before = {k: v.clone() for k, v in model.state_dict().items()}
    folded = fold_batchnorm(model)
    assert model.training and all(m.training for m in model.modules())
    for key, value in model.state_dict().items():
        assert torch.equal(value, before[key]), key
    assert not any(isinstance(m, nn.BatchNorm2d) for m in folded.modules())
    x = torch.from_numpy(check_volume((4, 64, 48), 3))[None]
    with torch.inference_mode():
        expected = model.eval()(x)
        got = folded(x)
    assert torch.allclose(got, expected, atol=1e-5, rtol=1e-4)


@pytest.mark.parametrize('backend', ['eager', 'onnxruntime', 'openvino'])
def test_make_engine_does_not_change_the_model(backend: str) -> None:
    skip_unless_installed(backend)
    model = random_model(4).train()
    weight = model.enc0[0][0].weight.detach().clone()
    make_engine(model, backend, (4, 32, 24), strict=True)
    assert model.training and all(m.training for m in model.modules())
    assert torch.equal(model.enc0[0][0].weight, weight)
    assert model.enc0[0][0].weight.is_contiguous()


def test_engine_is_a_snapshot_of_the_weights() -> None:
    model = random_model(4)
    engine = make_engine(model, 'eager', (4, 32, 24))
    volume = check_volume((4, 32, 24), 4)
    label, probability = engine(volume)
    with torch.no_grad():
        model.head.bias.add_(torch.arange(6.0) * 10)
    label2, probability2 = engine(volume)
    np.testing.assert_array_equal(label, label2)
    np.testing.assert_array_equal(probability, probability2)


def test_auto_picks_the_first_available_backend() -> None:
    shape = (4, 48, 40)
    engine = make_engine(random_model(4), 'auto', shape)
    available = [b for b in AUTO_ORDER
                 if all(importlib.util.find_spec(p) is not None for p in PACKAGES.get(b, ()))]
    assert engine.name == available[0]
    assert engine.precision == 'fp32'


def test_deferred_engine_builds_on_first_call() -> None:
    engine = make_engine(random_model(4), 'eager')
    assert isinstance(engine, DeferredEngine)
    assert engine.name == 'eager' and engine.engine is None
    label, probability = engine(check_volume((4, 30, 20), 5))
    assert label.shape == (30, 20) and engine.engine is not None
    label, _ = engine(check_volume((4, 20, 16), 5))  # a new shape rebuilds
    assert label.shape == (20, 16)


def test_missing_package_falls_back_to_eager(monkeypatch: pytest.MonkeyPatch,
                                             caplog: pytest.LogCaptureFixture) -> None:
    real = importlib.util.find_spec
    monkeypatch.setattr(inference.importlib.util, 'find_spec',
                        lambda name, *a: None if name in ('openvino', 'onnxruntime')
                        else real(name, *a))
    model = random_model(4)
    with caplog.at_level(logging.WARNING, logger='volmap_ros.inference'):
        engine = make_engine(model, 'openvino', (4, 24, 16))
    assert engine.name == 'eager'
    assert 'openvino' in caplog.text and 'pip install openvino' in caplog.text
    assert make_engine(model, 'auto', (4, 24, 16)).name == 'eager'
    with pytest.raises(EngineUnavailable, match='onnxruntime'):
        make_engine(model, 'onnxruntime', (4, 24, 16), strict=True)
    assert inference.available_backends() == ('auto', 'eager')


def test_failed_check_falls_back(monkeypatch: pytest.MonkeyPatch) -> None:
    """An engine that disagrees with eager is never used."""
    skip_unless_installed('onnxruntime')
    monkeypatch.setattr(inference, 'agreement', lambda *a: (0.5, 1.0))
    model = random_model(4)
    assert make_engine(model, 'onnxruntime', (4, 24, 16)).name == 'eager'
    with pytest.raises(EngineUnavailable, match='disagrees with eager'):
        make_engine(model, 'onnxruntime', (4, 24, 16), strict=True)


def test_bad_arguments() -> None:
    model = random_model(4)
    with pytest.raises(ValueError, match='backend'):
        make_engine(model, 'tensorrt', (4, 8, 8))
    with pytest.raises(ValueError, match='input_shape'):
        make_engine(model, 'eager', (8, 8))
    assert set(AUTO_ORDER) <= set(BACKENDS)


def test_openvino_without_onnx_uses_its_pytorch_frontend(
        monkeypatch: pytest.MonkeyPatch) -> None:
    skip_unless_installed('openvino')
    real = importlib.util.find_spec
    monkeypatch.setattr(inference.importlib.util, 'find_spec',
                        lambda name, *a: None if name == 'onnx' else real(name, *a))
    shape = (4, 40, 30)
    engine = make_engine(random_model(4), 'openvino', shape, strict=True)
    label, _ = engine(check_volume(shape, 6))
    ref_label, _ = EagerEngine(random_model(4))(check_volume(shape, 6))
    assert np.mean(label == ref_label) >= 0.9999
    assert make_engine(random_model(4), 'onnxruntime', shape).name == 'eager'
