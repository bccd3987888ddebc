"""Time many VolMapNet variants' full node cycles in one run, interleaved, on each preset and
engine: the latency half of issue #25's accuracy-against-latency sweep.

Each variant is a set of :class:`~volmap_ros.model.VolMapNetConfig` fields over today's network
(a YAML or JSON file, ``--variants``; default :data:`DEFAULT_VARIANTS`), or a checkpoint
(``weights: PATH`` or ``weights: {preset: PATH}``). Without a checkpoint the network is a
seeded random init whose BatchNorm statistics are set on the bench's own volumes: latency does
not depend on the weights' values, and the int8 engine needs activations of a realistic range
to be calibrated on. The point head follows ``--point-head`` (``auto``: as the preset's shipped
weights have one).

Every (variant, engine) pair is a :class:`~volmap_ros.learning.bench.NodeCycle` (the segmenter
node's cycle: decode to the encoded output message) on the same frames, and all the pairs of a
preset take turns in ONE :func:`~volmap_ros.benchmark.time_interleaved` loop, so that the
machine's load hits them alike: compare the ratios, not the absolute figures, on a busy VM.
Engines: ``eager``, ``onnxruntime``, ``openvino`` (fp32), ``openvino-bf16`` (where the CPU has
it) and ``openvino-int8`` (the variant quantised here by NNCF post-training quantisation on the
bench's volumes, no accuracy control: the latency of an int8 graph, not a shippable one), each
built through :func:`volmap_ros.inference.make_engine` as the node builds it.

    PYTHONPATH=. .venv/bin/python tools/sweep_latency.py --cycles 40 --json runs/sweep.json
    ONEDNN_MAX_CPU_ISA=AVX2 NUMBA_CPU_NAME=haswell PYTHONPATH=. .venv/bin/python \\
        tools/sweep_latency.py --engines openvino,openvino-int8 --json runs/sweep_avx2.json

Prints, per preset, each variant's GFLOP per frame, parameters and the median / p95 ms of the
cycle and of its inference stage per engine, and writes it all as JSON (``--json``), which
``tools/pareto_plot.py`` reads.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import logging
import os
from pathlib import Path
import sys
import tempfile
import time
from typing import Any, Mapping, Sequence

import numpy as np
import torch

from volmap_ros.benchmark import (BenchError, cpu_name, latency_summary, software_versions,
                                  time_interleaved)
from volmap_ros.config import load_preset, VolMapConfig
from volmap_ros.inference import (EngineUnavailable, export_onnx, INT8_RT_KEY, make_engine,
                                  model_digest, OpenVinoEngine, PrecisionAssets,
                                  set_threads)
from volmap_ros.learning.bench import make_frames, NodeCycle, PAUSE_S, stage_summaries
from volmap_ros.model import (load_weights, NetworkConfigError, shipped_weights_path,
                              VARIANT_FIELDS, variant_fields, VolMapNet, VolMapNetConfig,
                              with_point_head)
from volmap_ros.precision import cpu_flags

LOG = logging.getLogger('sweep_latency')

DEFAULT_VARIANTS: dict[str, dict[str, Any]] = {
    'today': {},
    'w10': {'widths': [10, 20, 40, 80]},
    'w8': {'widths': [8, 16, 32, 64]},
    'w6': {'widths': [6, 12, 24, 48]},
    'separable': {'conv': 'separable'},
    'groups2': {'groups': 2},
    'stem2': {'stem_stride': 2},
    'l0x1': {'level_convs': [1, 2, 2, 2]},
    'reduce-first': {'reduce_first': True},
    'l0x1-rf': {'level_convs': [1, 2, 2, 2], 'reduce_first': True},
    'w10-l0x1-rf': {'widths': [10, 20, 40, 80], 'level_convs': [1, 2, 2, 2],
                    'reduce_first': True},
    'w8-rf': {'widths': [8, 16, 32, 64], 'reduce_first': True},
    'w8-l0x1-rf': {'widths': [8, 16, 32, 64], 'level_convs': [1, 2, 2, 2],
                   'reduce_first': True},
    'sep-w16': {'conv': 'separable', 'widths': [16, 32, 64, 128]},
}
"""Today's network, the issue's widths, each variant field alone and some combinations."""

ENGINES = ('eager', 'onnxruntime', 'openvino', 'openvino-bf16', 'openvino-int8')
"""``--engines``: the backends (and OpenVINO precisions) a sweep can time."""

CALIBRATION_VOLUMES = 16
"""Volumes of the bench's frames that set a random init's BatchNorm and calibrate int8."""


@dataclasses.dataclass(frozen=True)
class Variant:
    """One network of the sweep: its name, its config fields over today's, its checkpoints."""

    name: str
    fields: Mapping[str, Any]
    weights: Mapping[str, str]
    """preset -> checkpoint ('*': every preset); empty: random init."""


def read_variants(path: str | os.PathLike | None) -> list[Variant]:
    """The variants of a YAML/JSON file ({name: {field: value, ..., weights: PATH or {preset:
    PATH}}}), or :data:`DEFAULT_VARIANTS`; BenchError names an unknown field or a bad value."""
    if path is None:
        table: Any = DEFAULT_VARIANTS
    else:
        import yaml

        try:
            table = yaml.safe_load(Path(path).read_text())
        except (OSError, yaml.YAMLError) as exc:
            raise BenchError(f'--variants {path}: cannot read it ({exc})') from None
    if not isinstance(table, dict) or not table:
        raise BenchError(f'--variants {path}: expected {{name: {{field: value}}}}')
    variants = []
    for name, entry in table.items():
        entry = dict(entry or {})
        weights = entry.pop('weights', {})
        weights = weights if isinstance(weights, dict) else {'*': weights}
        try:
            fields = variant_fields(entry, VARIANT_FIELDS + ('widths', 'point_hidden'))
        except NetworkConfigError as exc:
            raise BenchError(f'--variants: {name}: {exc} (or weights)') from None
        variants.append(Variant(str(name), fields, {str(k): str(v) for k, v in weights.items()}))
    return variants


class _VolumeRecorder:
    """An engine that keeps the volumes the pipeline hands it and labels nothing."""

    name = 'recorder'
    point_head = None

    def __init__(self) -> None:
        self.volumes: list[np.ndarray] = []

    def __call__(self, volume: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        self.volumes.append(volume.copy())
        return (np.zeros(volume.shape[1:], np.uint8), np.ones(volume.shape[1:], np.float32))


def calibration_volumes(config: VolMapConfig, frames: Sequence[Mapping[str, Any]]
                        ) -> list[np.ndarray]:
    """The (C, H, W) volumes the pipeline encodes from ``frames`` (sensor messages)."""
    from volmap_ros.pipeline import VolMapPipeline

    recorder = _VolumeRecorder()
    pipeline = VolMapPipeline(config, recorder)
    for messages in frames:
        pipeline.segment_messages(messages)
    return recorder.volumes


def random_network(config: VolMapConfig, fields: Mapping[str, Any], point_head: bool,
                   seed: int, volumes: Sequence[np.ndarray]) -> VolMapNet:
    """A seeded random-init VolMapNet of ``fields`` (with a seeded point head where
    ``point_head``), its BatchNorm statistics those of ``volumes``, in eval mode."""
    torch.manual_seed(seed)
    model = VolMapNet(VolMapNetConfig(in_channels=config.grid.channels,
                                      num_classes=len(config.class_names), **fields))
    if point_head:
        model = with_point_head(model, seed=seed)
    for module in model.modules():
        if isinstance(module, torch.nn.BatchNorm2d):
            module.momentum = None  # the plain mean over the volumes
    with torch.no_grad():
        model.train()(torch.from_numpy(np.stack(volumes)))
    return model.eval()


def quantized_ir(model: VolMapNet, shape: Sequence[int], volumes: Sequence[np.ndarray],
                 folder: Path, name: str) -> Path:
    """``model`` quantised to int8 by NNCF (plain post-training quantisation on ``volumes``),
    saved as an OpenVINO IR in ``folder`` with the weights' digest the engine checks."""
    import nncf
    import openvino as ov

    core = ov.Core()
    graph = core.read_model(export_onnx(model, shape, with_head=True))
    quantized = nncf.quantize(graph, nncf.Dataset([v[None] for v in volumes]),
                              subset_size=len(volumes), preset=nncf.QuantizationPreset.MIXED,
                              fast_bias_correction=True)
    quantized.set_rt_info(model_digest(model), INT8_RT_KEY)
    path = folder / f'{name}.int8.xml'
    ov.save_model(quantized, str(path), compress_to_fp16=False)
    return path


def build_engine(model: VolMapNet, engine: str, shape: Sequence[int],
                 volumes: Sequence[np.ndarray], folder: Path, name: str) -> Any:
    """The engine ``engine`` (:data:`ENGINES`) for ``model``, as :func:`make_engine` builds
    it (strict: EngineUnavailable where it cannot run here). A reduced precision that fails
    the engine's sanity check against eager is built unchecked (``unchecked`` says why): a
    random init's near-tied logits flip under bf16 or int8 where trained ones hold, and its
    latency is what is measured here."""
    if engine not in ('openvino-bf16', 'openvino-int8'):
        return make_engine(model, engine, shape, strict=True, precision='fp32')
    precision = engine.rpartition('-')[2]
    ir = quantized_ir(model, shape, volumes, folder, name) if precision == 'int8' else None
    try:
        return make_engine(model, 'openvino', shape, strict=True, precision=precision,
                           assets=PrecisionAssets(int8=ir))
    except EngineUnavailable as exc:
        if 'disagrees with eager' not in str(exc):
            raise
        built = OpenVinoEngine(model, shape, precision, int8_ir=ir)
        built.unchecked = str(exc)  # type: ignore[attr-defined]
        return built


def sweep_preset(preset: str, variants: Sequence[Variant], engines: Sequence[str],
                 options: argparse.Namespace) -> dict[str, Any]:
    """One preset: every variant on every engine, timed interleaved; the JSON-ready entry."""
    config = load_preset(preset)
    shape = config.grid.shape
    frames = make_frames(config, 'synthetic', options.frames, options.seed)
    volumes = calibration_volumes(config, make_frames(config, 'synthetic', CALIBRATION_VOLUMES,
                                                      options.seed + 1))
    shipped = shipped_weights_path(preset)
    head = {'on': True, 'off': False}.get(options.point_head)
    if head is None:
        head = shipped.is_file() and load_weights(config)[0].point_head is not None
    cycles: dict[tuple[str, str], NodeCycle] = {}
    entry: dict[str, Any] = {'grid': list(shape), 'point_head': head, 'variants': {}}
    with tempfile.TemporaryDirectory(prefix='sweep_int8_') as scratch:
        for variant in variants:
            weights = variant.weights.get(preset) or variant.weights.get('*')
            if weights:
                model, _checkpoint, path = load_weights(config, weights)
                source = f'checkpoint {path}'
            else:
                model = random_network(config, variant.fields, head, options.seed, volumes)
                source = 'random-init'
            net = model.config
            row = {'config': {k: (list(v) if isinstance(v, tuple) else v)
                              for k, v in dataclasses.asdict(net).items()},
                   'fields': {k: (list(v) if isinstance(v, tuple) else v)
                              for k, v in variant.fields.items()},
                   'source': source, 'gflop': model.gflop(shape[1], shape[2]),
                   'parameters': sum(p.numel() for p in model.parameters()),
                   'point_head': net.has_point_head, 'engines': {}, 'unavailable': {}}
            entry['variants'][variant.name] = row
            for engine in engines:
                start = time.perf_counter()
                try:
                    built = build_engine(model, engine, shape, volumes, Path(scratch),
                                         f'{preset}_{variant.name}')
                except EngineUnavailable as exc:
                    row['unavailable'][engine] = str(exc)
                    LOG.warning(f'{preset} {variant.name} {engine}: {exc}')
                    continue
                LOG.info(f'{preset} {variant.name}: {built.name} built in '
                         f'{time.perf_counter() - start:.1f} s')
                if getattr(built, 'unchecked', ''):
                    row['unchecked'] = {**row.get('unchecked', {}), engine: built.unchecked}
                cycles[variant.name, engine] = NodeCycle(config, built)
        LOG.info(f'{preset}: {len(cycles)} cycles x {options.cycles}, interleaved...')
        samples = time_interleaved(cycles, frames, options.cycles, options.warmup,
                                   pause_s=PAUSE_S, block=options.block, settle=1)
    for (name, engine), timed in samples.items():
        stages = stage_summaries(timed)
        entry['variants'][name]['engines'][engine] = {
            'total': latency_summary(timed['total']), 'inference': stages['inference'],
            'stages': stages}
    return entry


def format_table(results: Mapping[str, Any]) -> str:
    """Per preset one line per variant: GFLOP, parameters, then per engine the cycle's
    median / p95 and the inference stage's median (ms), and the cycle against today's on the
    same engine ('-' where today's did not run on it)."""
    engines = results['engines']
    lines = [f'sweep_latency: {results["threads"]} threads on {results["cpu"]}; '
             f'{results["cycles"]} cycles each, interleaved; ONEDNN_MAX_CPU_ISA='
             f'{results["env"].get("ONEDNN_MAX_CPU_ISA") or "-"}']
    for preset in results['presets']:
        entry = results[preset]
        variants = entry['variants']
        base = variants.get('today', next(iter(variants.values())))
        lines += ['', f'{preset}: grid {entry["grid"]}, point head '
                  f'{"on" if entry["point_head"] else "off"}; per engine: cycle median / p95 '
                  'ms (inference median) x today',
                  f'  {"variant":<14}{"GFLOP":>7}{"params":>8}'
                  + ''.join(f'  {e:>26}' for e in engines)]
        for name, row in variants.items():
            cells = []
            for engine in engines:
                timed = row['engines'].get(engine)
                if timed is None:
                    cells.append(f'  {"-":>26}')
                    continue
                reference = base['engines'].get(engine)
                total, inference = timed['total'], timed['inference']
                ratio = (f'{total["median_ms"] / reference["total"]["median_ms"]:4.2f}'
                         if reference else '   -')
                cells.append(f'  {total["median_ms"]:6.2f} / {total["p95_ms"]:6.2f} '
                             f'({inference["median_ms"]:5.2f}) {ratio}')
            lines.append(f'  {name:<14}{row["gflop"]:7.3f}{row["parameters"] / 1e3:7.0f}k'
                         + ''.join(cells))
    return '\n'.join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--variants', metavar='FILE',
                        help='YAML/JSON {name: {VolMapNetConfig field: value, weights: PATH}} '
                             '(default: the built-in set)')
    parser.add_argument('--presets', default='cocoon,kitti')
    parser.add_argument('--engines', default='openvino,openvino-int8,onnxruntime,eager',
                        help=f'comma-separated, of {", ".join(ENGINES)} (default %(default)s)')
    parser.add_argument('--cycles', type=int, default=40, help='timed cycles per pair')
    parser.add_argument('--warmup', type=int, default=3)
    parser.add_argument('--block', type=int, default=4, help='timed cycles per turn')
    parser.add_argument('--frames', type=int, default=4)
    parser.add_argument('--threads', type=int, default=0, help='0: all cores')
    parser.add_argument('--point-head', choices=('auto', 'on', 'off'), default='auto')
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--json', metavar='FILE')
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format='%(message)s')
    logging.getLogger('volmap_ros').setLevel(logging.WARNING)
    engines = [e.strip() for e in args.engines.split(',') if e.strip()]
    bad = sorted(set(engines) - set(ENGINES))
    if bad or args.cycles < 1:
        parser.error(f'--engines {bad} not of {", ".join(ENGINES)}, or --cycles < 1')
    variants = read_variants(args.variants)
    threads = set_threads(args.threads)
    presets = [p.strip() for p in args.presets.split(',') if p.strip()]
    results: dict[str, Any] = {
        'presets': presets, 'engines': engines, 'cycles': args.cycles, 'threads': threads,
        'cpu': cpu_name(), 'cpu_flags': list(cpu_flags()), 'load_before': os.getloadavg(),
        'env': {k: os.environ.get(k) for k in ('ONEDNN_MAX_CPU_ISA', 'NUMBA_CPU_NAME')},
        'versions': software_versions(), 'command': ' '.join(sys.argv)}
    for preset in presets:
        results[preset] = sweep_preset(preset, variants, engines, args)
    results['load_after'] = os.getloadavg()
    print(format_table(results))
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(results, indent=2) + '\n')
    return 0


if __name__ == '__main__':
    sys.exit(main())
