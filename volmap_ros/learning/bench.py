"""What ``volmap bench`` runs: the segmentation cycle stage by stage, against the paper and the
CPU's peak.

For each preset it builds real rclpy ``sensor_msgs/msg/PointCloud2`` messages (one per sensor, in
the sensor frame; :mod:`volmap_ros.sim.scans`), runs them through
:class:`~volmap_ros.pipeline.VolMapPipeline` exactly as the node does and encodes the labelled
output message with :mod:`volmap_ros.pointcloud` (:class:`NodeCycle`), ``cycles`` times after
``warmup`` cycles. It reports median and p95 per stage (decode, fusion, volume, inference,
backproject, ground_filter, encode) and of the whole cycle, the model's GFLOP per frame, the
GFLOP/s the inference stage achieves and its share of the fp32 matrix-multiply peak measured in
the same run.

Clouds are ``synthetic`` by default (every ray returns: the sensor's full point rate, the worst
case for a latency budget); ``sim`` uses simulated drives (fewer points: no return from the sky);
``real`` the real KITTI scans beside the repository (x, y, z, intensity only, as KITTI bags carry
them, so the decode stage derives each point's ring from its elevation; a rig of several sensors
gets synthetic ones). Without a checkpoint the network is a random-init VolMapNet of ``widths``;
speed does not depend on the weights' values.

The options of :class:`BenchOptions` add: the inference alone with every installed backend
(``compare_backends``), the full cycle at each precision the CPU has (``compare_precisions``),
with 1 and 2 threads in alternating blocks, idle and with a busy core (``compare_threads``), the
cycles again beside a spinning process (``busy_core``), fp32 against ``low_precision`` on
held-out frames (``iou_check``) and ``ratio_to_best_peer`` (``peers``). The results also hold
the precision decision, the bf16 and int8 matmul peaks and the shares of them, and the point
stages' memory floor (:func:`volmap_ros.benchmark.point_stage_bytes`). Timings are only as good
as the machine is quiet: the load average is recorded with them.

``model`` a peer kind runs :func:`run_peer_bench` instead: the peer's own cycle stage by stage.
"""

from __future__ import annotations

import contextlib
import dataclasses
from dataclasses import dataclass, field
import hashlib
import json
import logging
import os
from pathlib import Path
import time
from typing import Any, Mapping, Sequence

import numpy as np

from volmap_ros.benchmark import (BenchError, BusyCore, copy_bandwidth, cpu_name, latency_summary,
                                  measure_peaks, memory_floor_ms, point_stage_bytes,
                                  software_versions, time_interleaved)
from volmap_ros.config import VolMapConfig
from volmap_ros.data.sources import default_real_data
from volmap_ros.model import VolMapNetConfig
from volmap_ros.pipeline import SegmentationResult
from volmap_ros.sim.scans import (real_scan_paths, REAL_SCANS, scan_messages, simulated_clouds,
                                  synthetic_clouds)

_LOG = logging.getLogger(__name__)

PAPER_MS = {'cocoon': 19.8, 'kitti': 25.7}
"""The paper's inference times (its model alone, on its CPU)."""

STAGES = ('decode', 'fusion', 'volume', 'inference', 'backproject', 'ground_filter',
          'point_head', 'encode')
"""Timed per cycle; ``ground_filter`` is 0 where ``model.ground_filter`` is off (cocoon);
with a point head ``point_head`` replaces ``backproject`` and ``ground_filter`` (0 ms)."""

POINT_STAGES = ('decode', 'fusion', 'volume', 'backproject', 'ground_filter', 'point_head',
                'encode')
"""The stages outside the network (their memory floor)."""

POINT_HEAD = ('auto', 'on', 'off', 'both')
"""``--point-head``: as the weights have it, with one (a fresh seeded head where the weights
have none: its cost does not depend on its values), without, or both side by side."""

SOURCES = ('synthetic', 'sim', 'real')
"""Where the bench's clouds come from (:func:`make_frames`)."""

DRAM_BUFFER_BYTES = 64 << 20
"""The copy whose rate is reported as ``memcpy_gb_per_s`` (DRAM, not the cache)."""

PAUSE_S = 0.05
"""Before each block of interleaved timings: the other engines' threads stop spinning."""


@dataclass(frozen=True)
class BenchOptions:
    """What ``volmap bench`` measures; the CLI flags are these names with dashes.

    Attributes:
        presets: preset names or rig YAML paths.
        cycles: measured cycles per preset (>= 1).
        warmup: unmeasured cycles first (>= 0).
        threads: inference threads (0: all cores).
        backend: inference engine (auto: the fastest one available).
        precision: model.precision of the OpenVINO engine (auto: the fastest within the
            tolerance of fp32 on the check frames).
        weights: preset -> checkpoint (default: the shipped weights, else random init).
        widths: level widths of the random-init network.
        source: synthetic, sim or real clouds (:data:`SOURCES`).
        real_data: the folder of the real scans (default: the one beside the repository).
        frames: distinct frames, used in turn (>= 1).
        seed: of the synthetic clouds, the simulator and the random-init network.
        peak_size: N of the N x N x N matmul that measures the peak.
        compare_backends: also time the inference alone with every installed backend.
        compare_precisions: also run the full cycle at every precision the CPU has.
        compare_threads: also run the cycle with 1 and 2 threads in alternating blocks, idle
            and with another process spinning.
        busy_core: also run the cycles with a spinning process on another core.
        iou_check: a data spec of held-out frames to score fp32 and ``low_precision`` on
            (empty: none; needs a checkpoint).
        low_precision: the reduced precision of ``iou_check`` (openvino-bf16, openvino-int8).
        peers: ``--peers`` JSON files of the peers' median cycles (:func:`load_peers`).
        model: volmap, or a peer kind (:func:`run_peer_bench`).
        point_head: :data:`POINT_HEAD`; ``both`` times the cycle with and without the head
            interleaved (``point_head`` in the results), the main figures with it.
    """

    presets: tuple[str, ...] = ('cocoon', 'kitti')
    cycles: int = 200
    warmup: int = 20
    threads: int = 0
    backend: str = 'auto'
    precision: str = 'auto'
    weights: Mapping[str, str] = field(default_factory=dict)
    widths: tuple[int, ...] = VolMapNetConfig.widths
    source: str = 'synthetic'
    real_data: str | None = None
    frames: int = 10
    seed: int = 0
    peak_size: int = 2048
    compare_backends: bool = False
    compare_precisions: bool = False
    compare_threads: bool = False
    busy_core: bool = False
    iou_check: str = ''
    low_precision: str = 'openvino-bf16'
    peers: tuple[str, ...] = ()
    model: str = 'volmap'
    point_head: str = 'auto'

    def __post_init__(self) -> None:
        if not self.presets:
            raise BenchError('--presets: name at least one preset')
        if self.cycles < 1 or self.warmup < 0 or self.frames < 1:
            raise BenchError(f'need --cycles >= 1, --warmup >= 0, --frames >= 1; got '
                             f'{self.cycles}, {self.warmup}, {self.frames}')
        if self.source not in SOURCES:
            raise BenchError(f'--source {self.source!r}: choose from {", ".join(SOURCES)}')
        if self.point_head not in POINT_HEAD:
            raise BenchError(f'--point-head {self.point_head!r}: choose from '
                             f'{", ".join(POINT_HEAD)}')


@dataclass
class Machine:
    """What the bench measures of the CPU before the presets.

    Attributes:
        threads: the inference threads set.
        load_before: the load average (1, 5, 15 min) at the start.
        precisions: the precisions the CPU has (fp32, bf16, int8).
        peaks: {precision: {'best', 'median'} G(FL)OP/s} of the matmul.
        floor_bandwidth: bytes/s of :func:`~volmap_ros.benchmark.copy_bandwidth` (the floor's).
        memcpy: bytes/s of a DRAM-sized copy (DRAM_BUFFER_BYTES).
    """

    threads: int
    load_before: tuple[float, ...]
    precisions: tuple[str, ...]
    peaks: dict[str, dict[str, float]]
    floor_bandwidth: float
    memcpy: float


# --------------------------------------------------------------------------- inputs

def source_for(config: VolMapConfig, source: str) -> str:
    """The clouds a rig gets: real scans exist for the KITTI HDL-64 only, so a rig of several
    sensors gets synthetic ones."""
    return 'synthetic' if source == 'real' and len(config.sensors) > 1 else source


def real_scans(folder: str | os.PathLike, count: int) -> list[np.ndarray]:
    """Up to ``count`` real HDL-64 scans (x, y, z, intensity; no ring) from ``folder``."""
    from volmap_ros.data.kitti import read_velodyne

    paths = real_scan_paths(folder)
    if not paths:
        raise BenchError(f'--source real: no KITTI scans ({", ".join(REAL_SCANS)}) under '
                         f'{folder}; pass --real-data')
    return [read_velodyne(path) for path in paths[:count]]


def make_frames(config: VolMapConfig, source: str, count: int, seed: int,
                real_data: str | os.PathLike | None = None) -> list[dict[str, Any]]:
    """``count`` frames of ``source`` (:data:`SOURCES`), each {sensor name: rclpy PointCloud2
    in the sensor frame}."""
    if source == 'real':
        if len(config.sensors) != 1:
            raise BenchError(f'--source real: real scans are of one HDL-64, the rig has '
                             f'{len(config.sensors)} sensors')
        scans = real_scans(real_data or default_real_data(), count)
        clouds = [{config.sensors[0].name: scan} for scan in scans]
    elif source == 'sim':
        clouds = simulated_clouds(config, count, seed)
    else:
        clouds = synthetic_clouds(config, count, seed)
    return scan_messages(config, clouds)


def load_network(config: VolMapConfig, preset: str, weights: str | None,
                 widths: tuple[int, ...], seed: int, kind: str = 'volmap'
                 ) -> tuple[Any, dict[str, Any]]:
    """(network of ``kind`` in eval mode, description) from ``weights``, the shipped checkpoint
    or, if neither exists, a random init (seeded; VolMapNet of ``widths``)."""
    import torch

    from volmap_ros.model import VolMapNet
    from volmap_ros.peers import load_network_weights, make_peer, resolve_network_weights

    path = resolve_network_weights(config, kind, weights)
    if weights or path.is_file():
        model, _checkpoint, path = load_network_weights(config, kind, weights)
        description = {'source': 'checkpoint', 'path': str(path),
                       'sha256': hashlib.sha256(path.read_bytes()).hexdigest()[:16]}
    else:
        torch.manual_seed(seed)
        model = (VolMapNet(VolMapNetConfig(in_channels=config.grid.channels,
                                           num_classes=len(config.class_names),
                                           widths=widths)).eval()
                 if kind == 'volmap' else make_peer(kind, config).eval())
        description = {'source': 'random-init', 'path': None, 'sha256': None}
    if kind == 'volmap':
        description['widths'] = list(model.config.widths)
    if description['source'] == 'random-init':
        description['note'] = f'no {"" if kind == "volmap" else kind + " "}checkpoint for {preset}'
    return model, description


def load_peers(path: str | Sequence[str]) -> dict[str, dict[str, float]]:
    """``--peers`` JSON file(s) -> {preset: {peer: median cycle ms}}; BenchError if malformed.

    Accepted: the JSON of ``volmap compare`` (its peers' latency rows, as ``NAME@ENGINE``; not
    VolMap's or the geometric floor's), {preset: {peer: ms}}, {preset: {peer: {"median_ms":
    ms}}} (also under a top-level "peers" key), or {"peers": [{"name":, "preset":,
    "median_ms":}]}.
    """
    if not isinstance(path, str):
        table: dict[str, dict[str, float]] = {}
        for one in path:
            for preset, peers in load_peers(one).items():
                table.setdefault(preset, {}).update(peers)
        return table
    try:
        data = json.loads(Path(path).read_text())
    except (OSError, ValueError) as exc:
        raise BenchError(f'--peers {path}: cannot read JSON ({exc})') from None
    if isinstance(data, dict) and isinstance(data.get('latency'), list) and 'preset' in data:
        return {str(data['preset']): {
            f'{row["model"]}@{row["engine"]}': float(row['median_ms'])
            for row in data['latency']
            if row.get('kind') not in ('volmap', 'geometric') and row.get('median_ms')}}
    data = data.get('peers', data) if isinstance(data, dict) else data
    table = {}
    try:
        if isinstance(data, list):
            for row in data:
                table.setdefault(str(row['preset']), {})[str(row['name'])] = float(
                    row['median_ms'])
        else:
            for preset, peers in data.items():
                if not isinstance(peers, dict):
                    continue
                for name, value in peers.items():
                    ms = value.get('median_ms') if isinstance(value, dict) else value
                    if ms is not None:
                        table.setdefault(preset, {})[name] = float(ms)
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        raise BenchError(f'--peers {path}: expected {{preset: {{peer: median ms}}}} ({exc})'
                         ) from None
    return table


# --------------------------------------------------------------------------- one cycle

class NodeCycle:
    """One cycle as the segmenter node runs it: the pipeline on the sensor messages, then the
    labelled output message encoded as the node publishes it (``encode``, timed with the
    pipeline's stages; a stage that did not run is 0 ms).

    Args:
        config: the rig.
        engine: the inference engine.
        threads: torch threads to set before a cycle where they differ (0: leave them).
    """

    def __init__(self, config: VolMapConfig, engine: Any, threads: int = 0) -> None:
        from volmap_ros.pipeline import VolMapPipeline

        self.config = config
        self.pipeline = VolMapPipeline(config, engine)
        self.threads = threads
        self.points: list[int] = []
        """Points of each cycle's output message."""

    def segment_messages(self, messages: Mapping[str, Any]) -> SegmentationResult:
        import torch
        from std_msgs.msg import Header

        from volmap_ros.inference import set_threads
        from volmap_ros.pipeline import output_points
        from volmap_ros.pointcloud import rclpy_cloud

        if self.threads and torch.get_num_threads() != self.threads:
            set_threads(self.threads)
        result = self.pipeline.segment_messages(messages)
        start = time.perf_counter()
        header = Header(stamp=next(iter(messages.values())).header.stamp,
                        frame_id=self.config.vehicle_frame)
        message = rclpy_cloud(output_points(result), header, is_dense=True)
        timings = {**result.timings_ms, 'encode': (time.perf_counter() - start) * 1000.0}
        result.timings_ms = {stage: timings.get(stage, 0.0) for stage in STAGES}
        self.points.append(message.width * message.height)
        return result


def time_node_cycles(config: VolMapConfig, engine: Any, inputs: Sequence[Mapping[str, Any]],
                     cycles: int, warmup: int, busy_core: bool = False
                     ) -> tuple[dict[str, list[float]], list[int]]:
    """:class:`NodeCycle` ``warmup`` + ``cycles`` times (beside a :class:`BusyCore` where
    ``busy_core``): (samples {stage and 'total': (cycles,) ms}, points per measured cycle)."""
    cycle = NodeCycle(config, engine)
    with BusyCore() if busy_core else contextlib.nullcontext():
        samples = time_interleaved({'volmap': cycle}, inputs, cycles, warmup)['volmap']
    return samples, cycle.points[-cycles:]


def stage_summaries(samples: Mapping[str, Sequence[float]]) -> dict[str, dict[str, float]]:
    """{stage: latency summary} of every stage of :data:`STAGES`."""
    return {stage: latency_summary(samples[stage]) for stage in STAGES}


def point_stages(config: VolMapConfig, messages: Mapping[str, Any],
                 samples: Mapping[str, Sequence[float]], bandwidth: float,
                 point_head: int = 0) -> dict[str, Any]:
    """The stages outside the network: their summed median and their memory floor (bytes per
    stage, :func:`~volmap_ros.benchmark.point_stage_bytes`, over ``bandwidth`` bytes/s).
    ``point_head``: the head's hidden width (0: none); it replaces the back-projection and
    the ground filter, reading each point's xyz, intensity, ring, layers, index and cell
    (36 B), writing label and confidence (5 B), and the cell term (hidden x 4 B per cell)."""
    points = sum(m.width * m.height for m in messages.values())
    has_ring = all(any(f.name == 'ring' for f in m.fields) for m in messages.values())
    volumes = point_stage_bytes(points, len(messages), config.grid.shape, has_ring,
                                config.model.ground_filter > 0)
    volumes['point_head'] = 0
    if point_head:
        cells = config.grid.rows * config.grid.cols
        volumes['point_head'] = points * (36 + 5) + cells * point_head * 4
        volumes['backproject'] = volumes['ground_filter'] = 0
    volumes['decode'] += volumes.pop('to_vehicle')  # the pipeline's decode stage transforms too
    floor = memory_floor_ms(volumes, bandwidth)
    total = np.sum([samples[stage] for stage in POINT_STAGES], axis=0)
    return {'median_ms': float(np.median(total)), 'stages': list(POINT_STAGES),
            'memory_floor_ms': sum(floor.values()), 'floor_ms': floor, 'bytes': volumes,
            'floor_gb_per_s': bandwidth / 1e9}


# --------------------------------------------------------------------------- the bench

def run_bench(options: BenchOptions) -> dict[str, Any]:
    """Benchmark ``options.presets``: the JSON-ready results (see the module docstring)."""
    peer_table = load_peers(options.peers) if options.peers else {}
    machine = measure_machine(options)
    results: dict[str, Any] = {'presets': list(options.presets)}
    for preset in options.presets:
        results[preset] = bench_preset(preset, options, machine)
        results[preset].update(peer_ratio(peer_table.get(preset) or {},
                                          results[preset]['total']['median_ms']))
    after = measure_peaks(options.peak_size, machine.precisions)
    peaks = {dtype: max(before, after.get(dtype, before), key=lambda p: p['best'])
             for dtype, before in machine.peaks.items()}
    results.update(machine_document(machine, peaks, options))
    for preset in options.presets:
        add_peak_shares(results[preset], peaks)
    return results


def measure_machine(options: BenchOptions) -> Machine:
    """Sets the threads, then measures the matmul peaks and the copy rates."""
    from volmap_ros.inference import set_threads
    from volmap_ros.precision import cpu_precisions

    threads = set_threads(options.threads)
    load_before = os.getloadavg()
    if load_before[0] > 0.5 * (os.cpu_count() or 1):
        _LOG.warning(f'warning: load average {load_before[0]:.1f} on {os.cpu_count()} cores; '
                     f'other work on this machine inflates the timings')
    precisions = tuple(cpu_precisions())
    peaks = measure_peaks(options.peak_size, precisions)
    return Machine(threads, load_before, precisions, peaks, copy_bandwidth(),
                   copy_bandwidth(DRAM_BUFFER_BYTES, 10))


def bench_preset(preset: str, options: BenchOptions, machine: Machine) -> dict[str, Any]:
    """One preset: the network, its engine, the frames, the timed cycles and the optional
    measures of ``options``."""
    from volmap_ros.config import load_preset
    from volmap_ros.inference import make_engine, precision_assets

    config = load_preset(preset)
    weights = options.weights.get(preset)
    loaded, description = load_network(config, preset, weights, options.widths, options.seed)
    variants = point_head_variants(loaded, options.point_head, options.seed)
    model = variants['on' if 'on' in variants else 'off']
    description['point_head'] = (
        'none' if model.point_head is None
        else 'trained' if loaded.point_head is not None else 'random-init (timing only)')
    assets = precision_assets(config, weights)
    shape = config.grid.shape
    build_start = time.perf_counter()
    engine = make_engine(model, options.backend, shape, strict=options.backend != 'auto',
                         precision=options.precision, assets=assets)
    build_s = time.perf_counter() - build_start
    decision = getattr(engine, 'decision', None)
    source = source_for(config, options.source)
    inputs = make_frames(config, source, options.frames, options.seed, options.real_data)
    _LOG.info(f'{preset}: {engine.name} built in {build_s:.2f} s; {options.cycles} cycles...')
    if decision is not None:
        _LOG.info(f'{preset}: {decision.line()}')
    samples, points = time_node_cycles(config, engine, inputs, options.cycles, options.warmup)
    stages = stage_summaries(samples)
    gflop = model.gflop(shape[1], shape[2])
    entry = {
        'stages': stages,
        'total': latency_summary(samples['total']),
        'point_stages': point_stages(config, inputs[0], samples, machine.floor_bandwidth,
                                     getattr(model.config, 'point_hidden', 0)),
        'gflop': gflop,
        'gflops': gflop / stages['inference']['median_ms'] * 1e3,
        'backend': engine.name,
        'precision': getattr(engine, 'precision', 'fp32'),
        'precision_decision': decision.to_dict() if decision is not None else None,
        'engine_build_s': build_s,
        'model': description,
        'grid': list(shape),
        'sensors': len(config.sensors),
        'points': float(np.median(points)),
        'source': source,
        'frames': len(inputs),
        'cycles': options.cycles,
        'warmup': options.warmup,
        'paper_ms': PAPER_MS.get(preset),
    }
    entry.update(optional_measures(preset, config, model, engine, assets, inputs, options,
                                   entry, machine))
    if len(variants) > 1:
        _LOG.info(f'{preset}: {options.cycles} cycles with and without the point head...')
        entry['point_head'] = point_head_comparison(config, variants, options, assets, inputs)
    return entry


def point_head_variants(model: Any, mode: str, seed: int) -> dict[str, Any]:
    """The networks ``--point-head`` times: {'on': with a head, 'off': without} (one of them,
    or both for ``both``); ``auto`` is the network as loaded."""
    from volmap_ros.model import VolMapNet, with_point_head, without_point_head

    if not isinstance(model, VolMapNet):
        return {'off': model}
    if mode == 'auto':
        return {'on' if model.point_head is not None else 'off': model}
    variants = {}
    if mode in ('on', 'both'):
        variants['on'] = with_point_head(model, seed=seed).eval()
    if mode in ('off', 'both'):
        variants['off'] = without_point_head(model).eval() if model.point_head else model
    return variants


def point_head_comparison(config: VolMapConfig, variants: Mapping[str, Any],
                          options: BenchOptions, assets: Any,
                          inputs: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """The node cycle with the point head and without, interleaved on the same frames (the
    engines fp32-checked as the main run's): {'on', 'off': {total, stages}, 'added_ms'}."""
    from volmap_ros.inference import make_engine

    cycles = {name: NodeCycle(config, make_engine(model, options.backend, config.grid.shape,
                                                  precision=options.precision, assets=assets))
              for name, model in variants.items()}
    samples = time_interleaved(cycles, inputs, options.cycles, options.warmup,
                               pause_s=PAUSE_S)
    out: dict[str, Any] = {name: {'total': latency_summary(s['total']),
                                  'stages': stage_summaries(s),
                                  'backend': cycles[name].pipeline.engine.name}
                           for name, s in samples.items()}
    out['added_ms'] = out['on']['total']['median_ms'] - out['off']['total']['median_ms']
    return out


def optional_measures(preset: str, config: VolMapConfig, model: Any, engine: Any, assets: Any,
                      inputs: Sequence[Mapping[str, Any]], options: BenchOptions,
                      entry: Mapping[str, Any], machine: Machine) -> dict[str, Any]:
    """What the ``busy_core``, ``compare_threads``, ``compare_precisions``,
    ``compare_backends`` and ``iou_check`` options add to a preset's entry."""
    from volmap_ros.inference import set_threads

    cycles, warmup = options.cycles, options.warmup
    out: dict[str, Any] = {}
    if options.busy_core:
        _LOG.info(f'{preset}: {cycles} cycles with another process spinning...')
        busy, _points = time_node_cycles(config, engine, inputs, cycles, warmup, busy_core=True)
        total = latency_summary(busy['total'])
        out['busy_core'] = {'total': total, 'stages': stage_summaries(busy),
                            'ratio_to_idle': total['median_ms'] / entry['total']['median_ms']}
    if options.compare_threads:
        _LOG.info(f'{preset}: 1 and 2 threads, idle and with another process spinning...')
        out['threads'] = per_thread_count(config, model, options.backend, options.precision,
                                          assets, inputs, cycles)
        set_threads(options.threads)
    if options.compare_precisions:
        out['precisions'] = per_precision(config, model, assets, inputs, cycles, warmup,
                                          machine.precisions)
    if options.compare_backends:
        _LOG.info(f'{preset}: timing every installed backend...')
        timings = compare_backends(model, config.grid.shape, cycles, warmup, assets=assets)
        out['backends'] = {name: {**t, 'gflops': entry['gflop'] / t['median_ms'] * 1e3}
                           for name, t in timings.items()}
    if options.iou_check and entry['model']['source'] != 'checkpoint':
        _LOG.info(f'{preset}: --iou-check skipped, a random-init network has no IoU to keep')
    elif options.iou_check:
        _LOG.info(f'{preset}: scoring fp32 and {options.low_precision} on '
                  f'{options.iou_check}...')
        out['precision_check'] = precision_check(model, config, options.iou_check,
                                                 options.low_precision,
                                                 options.weights.get(preset))
    return out


def peer_ratio(known: Mapping[str, float], median_ms: float) -> dict[str, Any]:
    """{'peers', 'best_peer', 'ratio_to_best_peer'}: our median cycle over the best peer's."""
    best = min(known.items(), key=lambda item: item[1]) if known else None
    return {'peers': dict(known) or None, 'best_peer': best[0] if best else None,
            'ratio_to_best_peer': median_ms / best[1] if best and best[1] > 0 else None}


def machine_document(machine: Machine, peaks: Mapping[str, Mapping[str, float]],
                     options: BenchOptions) -> dict[str, Any]:
    """The results' machine part: peaks, copy rate, CPU, threads, load, versions."""
    from volmap_ros.precision import cpu_flags

    peak = peaks['fp32']
    return {
        'peak_gflops': peak['best'],
        'peak_gflops_median': peak['median'],
        'peaks': {dtype: p['best'] for dtype, p in peaks.items()},
        'peak_size': options.peak_size,
        'memcpy_gb_per_s': machine.memcpy / 1e9,
        'cpu_precisions': list(machine.precisions),
        'cpu_flags': list(cpu_flags()),
        'threads': machine.threads,
        'busy_core': options.busy_core,
        'cpu': cpu_name(),
        'cores': os.cpu_count(),
        'load_average': {'before': list(machine.load_before), 'after': list(os.getloadavg())},
        'versions': software_versions(),
    }


def add_peak_shares(entry: dict[str, Any], peaks: Mapping[str, Mapping[str, float]]) -> None:
    """A preset's inference GFLOP/s as shares of the best peaks of the run, in place."""
    entry['peak_share'] = entry['gflops'] / peaks['fp32']['best']
    entry['peak_shares'] = {dtype: entry['gflops'] / p['best'] for dtype, p in peaks.items()}
    for precision in (entry.get('precisions') or {}).values():
        precision['peak_shares'] = {dtype: precision['gflops'] / p['best']
                                    for dtype, p in peaks.items()}


# --------------------------------------------------------------------------- optional measures

def per_thread_count(config: VolMapConfig, model: Any, backend: str, precision: str,
                     assets: Any, inputs: Sequence[Mapping[str, Any]], cycles: int,
                     rounds: int = 5) -> dict[str, dict[str, Any]]:
    """The full cycle with 1 and 2 threads (the engine built for each, at the precision its
    decision picks), in alternating blocks, idle and then with another process spinning:
    {threads: {idle, busy (median_ms, p95_ms, cycles), backend, precision}}."""
    from volmap_ros.inference import make_engine, set_threads

    cycles_by_count = {}
    for count in (1, 2):
        set_threads(count)
        engine = make_engine(model, backend, config.grid.shape, precision=precision,
                             assets=assets)
        cycles_by_count[count] = NodeCycle(config, engine, threads=count)
    block = max(1, cycles // rounds)
    samples = {}
    for busy in (False, True):
        with BusyCore() if busy else contextlib.nullcontext():
            samples[busy] = time_interleaved(cycles_by_count, inputs, rounds * block,
                                             pause_s=PAUSE_S, block=block, settle=2)
    return {str(count): {'idle': latency_summary(samples[False][count]['total']),
                         'busy': latency_summary(samples[True][count]['total']),
                         'backend': cycle.pipeline.engine.name,
                         'precision': getattr(cycle.pipeline.engine, 'precision', 'fp32')}
            for count, cycle in cycles_by_count.items()}


def per_precision(config: VolMapConfig, model: Any, assets: Any,
                  inputs: Sequence[Mapping[str, Any]], cycles: int, warmup: int,
                  supported: Sequence[str]) -> dict[str, dict[str, Any]]:
    """The full cycle with the OpenVINO engine at each precision this CPU has (int8 where the
    weights have an IR), named explicitly and not checked (whether each passes the check is
    the decision's): {precision: {total, stages, gflops}}."""
    from volmap_ros.inference import EngineUnavailable, make_engine

    shape = config.grid.shape
    gflop = model.gflop(shape[1], shape[2])
    unchecked = dataclasses.replace(assets, check=None)
    out = {}
    for name in supported:
        try:
            engine = make_engine(model, 'openvino', shape, strict=True, precision=name,
                                 assets=unchecked)
        except EngineUnavailable as exc:
            _LOG.info(f'{name}: not available ({exc})')
            continue
        _LOG.info(f'  full cycle at {name}...')
        samples, _points = time_node_cycles(config, engine, inputs, cycles, warmup)
        stages = stage_summaries(samples)
        out[name] = {'total': latency_summary(samples['total']), 'stages': stages,
                     'gflops': gflop / stages['inference']['median_ms'] * 1e3}
    return out


def compare_backends(model: Any, shape: tuple[int, ...], cycles: int, warmup: int,
                     rounds: int = 10, assets: Any = None) -> dict[str, dict[str, float]]:
    """The inference stage alone with each installed backend (and eager without BatchNorm
    folding), OpenVINO at each precision (``openvino-int8`` where ``assets`` has an int8 IR
    for these weights): {backend: {median_ms, p95_ms, cycles}}. One that cannot run is left
    out.

    The backends take turns in ``rounds`` blocks, so that a change in the machine's load hits
    them alike, with a pause and an untimed call before each block: the thread pools of the
    others (OpenMP, TBB, ONNX Runtime's) must stop spinning first, or they take the cores from
    the one measured.
    """
    import copy

    from volmap_ros.inference import (available_backends, check_volume, EagerEngine,
                                      EngineUnavailable, make_engine)

    engines = {'eager-unfolded': EagerEngine(copy.deepcopy(model))}
    names = list(available_backends()[1:])
    if 'openvino' in names:
        names.append('openvino-int8')
    unchecked = dataclasses.replace(assets, check=None) if assets else None
    for name in names:
        backend, _, precision = name.partition('-')
        if backend != 'openvino' or not precision:
            backend, precision = name, 'fp32'
        try:
            # Unchecked here (no check frames): the precisions' agreement is the decision's.
            engines[name] = make_engine(model, backend, shape, strict=True,
                                        precision=precision, assets=unchecked)
        except EngineUnavailable as exc:
            _LOG.warning(f'{name}: not available ({exc})')
    block = max(1, cycles // rounds)
    samples = time_interleaved(engines, [check_volume(shape, seed=1)], rounds * block, warmup,
                               call='__call__', pause_s=PAUSE_S, block=block, settle=1)
    return {name: latency_summary(values['total']) for name, values in samples.items()}


def precision_check(model: Any, config: VolMapConfig, spec: str, backend: str,
                    weights: str | None = None) -> dict[str, Any]:
    """Point IoU of fp32 (eager) and the reduced precision ``backend`` (``openvino-bf16`` or
    ``openvino-int8``, unchecked: this is the check) on the frames of ``spec``, and the gap."""
    from volmap_ros.data.sources import open_source, SourceOptions
    from volmap_ros.inference import make_engine, precision_assets, PrecisionAssets
    from volmap_ros.learning.evaluation import evaluate_frames
    from volmap_ros.pipeline import VolMapPipeline

    frames = list(open_source(spec, config, SourceOptions(workers=os.cpu_count() or 1)))
    low = backend.rpartition('-')[2]
    assets = PrecisionAssets(check=None, int8=precision_assets(config, weights).int8)
    engines = {'eager': make_engine(model, 'eager', config.grid.shape),
               backend: make_engine(model, 'openvino', config.grid.shape, strict=True,
                                    precision=low, assets=assets)}
    pipelines = {name: VolMapPipeline(config, engine) for name, engine in engines.items()}
    scores = {name: evaluation.to_dict(config.class_names)
              for name, evaluation in evaluate_frames(pipelines, frames, config).items()}
    fp32, reduced = scores['eager'], scores[backend]
    gaps = [100 * (reduced['iou'][c] - fp32['iou'][c]) for c in config.class_names
            if fp32['iou'].get(c) is not None and reduced['iou'].get(c) is not None]
    both = fp32['miou_objects'] is not None and reduced['miou_objects'] is not None
    return {'data': spec, 'frames': len(frames), 'backend': backend, 'fp32': fp32,
            'low_precision': reduced,
            'miou_objects_gap_points': (100 * (reduced['miou_objects'] - fp32['miou_objects'])
                                        if both else None),
            'max_class_iou_gap_points': max((abs(g) for g in gaps), default=0.0)}


# --------------------------------------------------------------------------- a peer

def run_peer_bench(options: BenchOptions) -> dict[str, Any]:
    """``volmap bench --model KIND``: the peer ``options.model``'s cycle per preset, stage by
    stage (JSON-ready)."""
    from volmap_ros.config import load_preset
    from volmap_ros.inference import set_threads
    from volmap_ros.peers.pipeline import PEER_BACKENDS, PeerPipeline

    kind = options.model
    if options.backend not in PEER_BACKENDS:
        raise BenchError(f'--backend {options.backend}: a peer runs on '
                         f'{", ".join(PEER_BACKENDS)}')
    count = set_threads(options.threads)
    results: dict[str, Any] = {'model': kind, 'presets': list(options.presets),
                               'threads': count}
    for preset in options.presets:
        config = load_preset(preset)
        model, description = load_network(config, preset, options.weights.get(preset),
                                          options.widths, options.seed, kind)
        pipeline = PeerPipeline(config, model, options.backend)
        source = source_for(config, options.source)
        inputs = make_frames(config, source, options.frames, options.seed, options.real_data)
        pipeline.segment_messages(inputs[0])  # builds the engine on the projection's shapes
        _LOG.info(f'{preset}: {kind} on {pipeline.engine.name}; {options.cycles} cycles...')
        samples = time_interleaved({kind: pipeline}, inputs, options.cycles,
                                   options.warmup)[kind]
        results[preset] = {
            'stages': {stage: latency_summary(v) for stage, v in samples.items()
                       if stage != 'total'},
            'total': latency_summary(samples['total']), 'backend': pipeline.engine.name,
            'fallback': pipeline.engine.fallback, 'model': description,
            'config': dataclasses.asdict(model.config), 'source': source,
            'frames': len(inputs), 'cycles': options.cycles, 'warmup': options.warmup}
    return results
