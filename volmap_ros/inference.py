"""Inference engines: volume (C, H, W) -> class (H, W) and confidence (H, W).

Backends (``model.backend``; ``volmap bench`` measures them):

* ``eager``: PyTorch eager, BatchNorm folded into the convolutions, channels_last. Always works.
* ``onnxruntime``: the network exported to ONNX in memory, run by ONNX Runtime's CPU provider.
* ``openvino``: the same ONNX graph compiled by OpenVINO for the CPU, fp32 (the precision is
  pinned: OpenVINO would otherwise pick bf16 on CPUs with AMX).
* ``openvino-bf16``: OpenVINO with bf16 inference precision (AMX / AVX512-BF16 CPUs only); a
  reduced-precision path, opt-in until its IoU is checked against fp32 on held-out data.
* ``auto``: the first of :data:`AUTO_ORDER` that builds and agrees with eager (fp32 only).

Every engine but eager is built for one input shape, checked against eager on a sparse test
volume when it is built and, if its package is missing or anything fails, replaced by the next
candidate (eager last); ``strict=True`` raises :class:`EngineUnavailable` instead. ONNX graphs
are exported in memory, never cached on disk, never downloaded. Engines from
:func:`make_engine` are snapshots of the weights at creation: rebuild one after changing them.
"""

from __future__ import annotations

import copy
import importlib
import importlib.util
import io
import logging
import os
from typing import Any, Callable, Protocol, Sequence
import warnings

import numpy as np
import torch
from torch import nn

from volmap_ros.config import BACKENDS
from volmap_ros.errors import VolmapError
from volmap_ros.model import VolMapNet

AUTO_ORDER = ('openvino', 'onnxruntime', 'eager')
"""What ``auto`` tries, fastest first as measured by ``volmap bench`` on a 2-core Xeon (AVX-512):
OpenVINO fp32 3.7 ms, ONNX Runtime 5.8 ms, eager 5.7 ms for the cocoon grid (README, Performance).
Reduced precision is never picked automatically."""

ONNX_OPSET = 17

_PACKAGES = {'onnxruntime': ('onnx', 'onnxruntime'), 'openvino': ('openvino',),
             'openvino-bf16': ('openvino',), 'eager': ()}

_LOG = logging.getLogger(__name__)


class EngineUnavailable(VolmapError, RuntimeError):
    """A backend cannot run here: its package is missing, or export, compilation or the check
    against eager failed. The message names the backend and the cause."""


class InferenceEngine(Protocol):
    """What the pipeline calls once per cycle."""

    name: str

    def __call__(self, volume: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(C, H, W) float32 -> (class (H, W) uint8, softmax probability (H, W) float32)."""


def set_threads(threads: int) -> int:
    """Use ``threads`` intra-op threads (0 = all cores); returns the number set.

    PyTorch uses it at once; ONNX Runtime and OpenVINO engines read it when they are built.
    """
    count = threads or os.cpu_count() or 1
    torch.set_num_threads(count)
    return count


def available_backends() -> tuple[str, ...]:
    """The backends whose packages are installed (without importing them), ``auto`` first."""
    found = [name for name, packages in _PACKAGES.items()
             if all(importlib.util.find_spec(p) is not None for p in packages)]
    return ('auto',) + tuple(name for name in BACKENDS if name in found)


def label_confidence(logits: torch.Tensor) -> tuple[np.ndarray, np.ndarray]:
    """(K, H, W) logits -> (argmax (H, W) uint8, its softmax probability (H, W) float32)."""
    with torch.inference_mode():
        probability, label = torch.softmax(logits, dim=0).max(dim=0)
    return label.to(torch.uint8).numpy(), probability.numpy()


def label_confidence_numpy(logits: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`label_confidence` in numpy, (K, H, W) float32 -> (H, W) uint8, (H, W) float32.

    For engines with a thread pool of their own: a torch op here would wake torch's OpenMP
    threads while that pool's threads still spin, and the two fight over the cores.
    """
    label = np.argmax(logits, axis=0).astype(np.uint8)
    shifted = logits - np.max(logits, axis=0)
    np.exp(shifted, out=shifted)
    return label, np.reciprocal(np.sum(shifted, axis=0))  # softmax at the argmax


def fold_batchnorm(model: nn.Module) -> nn.Module:
    """A copy of ``model`` in eval mode where each Conv2d followed by a BatchNorm2d inside an
    ``nn.Sequential`` absorbs it (the BatchNorm becomes an Identity). Exact in eval mode up to
    float rounding; the model passed in is not changed."""
    folded = copy.deepcopy(model).eval()
    with torch.no_grad():
        for container in folded.modules():
            if not isinstance(container, nn.Sequential):
                continue
            items = list(container._modules.items())
            for (_, conv), (bn_name, bn) in zip(items, items[1:]):
                if not (isinstance(conv, nn.Conv2d) and isinstance(bn, nn.BatchNorm2d)
                        and bn.track_running_stats and bn.running_var is not None):
                    continue
                var = bn.running_var.double()
                gamma = (bn.weight.double() if bn.weight is not None
                         else torch.ones_like(var))
                beta = bn.bias.double() if bn.bias is not None else torch.zeros_like(var)
                scale = gamma / torch.sqrt(var + bn.eps)
                bias = (conv.bias.double() if conv.bias is not None
                        else torch.zeros_like(var))
                weight = conv.weight.double() * scale.reshape(-1, 1, 1, 1)
                conv.weight = nn.Parameter(weight.to(conv.weight.dtype), requires_grad=False)
                conv.bias = nn.Parameter(((bias - bn.running_mean.double()) * scale + beta)
                                         .to(conv.weight.dtype), requires_grad=False)
                container._modules[bn_name] = nn.Identity()
    return folded


class EagerEngine:
    """PyTorch eager, channels_last, inference mode.

    ``EagerEngine(model)`` runs the live ``model`` (put in eval mode and channels_last in place),
    so it sees later weight updates; ``fold_bn=True`` (what :func:`make_engine` uses) runs a
    frozen copy with BatchNorm folded into the convolutions, about 10 % faster.
    """

    name = 'eager'
    precision = 'fp32'

    def __init__(self, model: nn.Module, fold_bn: bool = False) -> None:
        if fold_bn:
            model = fold_batchnorm(model)
        self.model = model.eval().to(memory_format=torch.channels_last)

    def logits(self, volume: np.ndarray) -> torch.Tensor:
        """(C, H, W) float32 -> (K, H, W) logits."""
        x = torch.from_numpy(volume).unsqueeze(0).contiguous(memory_format=torch.channels_last)
        with torch.inference_mode():
            return self.model(x)[0]

    def __call__(self, volume: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return label_confidence(self.logits(volume))


class _LabelHead(nn.Module):
    """Network + softmax + max over classes, for graphs that return (label, probability)."""

    def __init__(self, model: nn.Module) -> None:
        super().__init__()
        self.model = model

    def forward(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        probability, label = torch.softmax(self.model(x), dim=1).max(dim=1)
        return label.to(torch.uint8), probability


def _require(backend: str) -> None:
    missing = [p for p in _PACKAGES[backend] if importlib.util.find_spec(p) is None]
    if missing:
        raise EngineUnavailable(f'backend {backend!r} needs the Python package(s) '
                                f'{", ".join(missing)} (pip install {" ".join(missing)})')


def _import(backend: str, package: str) -> Any:
    """Import a backend's package; EngineUnavailable if it is missing or broken."""
    _require(backend)
    try:
        return importlib.import_module(package)
    except ImportError as exc:
        raise EngineUnavailable(f'backend {backend!r}: importing {package} failed: '
                                f'{exc}') from None


def export_onnx(model: nn.Module, input_shape: Sequence[int], with_head: bool = False) -> bytes:
    """The network as an ONNX model (bytes) for input (1, C, H, W); ``with_head`` makes it return
    (label (1, H, W) uint8, probability (1, H, W) float32) instead of logits (1, K, H, W).

    Exports a frozen eval-mode copy (the exporter restores the training flags of what it is
    given, recursively, so the caller's model is never handed to it).
    """
    if importlib.util.find_spec('onnx') is None:
        raise EngineUnavailable('ONNX export needs the Python package onnx (pip install onnx)')
    network = fold_batchnorm(model)
    module = (_LabelHead(network) if with_head else network).eval()
    example = torch.zeros((1, *input_shape), dtype=torch.float32)
    buffer = io.BytesIO()
    names = ['label', 'probability'] if with_head else ['logits']
    try:
        with warnings.catch_warnings(), torch.no_grad():
            warnings.simplefilter('ignore')
            torch.onnx.export(module, (example,), buffer, input_names=['volume'],
                              output_names=names, opset_version=ONNX_OPSET, dynamo=False,
                              do_constant_folding=True)
    except Exception as exc:  # noqa: BLE001 - the exporter raises many types
        raise EngineUnavailable(f'ONNX export failed: {type(exc).__name__}: {exc}') from None
    return buffer.getvalue()


class OnnxRuntimeEngine:
    """ONNX Runtime CPU provider over an in-memory ONNX export, for one input shape."""

    name = 'onnxruntime'
    precision = 'fp32'

    def __init__(self, model: nn.Module, input_shape: Sequence[int],
                 threads: int | None = None) -> None:
        ort = _import(self.name, 'onnxruntime')

        self.input_shape = tuple(int(v) for v in input_shape)
        options = ort.SessionOptions()
        options.intra_op_num_threads = threads or torch.get_num_threads()
        options.inter_op_num_threads = 1
        options.execution_mode = ort.ExecutionMode.ORT_SEQUENTIAL
        options.graph_optimization_level = ort.GraphOptimizationLevel.ORT_ENABLE_ALL
        options.log_severity_level = 3
        try:
            self.session = ort.InferenceSession(export_onnx(model, self.input_shape), options,
                                                providers=['CPUExecutionProvider'])
        except Exception as exc:  # noqa: BLE001 - ORT's errors derive from Exception only
            raise EngineUnavailable(f'ONNX Runtime could not load the graph: {exc}') from None
        self._input = self.session.get_inputs()[0].name

    def logits(self, volume: np.ndarray) -> np.ndarray:
        """(C, H, W) float32 -> (K, H, W) logits."""
        x = np.ascontiguousarray(volume, dtype=np.float32)[None]
        return self.session.run(None, {self._input: x})[0][0]

    def __call__(self, volume: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return label_confidence_numpy(self.logits(volume))


class OpenVinoEngine:
    """OpenVINO CPU plugin, fp32 or bf16, for one input shape; softmax and argmax in the graph."""

    def __init__(self, model: nn.Module, input_shape: Sequence[int], precision: str = 'fp32',
                 threads: int | None = None) -> None:
        if precision not in ('fp32', 'bf16'):
            raise ValueError(f'precision: expected fp32 or bf16, got {precision!r}')
        self.name = 'openvino' if precision == 'fp32' else 'openvino-bf16'
        self.precision = precision
        ov = _import(self.name, 'openvino')

        self.input_shape = tuple(int(v) for v in input_shape)
        core = ov.Core()
        hint = 'f32' if precision == 'fp32' else 'bf16'
        if precision == 'bf16' and 'BF16' not in core.get_property(
                'CPU', 'OPTIMIZATION_CAPABILITIES'):
            raise EngineUnavailable('openvino-bf16: this CPU has no bf16 support '
                                    '(needs AVX512-BF16 or AMX)')
        try:
            try:
                graph = core.read_model(export_onnx(model, self.input_shape, with_head=True))
            except EngineUnavailable:  # no onnx package: OpenVINO's own PyTorch frontend
                example = torch.zeros((1, *self.input_shape))
                with warnings.catch_warnings():
                    warnings.simplefilter('ignore')
                    graph = ov.convert_model(_LabelHead(fold_batchnorm(model)).eval(),
                                             example_input=example)
            self._compiled = core.compile_model(graph, 'CPU', {
                'INFERENCE_PRECISION_HINT': hint,
                'INFERENCE_NUM_THREADS': threads or torch.get_num_threads(),
                'NUM_STREAMS': 1,
                'PERFORMANCE_HINT': 'LATENCY',
                'ENABLE_CPU_PINNING': False,  # a shared machine: let the OS move the threads
            })
        except Exception as exc:  # noqa: BLE001 - OpenVINO raises RuntimeError and others
            raise EngineUnavailable(f'{self.name}: OpenVINO could not compile the graph: '
                                    f'{exc}') from None
        actual = self._compiled.get_property('INFERENCE_PRECISION_HINT')
        if actual != (ov.Type.f32 if precision == 'fp32' else ov.Type.bf16):
            raise EngineUnavailable(f'{self.name}: OpenVINO runs at {actual}, not {hint}')
        self._request = self._compiled.create_infer_request()

    def __call__(self, volume: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        x = np.ascontiguousarray(volume, dtype=np.float32)[None]
        outputs = self._request.infer(x, share_inputs=True, share_outputs=False)
        return outputs[0][0], outputs[1][0]


def check_volume(input_shape: Sequence[int], seed: int = 0) -> np.ndarray:
    """A sparse volume like the encoder's (C, H, W) float32: ~15 % of cells hold points, values
    in [1/256, 1], the rest 0."""
    rng = np.random.default_rng(seed)
    shape = tuple(int(v) for v in input_shape)
    occupied = rng.random(shape[1:]) < 0.15
    values = rng.uniform(1.0 / 256.0, 1.0, shape).astype(np.float32)
    return values * (occupied & (rng.random(shape) < 0.6))


def agreement(engine: InferenceEngine, reference: InferenceEngine, volume: np.ndarray
              ) -> tuple[float, float]:
    """(share of cells with the same class, max |probability difference|) of two engines."""
    label, probability = engine(volume)
    ref_label, ref_probability = reference(volume)
    same = float(np.mean(label == ref_label))
    return same, float(np.max(np.abs(probability - ref_probability)))


# fp32 engines must match eager almost everywhere; bf16 only within a coarse sanity bound (its
# real check is the IoU on held-out data, see the README, Performance).
_CHECK_LIMITS = {'fp32': (0.9999, 1e-3), 'bf16': (0.98, 0.05)}


def _build(model: nn.Module, backend: str, input_shape: Sequence[int]) -> InferenceEngine:
    builders: dict[str, Callable[[], InferenceEngine]] = {
        'eager': lambda: EagerEngine(model, fold_bn=True),
        'onnxruntime': lambda: OnnxRuntimeEngine(model, input_shape),
        'openvino': lambda: OpenVinoEngine(model, input_shape, 'fp32'),
        'openvino-bf16': lambda: OpenVinoEngine(model, input_shape, 'bf16'),
    }
    engine = builders[backend]()
    if backend != 'eager':
        min_same, max_diff = _CHECK_LIMITS[engine.precision]
        volume = check_volume(input_shape)
        same, diff = agreement(engine, EagerEngine(model, fold_bn=True), volume)
        if same < min_same or not diff <= max_diff:
            raise EngineUnavailable(f'{backend}: disagrees with eager on the check volume '
                                    f'({same:.4%} same class, max probability difference '
                                    f'{diff:.2g})')
    return engine


class DeferredEngine:
    """Builds the engine on the first call, when the volume's shape is known; rebuilds if the
    shape changes. ``name`` is the backend asked for until then, the engine's name after."""

    def __init__(self, model: nn.Module, backend: str, strict: bool = False) -> None:
        self._model = fold_batchnorm(model)
        self._backend = backend
        self._strict = strict
        self._engine: InferenceEngine | None = None
        self._shape: tuple[int, ...] | None = None

    @property
    def name(self) -> str:
        return self._engine.name if self._engine is not None else self._backend

    @property
    def engine(self) -> InferenceEngine | None:
        """The engine built so far (None before the first call)."""
        return self._engine

    def __call__(self, volume: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        if self._engine is None or volume.shape != self._shape:
            self._engine = make_engine(self._model, self._backend, volume.shape,
                                       strict=self._strict)
            self._shape = tuple(volume.shape)
        return self._engine(volume)


def make_engine(model: VolMapNet | nn.Module, backend: str = 'auto',
                input_shape: Sequence[int] | None = None, *, strict: bool = False
                ) -> InferenceEngine:
    """The engine for ``backend`` (one of :data:`BACKENDS`) and volumes of ``input_shape``
    (C, H, W); without a shape, a :class:`DeferredEngine` that builds on the first call.

    ``auto`` tries :data:`AUTO_ORDER`; a named backend that cannot run falls back to eager with
    a logged warning, or raises :class:`EngineUnavailable` when ``strict``. The model is not
    changed.
    """
    if backend not in BACKENDS:
        raise ValueError(f'backend: expected one of {", ".join(BACKENDS)}, got {backend!r}')
    if input_shape is None:
        return DeferredEngine(model, backend, strict)
    shape = tuple(int(v) for v in input_shape)
    if len(shape) != 3 or min(shape) < 1:
        raise ValueError(f'input_shape: expected (C, H, W) positive, got {input_shape!r}')
    candidates = AUTO_ORDER if backend == 'auto' else (backend,)
    if not strict and candidates[-1] != 'eager':
        candidates += ('eager',)
    failures = []
    for candidate in candidates:
        try:
            engine = _build(model, candidate, shape)
        except EngineUnavailable as exc:
            if strict and (backend != 'auto' or candidate == candidates[-1]):
                raise
            failures.append(str(exc))
            continue
        if failures and backend != 'auto':
            _LOG.warning('backend %s unavailable (%s); using %s', backend, '; '.join(failures),
                         engine.name)
        elif failures:
            _LOG.info('auto backend: using %s (%s)', engine.name, '; '.join(failures))
        return engine
    raise EngineUnavailable('; '.join(failures))  # unreachable: eager always builds
