"""PeerPipeline: sensor clouds in, labelled points out, with a peer network in VolMapNet's place.

The same contract as :class:`volmap_ros.pipeline.VolMapPipeline` (it is one: decode and fusion
are shared) so that the evaluation (IoU on raw points), the benchmark, ``volmap compare`` and
the node's offline path run any model. Per cycle: fusion -> the peer's own ``project`` ->
the network -> ``backproject`` (labels and confidence per point). ``cell_index`` is still the
rig grid's cell of each point (stage ``roi``): evaluation scores every model on the same
points (the grid's ROI), and ``model.ground_filter`` acts as it does for VolMapNet.
``cell_classes`` is empty.

Engines: ``eager`` (PyTorch, BatchNorm folded) always; ``openvino`` (fp32, through an ONNX
export of the network with its extra inputs) where the peer exports, built on the first frame
(the input shapes are the projection's) and checked against eager there; a peer that does not
export falls back to eager with a logged warning (``strict``: EngineUnavailable).
"""

from __future__ import annotations

import io
import logging
import time
from typing import Any, Mapping
import warnings

import numpy as np
import torch
from torch import nn

from volmap_ros.config import VolMapConfig
from volmap_ros.fusion import Points
from volmap_ros.inference import EngineUnavailable, fold_batchnorm
from volmap_ros.peers.base import PeerError, PeerNet, Projected, UNLABELLED
from volmap_ros.pipeline import SegmentationResult, VolMapPipeline

LOG = logging.getLogger(__name__)
PEER_BACKENDS = ('auto', 'eager', 'openvino')
"""Engines a peer runs on (``auto``: OpenVINO where the peer exports, else eager)."""
PEER_STAGES = ('fusion', 'projection', 'inference', 'backproject', 'roi')
"""Stages timed per cycle (``decode`` first from segment_arrays / segment_messages,
``ground_filter`` last where ``model.ground_filter`` is on)."""


def _ms(start: float) -> float:
    return (time.perf_counter() - start) * 1000.0


def _batched(projected: Projected) -> tuple[torch.Tensor, dict[str, torch.Tensor]]:
    """One frame's inputs and extra arrays as tensors with a batch axis of 1."""
    inputs = torch.from_numpy(np.ascontiguousarray(projected.inputs))[None]
    extra = {k: torch.from_numpy(np.ascontiguousarray(v))[None]
             for k, v in projected.extra.items()}
    return inputs, extra


class PeerEagerEngine:
    """PyTorch eager on a frozen eval-mode copy (BatchNorm folded): Projected -> (C, P)."""

    name = 'eager'
    precision = 'fp32'

    def __init__(self, model: PeerNet) -> None:
        self.model = fold_batchnorm(model)

    def __call__(self, projected: Projected) -> np.ndarray:
        inputs, extra = _batched(projected)
        with torch.inference_mode():
            return self.model(inputs, **extra)[0].float().numpy()


class _Positional(nn.Module):
    """The peer with its extra inputs as positional arguments, in sorted order (for export)."""

    def __init__(self, model: nn.Module, names: tuple[str, ...]) -> None:
        super().__init__()
        self.model = model
        self.names = names

    def forward(self, inputs: torch.Tensor, *extra: torch.Tensor) -> torch.Tensor:
        return self.model(inputs, **dict(zip(self.names, extra)))


def export_peer_onnx(model: PeerNet, example: Projected) -> bytes:
    """The peer's network as ONNX (bytes) for the shapes of ``example``: inputs ``inputs``
    and the extra arrays by sorted name, output ``logits`` (1, C, P). EngineUnavailable if
    it does not export."""
    import importlib.util
    if not model.EXPORTS:
        raise EngineUnavailable(f'{model.KIND} does not export to ONNX ({type(model).__name__}'
                                '.EXPORTS is False)')
    if importlib.util.find_spec('onnx') is None:
        raise EngineUnavailable('ONNX export needs the Python package onnx (pip install onnx)')
    names = tuple(sorted(example.extra))
    module = _Positional(fold_batchnorm(model), names).eval()
    inputs, extra = _batched(example)
    buffer = io.BytesIO()
    try:
        with warnings.catch_warnings(), torch.no_grad():
            warnings.simplefilter('ignore')
            torch.onnx.export(module, (inputs, *[extra[n] for n in names]), buffer,
                              input_names=['inputs', *names], output_names=['logits'],
                              opset_version=17, dynamo=False, do_constant_folding=True)
    except Exception as exc:  # noqa: BLE001 - the exporter raises many types
        raise EngineUnavailable(f'{model.KIND}: ONNX export failed: {type(exc).__name__}: '
                                f'{" ".join(str(exc).split())[:300]}') from None
    return buffer.getvalue()


class PeerOpenVinoEngine:
    """OpenVINO CPU fp32 over the ONNX export, for the shapes of one projected frame."""

    name = 'openvino'
    precision = 'fp32'

    def __init__(self, model: PeerNet, example: Projected, threads: int | None = None) -> None:
        import importlib.util
        if importlib.util.find_spec('openvino') is None:
            raise EngineUnavailable("backend 'openvino' needs the Python package openvino")
        import openvino as ov

        self.names = tuple(sorted(example.extra))
        self.shapes = _shapes(example)
        graph_bytes = export_peer_onnx(model, example)
        core = ov.Core()
        try:
            self._compiled = core.compile_model(core.read_model(graph_bytes), 'CPU', {
                'INFERENCE_PRECISION_HINT': 'f32',
                'INFERENCE_NUM_THREADS': threads or torch.get_num_threads(),
                'NUM_STREAMS': 1, 'PERFORMANCE_HINT': 'LATENCY', 'ENABLE_CPU_PINNING': False})
        except Exception as exc:  # noqa: BLE001 - OpenVINO raises RuntimeError and others
            raise EngineUnavailable(f'openvino: could not compile {model.KIND}: '
                                    f'{" ".join(str(exc).split())[:300]}') from None
        self._request = self._compiled.create_infer_request()
        reference = PeerEagerEngine(model)(example)
        mine = self(example)
        same = float(np.mean(reference.argmax(axis=0) == mine.argmax(axis=0)))
        scale = float(np.max(np.abs(reference))) or 1.0
        diff = float(np.max(np.abs(reference - mine))) / scale
        if same < 0.999 or not diff <= 1e-3:
            raise EngineUnavailable(f'openvino: {model.KIND} disagrees with eager ({same:.4%} '
                                    f'same class, max relative logit difference {diff:.2g})')

    def __call__(self, projected: Projected) -> np.ndarray:
        arrays = [np.ascontiguousarray(projected.inputs, np.float32)[None]]
        arrays += [np.ascontiguousarray(projected.extra[n])[None] for n in self.names]
        outputs = self._request.infer(arrays, share_inputs=True, share_outputs=False)
        return outputs[0][0]


def _shapes(projected: Projected) -> tuple[Any, ...]:
    return (projected.inputs.shape,) + tuple(
        (k, v.shape, v.dtype.str) for k, v in sorted(projected.extra.items()))


class PeerEngine:
    """The engine of ``backend`` for a peer, built on the first frame (and again if the
    projection's shapes change). ``name`` is the backend asked for until then, the engine's
    after; ``fallback`` says why a named backend became eager."""

    def __init__(self, model: PeerNet, backend: str = 'eager', strict: bool = False) -> None:
        if backend not in PEER_BACKENDS:
            raise PeerError(f'backend: a peer runs on {", ".join(PEER_BACKENDS)}, got '
                            f'{backend!r}')
        self.model = model
        self.backend = backend
        self.strict = strict
        self.fallback = ''
        self._engine: Any = PeerEagerEngine(model) if backend == 'eager' else None
        self._shapes: tuple[Any, ...] | None = None

    @property
    def name(self) -> str:
        return self._engine.name if self._engine is not None else self.backend

    def _build(self, projected: Projected) -> Any:
        try:
            return PeerOpenVinoEngine(self.model, projected)
        except EngineUnavailable as exc:
            if self.strict:
                raise
            self.fallback = str(exc)
            log = LOG.info if self.backend == 'auto' else LOG.warning
            log('%s: backend %s unavailable (%s); using eager', self.model.KIND, self.backend,
                exc)
            return PeerEagerEngine(self.model)

    def __call__(self, projected: Projected) -> np.ndarray:
        """One projected frame -> logits (C, P) float32."""
        if self.backend != 'eager' and (self._engine is None
                                        or _shapes(projected) != self._shapes):
            self._engine = self._build(projected)
            self._shapes = _shapes(projected)
        return self._engine(projected)


class PeerPipeline(VolMapPipeline):
    """Fusion -> the peer's projection -> network -> back-projection for one rig."""

    def __init__(self, config: VolMapConfig, model: PeerNet, backend: str = 'eager',
                 strict: bool = False) -> None:
        if not isinstance(model, PeerNet):
            raise PeerError(f'PeerPipeline needs a PeerNet, got {type(model).__name__}')
        self.model = model.eval()
        super().__init__(config, PeerEngine(self.model, backend, strict))

    def segment(self, clouds: Mapping[str, Points | None]) -> SegmentationResult:
        """Vehicle-frame points per sensor name (None or absent: missing) -> labels."""
        timings: dict[str, float] = {}
        points, missing = self.fuse(clouds, timings)

        start = time.perf_counter()
        projected = self.model.project(points)
        timings['projection'] = _ms(start)

        start = time.perf_counter()
        logits = self.engine(projected)
        timings['inference'] = _ms(start)

        start = time.perf_counter()
        labels, confidence = self.model.backproject(projected, logits)
        timings['backproject'] = _ms(start)

        start = time.perf_counter()
        cell_index = self.encoder.cell_index(points.xyz)
        timings['roi'] = _ms(start)
        if self.config.model.ground_filter > 0:
            start = time.perf_counter()
            uncovered = labels == UNLABELLED
            self._filter_ground(points, cell_index, labels)
            labels[uncovered] = UNLABELLED  # what the peer does not see stays unlabelled
            timings['ground_filter'] = _ms(start)
        return SegmentationResult(points, labels, confidence, cell_index,
                                  np.zeros(0, np.uint8), timings, missing)


def make_pipeline(config: VolMapConfig, model: nn.Module, backend: str | None = None,
                  strict: bool = False, precision: str = 'fp32', weights: str | None = None
                  ) -> VolMapPipeline:
    """The pipeline of any network, the one place that tells the kinds apart: PeerPipeline for
    a peer, VolMapPipeline for VolMapNet.

    ``backend`` None is the configuration's: ``model.backend`` (for a peer :func:`peer_backend`
    of it), VolMapNet at ``model.precision`` checked on its weights' assets
    (:meth:`VolMapPipeline.from_model`, what segment-bag and the node run). A named backend
    runs VolMapNet at ``precision`` (fp32; another ``model.precision`` value is decided on the
    check frames beside ``weights``, default the configuration's, as the node decides), a peer
    at fp32; with ``strict`` an unavailable one raises EngineUnavailable instead of falling
    back (the comparison's engines).
    """
    if isinstance(model, PeerNet):
        return PeerPipeline(config, model, backend or peer_backend(config.model.backend), strict)
    if backend is None:
        return VolMapPipeline.from_model(config, model)
    from volmap_ros.inference import make_engine, precision_assets
    # fp32: no check frames, so that `auto` (make_engine's default) has none and pins fp32
    at = ({} if precision == 'fp32' else
          {'precision': precision, 'assets': precision_assets(config, weights)})
    return VolMapPipeline(config, make_engine(model, backend, config.grid.shape, strict=strict,
                                              **at))


def peer_backend(backend: str) -> str:
    """``model.backend`` for a peer: auto, eager and openvino as they are; the others (ONNX
    Runtime, bf16: VolMapNet's engines) -> auto."""
    return backend if backend in PEER_BACKENDS else 'auto'


def pipeline_from_config(config: VolMapConfig, weights: str | None = None) -> VolMapPipeline:
    """:meth:`VolMapPipeline.from_config` for a checkpoint of any kind: the weights named by
    ``weights`` / ``model.weights`` (empty: the shipped VolMapNet) are read once, and a peer's
    checkpoint gives a :class:`PeerPipeline` on ``model.backend`` (what segment-bag and the
    node run)."""
    from volmap_ros.inference import set_threads
    from volmap_ros.model import load_checkpoint, resolve_weights
    from volmap_ros.peers.registry import check_network_fits, network_from_checkpoint

    path = resolve_weights(config, weights)
    checkpoint = load_checkpoint(path)
    model = network_from_checkpoint(checkpoint, str(path))
    check_network_fits(model, checkpoint, config, str(path))
    set_threads(config.model.threads)
    return make_pipeline(config, model)
