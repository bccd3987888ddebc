"""Inference engines: volume (C, H, W) -> class (H, W) and confidence (H, W).

Backends (``model.backend``; ``volmap bench`` measures them):

* ``eager``: PyTorch eager, BatchNorm folded into the convolutions, channels_last. Always works.
* ``onnxruntime``: the network exported to ONNX in memory, run by ONNX Runtime's CPU provider.
* ``openvino``: the same graph compiled by OpenVINO for the CPU at ``model.precision``
  (:mod:`volmap_ros.precision`): fp32 (pinned: OpenVINO would otherwise pick bf16 on CPUs with
  AMX), bf16 or int8 (the NNCF-quantised IR shipped beside the weights); ``auto`` takes the
  fastest that agrees with fp32 on the check frames shipped with the weights.
* ``openvino-bf16``: an alias of ``openvino`` with precision ``bf16`` (kept for old configs).
* ``auto``: the first of :data:`AUTO_ORDER` that builds and agrees with eager.

Every engine but eager is built for one input shape, checked against eager on a sparse test
volume when it is built and, if its package is missing or anything fails, replaced by the next
candidate (eager last); ``strict=True`` raises :class:`EngineUnavailable` instead. ONNX graphs
are exported in memory, never downloaded; OpenVINO keeps the IR of an export in its cache
folder (``$VOLMAP_CACHE_DIR``, default ~/.cache/volmap_ros; ``off``: no IR cache) under a key
of the weights, the shape and the versions, so that a restart reads it instead of exporting
again (about 1 s). Engines from :func:`make_engine` are snapshots of the weights at creation:
rebuild one after changing them. Each carries its precision ``decision`` (what runs and why).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
import hashlib
import importlib
import importlib.util
import io
import logging
import math
import os
from pathlib import Path
from typing import Any, Callable, Protocol, Sequence
import warnings

import numpy as np
import torch
from torch import nn

from volmap_ros.config import BACKENDS, PRECISIONS, VolMapConfig
from volmap_ros.errors import VolmapError
from volmap_ros.model import resolve_weights, shipped_weights_path, VolMapNet
from volmap_ros.point_head import HeadWeights
from volmap_ros.precision import (cache_key, cache_path, candidates, check_frames_header,
                                  cpu_flags, cpu_precisions, decide, Decision, load_check_frames,
                                  measure, read_cached, Trial, write_cached)

AUTO_ORDER = ('openvino', 'onnxruntime', 'eager')
"""What ``auto`` tries, fastest first as measured by ``volmap bench`` on a 2-core Xeon (AVX-512):
OpenVINO fp32 3.7 ms, ONNX Runtime 5.8 ms, eager 5.7 ms for the cocoon grid (docs/performance.md).
OpenVINO then runs at ``model.precision`` (auto: bf16 or int8 only where they pass the check)."""

ONNX_OPSET = 17

_PACKAGES = {'onnxruntime': ('onnx', 'onnxruntime'), 'openvino': ('openvino',),
             'openvino-bf16': ('openvino',), 'openvino-int8': ('openvino',), 'eager': ()}

_LOG = logging.getLogger(__name__)


class EngineUnavailable(VolmapError, RuntimeError):
    """A backend cannot run here: its package is missing, or export, compilation or the check
    against eager failed. The message names the backend and the cause."""


class InferenceEngine(Protocol):
    """What the pipeline calls once per cycle.

    ``point_head`` is the network's point head as numpy arrays (None: cells only); with one,
    the pipeline calls :meth:`point_inputs` instead, which also returns the head's cell term.
    """

    name: str
    point_head: HeadWeights | None

    def __call__(self, volume: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(C, H, W) float32 -> (class (H, W) uint8, softmax probability (H, W) float32)."""

    def point_inputs(self, volume: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(C, H, W) -> class (H, W), probability (H, W) and the point head's cell term
        (H * W, hidden) float32, one contiguous row per cell."""


def head_weights(model: nn.Module) -> HeadWeights | None:
    """The per-point part of ``model``'s point head as float32 arrays; None without one."""
    head = getattr(model, 'point_head', None)
    if head is None:
        return None
    with torch.no_grad():
        return HeadWeights(
            np.ascontiguousarray(head.point.weight.detach().float().cpu().numpy().T),
            np.ascontiguousarray(head.out.weight.detach().float().cpu().numpy().T),
            np.ascontiguousarray(head.out.bias.detach().float().cpu().numpy()))


def _cell_rows(cell_term: np.ndarray) -> np.ndarray:
    """A (H, W, hidden) cell term (a batch axis of 1 allowed) -> (H * W, hidden) contiguous."""
    return np.ascontiguousarray(cell_term.reshape(-1, cell_term.shape[-1]), np.float32)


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
        self.point_head = head_weights(self.model)

    @staticmethod
    def _input(volume: np.ndarray) -> torch.Tensor:
        return torch.from_numpy(volume).unsqueeze(0).contiguous(memory_format=torch.channels_last)

    def logits(self, volume: np.ndarray) -> torch.Tensor:
        """(C, H, W) float32 -> (K, H, W) logits."""
        with torch.inference_mode():
            return self.model(self._input(volume))[0]

    def __call__(self, volume: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return label_confidence(self.logits(volume))

    def point_inputs(self, volume: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        with torch.inference_mode():
            logits, cell_term = self.model.head_inputs(self._input(volume))
        return (*label_confidence(logits[0]), _cell_rows(cell_term.numpy()))


class NetworkOutputs(nn.Module):
    """Network -> what every exported graph computes: its logits (B, K, H, W), and for a network
    with a point head (logits, cell term (B, H, W, hidden))."""

    def __init__(self, model: nn.Module) -> None:
        super().__init__()
        self.model = model

    def forward(self, x: torch.Tensor) -> torch.Tensor | tuple[torch.Tensor, torch.Tensor]:
        if getattr(self.model, 'point_head', None) is None:
            return self.model(x)
        return self.model.head_inputs(x)


class LabelHead(nn.Module):
    """:class:`NetworkOutputs` + softmax + max over classes, for graphs that return (label,
    probability) and, for a network with a point head, its cell term (B, H, W, hidden) third."""

    def __init__(self, outputs: nn.Module) -> None:
        super().__init__()
        self.outputs = outputs

    def forward(self, x: torch.Tensor) -> tuple[torch.Tensor, ...]:
        out = self.outputs(x)
        logits, rest = (out, ()) if isinstance(out, torch.Tensor) else (out[0], tuple(out[1:]))
        probability, label = torch.softmax(logits, dim=1).max(dim=1)
        return (label.to(torch.uint8), probability, *rest)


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
    (label (1, H, W) uint8, probability (1, H, W) float32) instead of logits (1, K, H, W). A
    network with a point head returns its cell term (1, H, W, hidden) as a further output.

    Exports a frozen eval-mode copy (the exporter restores the training flags of what it is
    given, recursively, so the caller's model is never handed to it).
    """
    if importlib.util.find_spec('onnx') is None:
        raise EngineUnavailable('ONNX export needs the Python package onnx (pip install onnx)')
    network = fold_batchnorm(model)
    point = getattr(network, 'point_head', None) is not None
    outputs = NetworkOutputs(network)
    module = (LabelHead(outputs) if with_head else outputs).eval()
    example = torch.zeros((1, *input_shape), dtype=torch.float32)
    buffer = io.BytesIO()
    names = (['label', 'probability'] if with_head else ['logits']) + (
        ['cell_term'] if point else [])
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
        self.point_head = head_weights(model)

    def _run(self, volume: np.ndarray) -> list[np.ndarray]:
        x = np.ascontiguousarray(volume, dtype=np.float32)[None]
        return self.session.run(None, {self._input: x})

    def logits(self, volume: np.ndarray) -> np.ndarray:
        """(C, H, W) float32 -> (K, H, W) logits."""
        return self._run(volume)[0][0]

    def __call__(self, volume: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return label_confidence_numpy(self.logits(volume))

    def point_inputs(self, volume: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        logits, cell_term = self._run(volume)[:2]
        return (*label_confidence_numpy(logits[0]), _cell_rows(cell_term))


class OpenVinoEngine:
    """OpenVINO CPU plugin, fp32, bf16 or int8, for one input shape; softmax and argmax in the
    graph.

    ``int8`` runs the NNCF-quantised IR at ``int8_ir`` (made by ``tools/precision_assets.py``
    from these weights: the IR records their :func:`model_digest`, checked here); the layers
    it leaves unquantised run in f32. ``onnx``: an export of ``model`` to reuse (fp32/bf16).
    """

    def __init__(self, model: nn.Module, input_shape: Sequence[int], precision: str = 'fp32',
                 threads: int | None = None, *, int8_ir: str | os.PathLike | None = None,
                 onnx: bytes | None = None, digest: str | None = None) -> None:
        if precision not in PRECISIONS[1:]:
            raise ValueError(f'precision: expected one of {", ".join(PRECISIONS[1:])}, got '
                             f'{precision!r}')
        self.name = 'openvino' if precision == 'fp32' else f'openvino-{precision}'
        self.precision = precision
        ov = _import(self.name, 'openvino')

        self.input_shape = tuple(int(v) for v in input_shape)
        core = ov.Core()
        hint = 'bf16' if precision == 'bf16' else 'f32'
        if precision == 'bf16' and 'BF16' not in core.get_property(
                'CPU', 'OPTIMIZATION_CAPABILITIES'):
            raise EngineUnavailable('openvino-bf16: this CPU has no bf16 support '
                                    '(needs AVX512-BF16 or AMX)')
        try:
            if precision == 'int8':
                graph = self._read_int8(core, model, int8_ir, digest)
            else:
                graph = self._graph(ov, core, model, onnx, digest)
            self._compiled = core.compile_model(graph, 'CPU', {
                'INFERENCE_PRECISION_HINT': hint,
                'INFERENCE_NUM_THREADS': threads or torch.get_num_threads(),
                'NUM_STREAMS': 1,
                'PERFORMANCE_HINT': 'LATENCY',
                'ENABLE_CPU_PINNING': False,  # a shared machine: let the OS move the threads
            })
        except EngineUnavailable:
            raise
        except Exception as exc:  # noqa: BLE001 - OpenVINO raises RuntimeError and others
            raise EngineUnavailable(f'{self.name}: OpenVINO could not compile the graph: '
                                    f'{exc}') from None
        actual = self._compiled.get_property('INFERENCE_PRECISION_HINT')
        if actual != (ov.Type.bf16 if precision == 'bf16' else ov.Type.f32):
            raise EngineUnavailable(f'{self.name}: OpenVINO runs at {actual}, not {hint}')
        self._request = self._compiled.create_infer_request()
        self.point_head = head_weights(model)
        if self.point_head is not None and len(self._compiled.outputs) < 3:
            raise EngineUnavailable(f'{self.name}: the graph has no point-head output (an IR '
                                    'exported without the head)')

    def _graph(self, ov: Any, core: Any, model: nn.Module, onnx: bytes | None,
               digest: str | None) -> Any:
        """The network + head as an OpenVINO model: from the IR cache (keyed by the weights,
        the shape and the versions), else exported to ONNX in memory and then cached."""
        cached = _graph_cache(digest or model_digest(model), self.input_shape)
        if onnx is None and cached is not None and cached.is_file():
            try:
                return core.read_model(str(cached))
            except RuntimeError:
                pass  # a damaged cache entry: export again
        try:
            graph = core.read_model(onnx or export_onnx(model, self.input_shape,
                                                        with_head=True))
        except EngineUnavailable:  # no onnx package: OpenVINO's own PyTorch frontend
            example = torch.zeros((1, *self.input_shape))
            with warnings.catch_warnings():
                warnings.simplefilter('ignore')
                graph = ov.convert_model(LabelHead(NetworkOutputs(fold_batchnorm(model))).eval(),
                                         example_input=example)
        if cached is not None:
            try:
                cached.parent.mkdir(parents=True, exist_ok=True)
                partial = cached.with_name(f'{cached.stem}.{os.getpid()}.xml')
                ov.save_model(graph, str(partial), compress_to_fp16=False)
                partial.with_suffix('.bin').replace(cached.with_suffix('.bin'))
                partial.replace(cached)
            except (OSError, RuntimeError):
                pass  # an unwritable cache: export at every start
        return graph

    def _read_int8(self, core: Any, model: nn.Module, path: str | os.PathLike | None,
                   digest: str | None) -> Any:
        if path is None or not Path(path).is_file():
            raise EngineUnavailable(f'openvino-int8: no int8 IR for these weights ({path})')
        graph = core.read_model(str(path))
        recorded = (graph.get_rt_info(INT8_RT_KEY).astype(str)
                    if graph.has_rt_info(INT8_RT_KEY) else '')
        if recorded != (digest or model_digest(model)):
            raise EngineUnavailable(f'openvino-int8: {path} was quantised from other weights '
                                    f'(sha256 {recorded[:12] or "not recorded"}); rebuild it '
                                    'with tools/precision_assets.py int8')
        shape = tuple(graph.input(0).get_partial_shape().to_shape())
        if shape != (1, *self.input_shape):
            raise EngineUnavailable(f'openvino-int8: {path} takes input {list(shape)}, the '
                                    f'grid is {list(self.input_shape)}')
        return graph

    def __call__(self, volume: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        x = np.ascontiguousarray(volume, dtype=np.float32)[None]
        outputs = self._request.infer(x, share_inputs=True, share_outputs=False)
        return outputs[0][0], outputs[1][0]

    def point_inputs(self, volume: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        x = np.ascontiguousarray(volume, dtype=np.float32)[None]
        outputs = self._request.infer(x, share_inputs=True, share_outputs=False)
        return outputs[0][0], outputs[1][0], _cell_rows(outputs[2])


INT8_RT_KEY = ['volmap', 'weights_sha256']
"""Where an int8 IR records the :func:`model_digest` of the weights it was quantised from."""


def model_digest(model: nn.Module) -> str:
    """sha256 (hex) of the network's state (names and values of its parameters and buffers):
    the name of the weights in the int8 IR, the IR cache and the precision cache."""
    digest = hashlib.sha256()
    for name, tensor in sorted(model.state_dict().items()):
        digest.update(name.encode())
        digest.update(tensor.detach().cpu().contiguous().numpy().tobytes())
    return digest.hexdigest()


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
# real check is the IoU on held-out data, see docs/performance.md).
_CHECK_LIMITS = {'fp32': (0.9999, 1e-3), 'bf16': (0.98, 0.05), 'int8': (0.9, 0.5)}


def _verify(engine: InferenceEngine, model: nn.Module, backend: str,
            input_shape: Sequence[int]) -> None:
    """EngineUnavailable unless ``engine`` agrees with eager on :func:`check_volume`."""
    min_same, max_diff = _CHECK_LIMITS[getattr(engine, 'precision', 'fp32')]
    reference = EagerEngine(model, fold_bn=True)
    volume = check_volume(input_shape)
    same, diff = agreement(engine, reference, volume)
    if same < min_same or not diff <= max_diff:
        raise EngineUnavailable(f'{backend}: disagrees with eager on the check volume '
                                f'({same:.4%} same class, max probability difference '
                                f'{diff:.2g})')
    if reference.point_head is not None:
        term, ref_term = engine.point_inputs(volume)[2], reference.point_inputs(volume)[2]
        scale = max(float(np.abs(ref_term).max()), 1.0)
        gap = float(np.abs(term - ref_term).max()) / scale if term.shape == ref_term.shape \
            else math.inf
        if not gap <= max_diff:
            raise EngineUnavailable(f'{backend}: its point-head cell term disagrees with '
                                    f"eager's on the check volume (relative gap {gap:.2g})")


def _build(model: nn.Module, backend: str, input_shape: Sequence[int]) -> InferenceEngine:
    builders: dict[str, Callable[[], InferenceEngine]] = {
        'eager': lambda: EagerEngine(model, fold_bn=True),
        'onnxruntime': lambda: OnnxRuntimeEngine(model, input_shape),
        'openvino': lambda: OpenVinoEngine(model, input_shape, 'fp32'),
        'openvino-bf16': lambda: OpenVinoEngine(model, input_shape, 'bf16'),
    }
    engine = builders[backend]()
    if backend != 'eager':
        _verify(engine, model, backend, input_shape)
    return engine


@dataclass(frozen=True)
class PrecisionAssets:
    """What the precision check uses beside the weights.

    Attributes:
        check: the check frames (``.check.npz``), None: none (``auto`` then runs fp32).
        int8: the int8 IR (``.int8.xml``), None: none (no int8 candidate).
    """

    check: Path | None = None
    int8: Path | None = None


def precision_assets(config: VolMapConfig, weights: str | os.PathLike | None = None
                     ) -> PrecisionAssets:
    """The assets of the weights :func:`~volmap_ros.model.resolve_weights` picks: beside them
    ``<name>.int8.xml`` and ``<name>.check.npz``, else the preset's shipped check frames."""
    path = resolve_weights(config, weights)
    check = path.with_suffix('.check.npz')
    if not check.is_file():
        check = shipped_weights_path(config.model.preset).with_suffix('.check.npz')
    int8 = path.with_suffix('.int8.xml')
    return PrecisionAssets(check if check.is_file() else None,
                           int8 if int8.is_file() else None)


def _graph_cache(digest: str, shape: Sequence[int]) -> Path | None:
    """Where the OpenVINO IR of the model of ``digest`` (:func:`model_digest`; with the label
    head) for ``shape`` is cached: under
    the precision cache's folder, named by the weights, the shape and the versions of torch and
    OpenVINO. None where ``VOLMAP_CACHE_DIR`` is ``off``."""
    path = cache_path()
    if path is None:
        return None
    key = cache_key({'weights': digest, 'shape': list(shape), 'torch': torch.__version__,
                     'openvino': _package_version('openvino'), 'opset': ONNX_OPSET})
    return path.parent / 'graphs' / f'{key[:32]}.xml'


def _num_classes(model: nn.Module) -> int:
    """K: the network config's, else the output channels of its last convolution."""
    config = getattr(model, 'config', None)
    if config is not None and hasattr(config, 'num_classes'):
        return int(config.num_classes)
    convolutions = [m for m in model.modules() if isinstance(m, nn.Conv2d)]
    return int(convolutions[-1].out_channels)


def _file_digest(*paths: Path) -> str:
    digest = hashlib.sha256()
    for path in paths:
        digest.update(path.read_bytes())
    return digest.hexdigest()


def _package_version(name: str) -> str:
    import importlib.metadata

    try:
        return importlib.metadata.version(name)
    except importlib.metadata.PackageNotFoundError:
        return ''


def _openvino(model: nn.Module, shape: tuple[int, ...], requested: str,
              assets: PrecisionAssets | None, strict: bool) -> InferenceEngine:
    """The OpenVINO engine at the precision :mod:`volmap_ros.precision` decides; the engine
    carries the :class:`~volmap_ros.precision.Decision` as ``decision``."""
    assets = assets or PrecisionAssets()
    int8_ir = assets.int8 if assets.int8 is not None and assets.int8.is_file() else None
    wanted, notes = candidates(requested, cpu_precisions(), int8_ir is not None)
    header = None
    if len(wanted) > 1 and assets.check is not None:
        header = check_frames_header(assets.check)
        if header[1] != shape:
            notes.append(f'the check frames are for grid {list(header[1])}, not {list(shape)}')
            header = None
    if len(wanted) == 1 or (header is None and requested == 'auto'):
        engine = _build(model, 'openvino', shape)
        if header is None and len(wanted) > 1:
            notes.append('no check frames for these weights')
        decision = decide(requested, [], notes)
    elif header is None:  # a named reduced precision without check frames: run it, unchecked
        engine = OpenVinoEngine(model, shape, requested, int8_ir=int8_ir)
        _verify(engine, model, engine.name, shape)
        decision = Decision(requested, requested, 'as configured, NOT checked '
                            f'against fp32 ({"; ".join(notes) or "no check frames"})')
    else:
        engine, decision = _measured(model, shape, requested, wanted, notes, assets.check,
                                     header[0], int8_ir)
    if decision.fallback and strict:
        raise EngineUnavailable(decision.line())
    (_LOG.warning if decision.fallback else _LOG.info)(decision.line())
    engine.decision = decision  # type: ignore[attr-defined]
    return engine


def _measured(model: nn.Module, shape: tuple[int, ...], requested: str,
              wanted: Sequence[str], notes: list[str], check: Path, check_digest: str,
              int8_ir: Path | None) -> tuple[InferenceEngine, Decision]:
    """Measure (or read the cache for) the ``wanted`` precisions on the check frames at
    ``check``; the chosen engine and the decision."""
    digest = model_digest(model)
    key = cache_key({
        'weights': digest, 'check': check_digest, 'shape': list(shape),
        'int8': _file_digest(int8_ir, int8_ir.with_suffix('.bin')) if int8_ir else None,
        'openvino': _package_version('openvino'), 'cpu': cpu_flags(),
        'threads': torch.get_num_threads()})
    cached = read_cached(key, wanted)
    if cached is not None:
        decision = decide(requested, cached, notes, cached=True)
        try:
            chosen = OpenVinoEngine(model, shape, decision.precision, int8_ir=int8_ir,
                                    digest=digest)
            if decision.precision == 'fp32':
                _verify(chosen, model, 'openvino', shape)
            return chosen, decision
        except EngineUnavailable:
            pass  # the cache is stale: measure again
    onnx = export_onnx(model, shape, with_head=True)
    engines: dict[str, InferenceEngine] = {}
    failed = []
    for name in wanted:
        try:
            engines[name] = OpenVinoEngine(model, shape, name, int8_ir=int8_ir, onnx=onnx,
                                           digest=digest)
        except EngineUnavailable as exc:
            if name == 'fp32':
                raise
            failed.append(Trial(name, error=str(exc)))
    _verify(engines['fp32'], model, 'openvino', shape)
    frames = load_check_frames(check)
    trials = measure(engines, frames, _num_classes(model)) + failed
    write_cached(key, trials)
    decision = decide(requested, trials, notes)
    return engines[decision.precision], decision


class DeferredEngine:
    """Builds the engine on the first call, when the volume's shape is known; rebuilds if the
    shape changes. ``name`` is the backend asked for until then, the engine's name after."""

    def __init__(self, model: nn.Module, backend: str, strict: bool = False,
                 precision: str = 'auto', assets: PrecisionAssets | None = None) -> None:
        self._model = copy.deepcopy(model).eval()  # a snapshot of the weights
        self._backend = backend
        self._strict = strict
        self._precision = precision
        self._assets = assets
        self._engine: InferenceEngine | None = None
        self._shape: tuple[int, ...] | None = None
        self.point_head = head_weights(self._model)

    @property
    def name(self) -> str:
        return self._engine.name if self._engine is not None else self._backend

    @property
    def engine(self) -> InferenceEngine | None:
        """The engine built so far (None before the first call)."""
        return self._engine

    @property
    def decision(self) -> Decision | None:
        """The built engine's precision decision (None before the first call)."""
        return getattr(self._engine, 'decision', None)

    def _built(self, volume: np.ndarray) -> InferenceEngine:
        if self._engine is None or volume.shape != self._shape:
            self._engine = make_engine(self._model, self._backend, volume.shape,
                                       strict=self._strict, precision=self._precision,
                                       assets=self._assets)
            self._shape = tuple(volume.shape)
        return self._engine

    def __call__(self, volume: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return self._built(volume)(volume)

    def point_inputs(self, volume: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return self._built(volume).point_inputs(volume)


def make_engine(model: VolMapNet | nn.Module, backend: str = 'auto',
                input_shape: Sequence[int] | None = None, *, strict: bool = False,
                precision: str = 'auto', assets: PrecisionAssets | None = None
                ) -> InferenceEngine:
    """The engine for ``backend`` (one of :data:`BACKENDS`) and volumes of ``input_shape``
    (C, H, W); without a shape, a :class:`DeferredEngine` that builds on the first call.

    ``auto`` tries :data:`AUTO_ORDER`; a named backend that cannot run falls back to eager with
    a logged warning, or raises :class:`EngineUnavailable` when ``strict``. ``precision`` (one
    of PRECISIONS) applies to the OpenVINO engine, decided by :mod:`volmap_ros.precision` on
    the check frames of ``assets`` (without them ``auto`` is fp32); ``openvino-bf16`` is
    ``openvino`` at ``bf16``. A named reduced precision that cannot be used is fp32 with a
    warning (EngineUnavailable when ``strict``). Engines carry their ``decision``. The model
    is not changed.
    """
    if backend not in BACKENDS:
        raise ValueError(f'backend: expected one of {", ".join(BACKENDS)}, got {backend!r}')
    if precision not in PRECISIONS:
        raise ValueError(f'precision: expected one of {", ".join(PRECISIONS)}, got '
                         f'{precision!r}')
    if backend == 'openvino-bf16':  # the alias
        backend, precision = 'openvino', 'bf16'
    if input_shape is None:
        return DeferredEngine(model, backend, strict, precision, assets)
    shape = tuple(int(v) for v in input_shape)
    if len(shape) != 3 or min(shape) < 1:
        raise ValueError(f'input_shape: expected (C, H, W) positive, got {input_shape!r}')
    candidates = AUTO_ORDER if backend == 'auto' else (backend,)
    if not strict and candidates[-1] != 'eager':
        candidates += ('eager',)
    failures = []
    for candidate in candidates:
        try:
            if candidate == 'openvino':
                engine = _openvino(model, shape, precision, assets, strict)
            else:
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
        if not hasattr(engine, 'decision'):
            engine.decision = _fp32_decision(engine.name, precision)  # type: ignore
            if engine.decision.fallback:  # type: ignore[attr-defined]
                _LOG.warning(engine.decision.line())  # type: ignore[attr-defined]
        return engine
    raise EngineUnavailable('; '.join(failures))  # unreachable: eager always builds


def _fp32_decision(name: str, requested: str) -> Decision:
    """Why an engine other than OpenVINO runs fp32."""
    if requested in ('auto', 'fp32'):
        return Decision('fp32', requested, f'the {name} engine runs fp32')
    return Decision('fp32', requested, f'{requested} applies to the openvino engine; '
                    f'the {name} engine runs fp32', fallback=True)
