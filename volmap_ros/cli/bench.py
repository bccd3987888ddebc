"""``volmap bench``: the segmentation cycle stage by stage, against the paper and this CPU's peak.

For each preset it builds real rclpy ``sensor_msgs/msg/PointCloud2`` messages (one per sensor, in
the sensor frame), runs them through :class:`~volmap_ros.pipeline.VolMapPipeline` exactly as the
node does and encodes the labelled output message with :mod:`volmap_ros.pointcloud`, ``--cycles``
times after ``--warmup`` cycles. It reports median and p95 per stage (decode, fusion, volume,
inference, backproject, encode) and of the whole cycle, the model's GFLOP per frame, the GFLOP/s
the inference stage achieves and its share of the fp32 matrix-multiply peak measured in the same
run. ``--json FILE`` writes it all.

Clouds are ``synthetic`` by default: every ray of every sensor returns (minus the sensor's
dropout) from the ground or an obstacle, which is the sensor's full point rate (cocoon ~11.4k
points over five sensors, KITTI HDL-64 ~127k with ~1/4 in the front 90 degrees), the worst case
for a latency budget, with the x, y, z, intensity, ring, time fields of a live driver.
``--source sim`` uses simulated drives (fewer points: no return from the sky); ``--source real``
the real KITTI scans beside the repository (x, y, z, intensity only, as KITTI bags carry them, so
the decode stage derives each point's ring from its elevation). Without a checkpoint the network
is a random-init VolMapNet of ``--widths``; speed does not depend on the weights' values.

``--compare-backends`` also times the inference alone with every installed backend;
``--iou-check SPEC`` scores fp32 against the reduced-precision backend on held-out frames.
Timings are only as good as the machine is quiet: the load average is recorded with them.
"""

from __future__ import annotations

import argparse
import dataclasses
import hashlib
import inspect
import json
import os
from pathlib import Path
import platform
import sys
import time
from typing import Any, Sequence

import numpy as np

from volmap_ros.data.sources import default_real_data
from volmap_ros.errors import VolmapError
from volmap_ros.model import VolMapNetConfig

PAPER_MS = {'cocoon': 19.8, 'kitti': 25.7}
"""The paper's inference times (its model alone, on its CPU)."""

STAGES = ('decode', 'fusion', 'volume', 'inference', 'backproject', 'ground_filter', 'encode')
"""Timed per cycle; ``ground_filter`` is 0 where ``model.ground_filter`` is off (cocoon)."""
CLOUD_DTYPE = np.dtype([
    ('x', '<f4'), ('y', '<f4'), ('z', '<f4'), ('intensity', '<f4'), ('ring', '<u2'),
    ('time', '<f4'),
])
"""Fields of a synthetic cloud: a typical driver's (and the simulator's) point layout."""


REAL_SCANS = ('kitti_object/training/velodyne/*.bin', 'semantickitti/sequences/*/velodyne/*.bin')


class BenchError(VolmapError, ValueError):
    """A bad benchmark option; the message names it."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from volmap_ros.inference import BACKENDS

    parser.add_argument('--presets', default='cocoon,kitti',
                        help='comma-separated presets (names or YAML paths); default: %(default)s')
    parser.add_argument('--cycles', type=int, default=200, help='measured cycles per preset')
    parser.add_argument('--warmup', type=int, default=20, help='unmeasured cycles first')
    parser.add_argument('--threads', type=int, default=0, help='threads (0: all cores)')
    parser.add_argument('--backend', default='auto', choices=BACKENDS,
                        help='inference engine (auto: the fastest fp32 one available)')
    parser.add_argument('--weights', action='append', default=[], metavar='[PRESET=]PATH',
                        help='checkpoint for a preset (or for every preset without PRESET=); '
                             'default: the shipped weights if installed, else random init')
    parser.add_argument('--widths', default=','.join(map(str, VolMapNetConfig.widths)),
                        help='level widths of the random-init network; default: %(default)s')
    parser.add_argument('--source', choices=('synthetic', 'sim', 'real'), default='synthetic',
                        help='synthetic full-rate clouds, simulated drives, or (kitti only; the '
                             'cocoon gets synthetic) the real HDL-64 scans of --real-data')
    parser.add_argument('--real-data', default=str(default_real_data()),
                        help='folder of the real frames (default: %(default)s)')
    parser.add_argument('--frames', type=int, default=10,
                        help='distinct frames, used in turn; default: %(default)s')
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--peak-size', type=int, default=2048,
                        help='N of the N x N x N fp32 matmul that measures the peak')
    parser.add_argument('--compare-backends', action='store_true',
                        help='also time the inference alone with every installed backend')
    parser.add_argument('--iou-check', metavar='SPEC', default='',
                        help='also score fp32 (eager) and --low-precision on these held-out '
                             'frames (e.g. sim:9000-9049:4; needs a checkpoint)')
    parser.add_argument('--low-precision', default='openvino-bf16',
                        choices=[b for b in BACKENDS if b.endswith('bf16')],
                        help='the reduced-precision backend of --iou-check')
    parser.add_argument('--json', metavar='FILE', help='write the results as JSON')
    add_model_argument(parser)


def add_model_argument(parser: argparse.ArgumentParser) -> None:
    """``--model``: VolMapNet (the default, everything above) or a peer network."""
    from volmap_ros.peers import PEERS

    parser.add_argument('--model', choices=('volmap', *PEERS), default='volmap',
                        help='volmap, or a peer of the paper (squeezeseg, pointnet2): its full '
                             'cycle stage by stage (decode, fusion, projection, inference, '
                             'backproject) on eager or openvino; --weights as for volmap '
                             '(default weights/<kind>_<preset>.pt, else random init)')


# --------------------------------------------------------------------------- inputs

def synthetic_scan(sensor: Any, rng: np.random.Generator) -> np.ndarray:
    """One full scan of ``sensor`` (a SensorConfig) in its own frame: (N,) CLOUD_DTYPE.

    Every ray (layers x horizontal FOV / resolution) returns, from the ground plane z = 0 of the
    vehicle frame or from an obstacle 2 to 60 m away (60 % of the rays), else from 20 m up to
    max_range; rays are dropped with the sensor's dropout probability.
    """
    from volmap_ros.fusion import Extrinsic

    half = sensor.horizontal_fov_deg / 2.0
    azimuth = np.deg2rad(np.arange(-half, half, sensor.horizontal_resolution_deg))
    elevation = np.deg2rad(np.asarray(sensor.vertical_angles_deg, np.float64))
    az, el = np.meshgrid(azimuth, elevation)  # (layers, columns)
    ring = np.broadcast_to(np.arange(elevation.size, dtype=np.uint16)[:, None], az.shape)
    direction = np.stack([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)], -1)
    extrinsic = Extrinsic.from_sensor(sensor)
    down = direction @ extrinsic.rotation[2]  # z component of the ray in the vehicle frame
    with np.errstate(divide='ignore', invalid='ignore'):
        ground = np.where(down < -1e-6, -extrinsic.translation[2] / down, np.inf)
    obstacle = np.where(rng.random(az.shape) < 0.6, rng.uniform(2.0, 60.0, az.shape),
                        rng.uniform(20.0, sensor.max_range, az.shape))
    distance = np.minimum(ground, obstacle)
    distance = distance + rng.normal(0.0, sensor.range_noise_std, az.shape)
    keep = ((distance > sensor.min_range) & (distance < sensor.max_range)
            & (rng.random(az.shape) >= sensor.dropout))
    points = np.zeros(int(np.count_nonzero(keep)), CLOUD_DTYPE)
    xyz = direction[keep] * distance[keep][:, None]
    points['x'], points['y'], points['z'] = xyz[:, 0], xyz[:, 1], xyz[:, 2]
    points['intensity'] = rng.beta(2.0, 5.0, points.size)
    points['ring'] = ring[keep]
    points['time'] = ((az[keep] + np.deg2rad(half)) / (2 * np.pi) * 0.1).astype(np.float32)
    return points


def real_scans(folder: str | os.PathLike, count: int) -> list[np.ndarray]:
    """Up to ``count`` real HDL-64 scans (x, y, z, intensity; no ring) from ``folder``."""
    from volmap_ros.data.kitti import read_velodyne

    paths = sorted(p for pattern in REAL_SCANS for p in Path(folder).glob(pattern))
    if not paths:
        raise BenchError(f'--source real: no KITTI scans ({", ".join(REAL_SCANS)}) under '
                         f'{folder}; pass --real-data')
    return [read_velodyne(path) for path in paths[:count]]


def make_frames(config: Any, source: str, count: int, seed: int,
                real_data: str | os.PathLike | None = None) -> list[dict[str, Any]]:
    """``count`` frames, each {sensor name: rclpy PointCloud2 in the sensor frame}."""
    from builtin_interfaces.msg import Time
    from std_msgs.msg import Header

    from volmap_ros.pointcloud import rclpy_cloud

    if source == 'real':
        if len(config.sensors) != 1:
            raise BenchError(f'--source real: real scans are of one HDL-64, the rig has '
                             f'{len(config.sensors)} sensors')
        scans = real_scans(real_data or default_real_data(), count)
        clouds = [{config.sensors[0].name: scan} for scan in scans]
    elif source == 'sim':
        from volmap_ros.sim import SceneConfig, Simulator

        simulator = Simulator(config, SceneConfig(), seed=seed)
        clouds = [{scan.sensor: scan.points for scan in frame.clouds}
                  for frame in simulator.frames(count)]
    else:
        rng = np.random.default_rng(seed)
        clouds = [{s.name: synthetic_scan(s, rng) for s in config.sensors} for _ in range(count)]
    frames = []
    for number, frame in enumerate(clouds):
        stamp = Time(sec=1_700_000_000 + number // 10, nanosec=(number % 10) * 100_000_000)
        frames.append({s.name: rclpy_cloud(frame[s.name], Header(stamp=stamp,
                                                                 frame_id=s.frame_id))
                       for s in config.sensors})
    return frames


def _parse_weights(entries: Sequence[str], presets: Sequence[str]) -> dict[str, str]:
    mapping: dict[str, str] = {}
    for entry in entries:
        preset, sep, path = entry.partition('=')
        if sep and preset in presets:
            mapping[preset] = path
        elif sep and not Path(entry).exists():
            raise BenchError(f'--weights {entry!r}: {preset!r} is not one of --presets '
                             f'{list(presets)}')
        else:
            mapping.update({p: entry for p in presets if p not in mapping})
    return mapping


def load_network(config: Any, preset: str, weights: str | None, widths: tuple[int, ...],
                 seed: int) -> tuple[Any, dict[str, Any]]:
    """(VolMapNet in eval mode, description) from ``weights``, the shipped checkpoint or, if
    neither exists, a random init of ``widths`` (seeded)."""
    import torch

    from volmap_ros.model import load_weights, resolve_weights, VolMapNet

    path = resolve_weights(config, weights)
    if weights or path.is_file():
        model, _checkpoint, path = load_weights(config, weights)
        digest = hashlib.sha256(path.read_bytes()).hexdigest()[:16]
        return model, {'source': 'checkpoint', 'path': str(path), 'sha256': digest,
                       'widths': list(model.config.widths)}
    torch.manual_seed(seed)
    model = VolMapNet(VolMapNetConfig(in_channels=config.grid.channels,
                                      num_classes=len(config.class_names),
                                      widths=widths)).eval()
    return model, {'source': 'random-init', 'path': None, 'sha256': None,
                   'widths': list(widths), 'note': f'no checkpoint for {preset}'}


# --------------------------------------------------------------------------- measuring

def summary(samples_ms: Sequence[float]) -> dict[str, float]:
    """{'median_ms', 'p95_ms'} of (N,) milliseconds."""
    values = np.asarray(samples_ms, np.float64)
    return {'median_ms': float(np.median(values)), 'p95_ms': float(np.percentile(values, 95))}


def measure_peak(size: int = 2048, seconds: float = 1.0) -> dict[str, float]:
    """fp32 matmul GFLOP/s with torch's current threads: best and median over ~``seconds``."""
    import torch

    a = torch.randn(size, size)
    b = torch.randn(size, size)
    out = torch.empty(size, size)
    for _ in range(2):
        torch.mm(a, b, out=out)
    rates = []
    end = time.perf_counter() + seconds
    while len(rates) < 5 or (time.perf_counter() < end and len(rates) < 200):
        start = time.perf_counter()
        torch.mm(a, b, out=out)
        rates.append(2.0 * size ** 3 / (time.perf_counter() - start) / 1e9)
    return {'best': float(max(rates)), 'median': float(np.median(rates))}


def precision_check(model: Any, config: Any, spec: str, backend: str) -> dict[str, Any]:
    """Point IoU of fp32 (eager) and ``backend`` on the frames of ``spec``, and the gap."""
    import os

    from volmap_ros.data.sources import open_source, SourceOptions
    from volmap_ros.inference import make_engine
    from volmap_ros.learning.evaluation import evaluate_model

    frames = list(open_source(spec, config, SourceOptions(workers=os.cpu_count() or 1)))
    make_engine(model, backend, config.grid.shape, strict=True)  # EngineUnavailable if not here
    scores = {}
    for name in ('eager', backend):
        evaluation = evaluate_model(model, config, frames, backend=name)[config.sensor_names]
        scores[name] = evaluation.to_dict(config.class_names)
    fp32, low = scores['eager'], scores[backend]
    gaps = [100 * (low['iou'][c] - fp32['iou'][c]) for c in config.class_names
            if fp32['iou'].get(c) is not None and low['iou'].get(c) is not None]
    both = fp32['miou_objects'] is not None and low['miou_objects'] is not None
    return {'data': spec, 'frames': len(frames), 'backend': backend, 'fp32': fp32,
            'low_precision': low,
            'miou_objects_gap_points': (100 * (low['miou_objects'] - fp32['miou_objects'])
                                        if both else None),
            'max_class_iou_gap_points': max((abs(g) for g in gaps), default=0.0)}


def compare_backends(model: Any, shape: tuple[int, ...], cycles: int, warmup: int,
                     rounds: int = 10) -> dict[str, dict[str, float]]:
    """The inference stage alone with each installed backend (and eager without BatchNorm
    folding): {backend: {median_ms, p95_ms}}. A backend that cannot run here is left out.

    The backends take turns in ``rounds`` blocks, so that a change in the machine's load hits
    them alike, with a pause before each block: the thread pools of the others (OpenMP, TBB,
    ONNX Runtime's) must stop spinning first, or they take the cores from the one measured.
    """
    import copy

    from volmap_ros.inference import (available_backends, check_volume, EagerEngine,
                                      EngineUnavailable, make_engine)

    volume = check_volume(shape, seed=1)
    engines = {'eager-unfolded': EagerEngine(copy.deepcopy(model))}
    for name in available_backends()[1:]:
        try:
            engines[name] = make_engine(model, name, shape, strict=True)
        except EngineUnavailable as exc:
            print(f'{name}: not available ({exc})', file=sys.stderr)
    samples: dict[str, list[float]] = {name: [] for name in engines}
    for engine in engines.values():
        for _ in range(warmup):
            engine(volume)
    for _ in range(rounds):
        for name, engine in engines.items():
            time.sleep(0.05)
            engine(volume)
            for _ in range(max(1, cycles // rounds)):
                start = time.perf_counter()
                engine(volume)
                samples[name].append((time.perf_counter() - start) * 1000.0)
    return {name: summary(values) for name, values in samples.items()}


def bench_preset(config: Any, engine: Any, frames: Sequence[dict[str, Any]], cycles: int,
                 warmup: int) -> dict[str, Any]:
    """Run warmup + cycles cycles; per-stage and total samples in ms, points per cycle."""
    from std_msgs.msg import Header

    from volmap_ros.pipeline import output_points, VolMapPipeline
    from volmap_ros.pointcloud import rclpy_cloud

    # Encode as the segmenter node publishes (it passes is_dense=True where the codec takes it).
    encode_options = ({'is_dense': True}
                      if 'is_dense' in inspect.signature(rclpy_cloud).parameters else {})
    pipeline = VolMapPipeline(config, engine)
    samples: dict[str, list[float]] = {stage: [] for stage in STAGES + ('total',)}
    points = []
    for cycle in range(warmup + cycles):
        messages = frames[cycle % len(frames)]
        start = time.perf_counter()
        result = pipeline.segment_messages(messages)
        encode_start = time.perf_counter()
        header = Header(stamp=next(iter(messages.values())).header.stamp,
                        frame_id=config.vehicle_frame)
        message = rclpy_cloud(output_points(result), header, **encode_options)
        end = time.perf_counter()
        if cycle < warmup:
            continue
        for stage in STAGES[:-1]:
            samples[stage].append(result.timings_ms.get(stage, 0.0))
        samples['encode'].append((end - encode_start) * 1000.0)
        samples['total'].append((end - start) * 1000.0)
        points.append(message.width * message.height)
    return {'samples': samples, 'points': points}


def _versions() -> dict[str, str]:
    import importlib.metadata

    versions = {'python': platform.python_version()}
    for package in ('torch', 'numpy', 'onnxruntime', 'openvino', 'onnx'):
        try:
            versions[package] = importlib.metadata.version(package)
        except importlib.metadata.PackageNotFoundError:
            pass
    return versions


def _cpu_name() -> str:
    try:
        for line in Path('/proc/cpuinfo').read_text().splitlines():
            if line.startswith('model name'):
                return line.split(':', 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or 'unknown'


def format_table(results: dict[str, Any]) -> str:
    """The human-readable report of :func:`run_bench`'s results."""
    lines = [f'volmap bench: {results["threads"]} threads on {results["cpu"]}; fp32 matmul '
             f'peak {results["peak_gflops"]:.0f} GFLOP/s ({results["peak_size"]}^3, best of '
             f'the run; median {results["peak_gflops_median"]:.0f})']
    for preset in results['presets']:
        r = results[preset]
        model = r['model']
        what = (f'checkpoint {model["path"]}' if model['source'] == 'checkpoint'
                else 'random-init')
        lines += ['', f'{preset}: grid {r["grid"]}, {r["points"]:.0f} points in '
                  f'{r["sensors"]} clouds ({r["source"]}, {r["frames"]} frames), {what} widths '
                  f'{tuple(model["widths"])}, backend {r["backend"]}, {r["cycles"]} cycles after '
                  f'{r["warmup"]} warm-up',
                  f'  {"stage":<12}{"median ms":>10}{"p95 ms":>9}']
        for stage in STAGES:
            s = r['stages'][stage]
            lines.append(f'  {stage:<12}{s["median_ms"]:10.2f}{s["p95_ms"]:9.2f}')
        t = r['total']
        paper = PAPER_MS.get(preset)
        versus = f'   paper: {paper} ms (model alone)' if paper else ''
        lines.append(f'  {"total":<12}{t["median_ms"]:10.2f}{t["p95_ms"]:9.2f}{versus}')
        lines.append(f'  inference {r["gflop"]:.3f} GFLOP/frame at {r["gflops"]:.0f} GFLOP/s '
                     f'= {100 * r["peak_share"]:.0f} % of the fp32 matmul peak')
        if r.get('backends'):
            lines.append('  inference alone (interleaved): median ms, share of the peak')
            for name, t in r['backends'].items():
                share = t['gflops'] / results['peak_gflops']
                lines.append(f'    {name:<16}{t["median_ms"]:7.2f} ms  p95 {t["p95_ms"]:6.2f}  '
                             f'{t["gflops"]:5.0f} GFLOP/s  {100 * share:3.0f} %')
        check = r.get('precision_check')
        if check:
            fp32, low = (check[k]['miou_objects'] for k in ('fp32', 'low_precision'))
            lines.append(f'  IoU on {check["data"]} ({check["frames"]} frames): mIoU objects '
                         f'fp32 {100 * (fp32 or 0):.2f} %, {check["backend"]} '
                         f'{100 * (low or 0):.2f} %; largest class gap '
                         f'{check["max_class_iou_gap_points"]:.2f} points')
    return '\n'.join(lines)


def run_bench(presets: Sequence[str], cycles: int = 200, warmup: int = 20, threads: int = 0,
              backend: str = 'auto', weights: dict[str, str] | None = None,
              widths: tuple[int, ...] = VolMapNetConfig.widths, source: str = 'synthetic',
              frames: int = 10, seed: int = 0, peak_size: int = 2048, iou_check: str = '',
              low_precision: str = 'openvino-bf16', real_data: str | os.PathLike | None = None,
              compare: bool = False, log: Any = None) -> dict[str, Any]:
    """Benchmark ``presets``; the JSON-ready results (see the module docstring)."""
    from volmap_ros.config import load_preset
    from volmap_ros.inference import make_engine, set_threads

    if cycles < 1 or warmup < 0 or frames < 1:
        raise BenchError(f'need --cycles >= 1, --warmup >= 0, --frames >= 1; got {cycles}, '
                         f'{warmup}, {frames}')
    count = set_threads(threads)
    load_before = os.getloadavg()
    if log and load_before[0] > 0.5 * (os.cpu_count() or 1):
        log(f'warning: load average {load_before[0]:.1f} on {os.cpu_count()} cores; other '
            f'work on this machine inflates the timings')
    peak_before = measure_peak(peak_size)
    results: dict[str, Any] = {'presets': list(presets)}
    for preset in presets:
        config = load_preset(preset)
        model, description = load_network(config, preset, (weights or {}).get(preset),
                                          widths, seed)
        shape = config.grid.shape
        build_start = time.perf_counter()
        engine = make_engine(model, backend, shape, strict=backend != 'auto')
        build_s = time.perf_counter() - build_start
        # Real scans exist for the KITTI HDL-64 only; a multi-sensor rig gets synthetic ones.
        used = 'synthetic' if source == 'real' and len(config.sensors) > 1 else source
        inputs = make_frames(config, used, frames, seed, real_data)
        if log:
            log(f'{preset}: {engine.name} built in {build_s:.2f} s; {cycles} cycles...')
        run = bench_preset(config, engine, inputs, cycles, warmup)
        stages = {stage: summary(run['samples'][stage]) for stage in STAGES}
        gflop = model.gflop(shape[1], shape[2])
        results[preset] = {
            'stages': stages,
            'total': summary(run['samples']['total']),
            'gflop': gflop,
            'gflops': gflop / stages['inference']['median_ms'] * 1e3,
            'backend': engine.name,
            'precision': getattr(engine, 'precision', 'fp32'),
            'engine_build_s': build_s,
            'model': description,
            'grid': list(shape),
            'sensors': len(config.sensors),
            'points': float(np.median(run['points'])),
            'source': used,
            'frames': len(inputs),
            'cycles': cycles,
            'warmup': warmup,
            'paper_ms': PAPER_MS.get(preset),
        }
        if compare:
            if log:
                log(f'{preset}: timing every installed backend...')
            timings = compare_backends(model, shape, cycles, warmup)
            results[preset]['backends'] = {
                name: {**t, 'gflops': gflop / t['median_ms'] * 1e3} for name, t in timings.items()}
        if iou_check and description['source'] != 'checkpoint':
            if log:
                log(f'{preset}: --iou-check skipped, a random-init network has no IoU to keep')
        elif iou_check:
            if log:
                log(f'{preset}: scoring fp32 and {low_precision} on {iou_check}...')
            results[preset]['precision_check'] = precision_check(model, config, iou_check,
                                                                 low_precision)
    peak_after = measure_peak(peak_size)
    peak = max((peak_before, peak_after), key=lambda p: p['best'])
    results.update({
        'peak_gflops': peak['best'],
        'peak_gflops_median': peak['median'],
        'peak_size': peak_size,
        'threads': count,
        'cpu': _cpu_name(),
        'cores': os.cpu_count(),
        'load_average': {'before': list(load_before), 'after': list(os.getloadavg())},
        'versions': _versions(),
        'command': 'volmap bench ' + ' '.join(sys.argv[2:]) if sys.argv[1:2] == ['bench']
        else None,
    })
    for preset in presets:
        results[preset]['peak_share'] = results[preset]['gflops'] / peak['best']
    return results


def _options(args: argparse.Namespace) -> tuple[list[str], tuple[int, ...], dict[str, str]]:
    presets = [p.strip() for p in args.presets.split(',') if p.strip()]
    if not presets:
        raise BenchError('--presets: name at least one preset')
    try:
        widths = tuple(int(w) for w in args.widths.split(','))
    except ValueError:
        raise BenchError(f'--widths: expected integers like 12,24,48,96, got '
                         f'{args.widths!r}') from None
    return presets, widths, _parse_weights(args.weights, presets)


def _log(text: str) -> None:
    print(text, file=sys.stderr, flush=True)


def run_peer_bench(kind: str, presets: Sequence[str], cycles: int, warmup: int, threads: int,
                   backend: str, weights: dict[str, str], source: str, frames: int, seed: int,
                   real_data: str | os.PathLike | None = None, log: Any = None
                   ) -> dict[str, Any]:
    """``volmap bench --model KIND``: a peer's cycle per preset, stage by stage (JSON-ready)."""
    import torch

    from volmap_ros.config import load_preset
    from volmap_ros.inference import set_threads
    from volmap_ros.learning.comparison import latency_summary, time_interleaved
    from volmap_ros.peers import load_network_weights, make_peer, resolve_network_weights
    from volmap_ros.peers.pipeline import PEER_BACKENDS, PeerPipeline

    if backend not in PEER_BACKENDS:
        raise BenchError(f'--backend {backend}: a peer runs on {", ".join(PEER_BACKENDS)}')
    count = set_threads(threads)
    results: dict[str, Any] = {'model': kind, 'presets': list(presets), 'threads': count}
    for preset in presets:
        config = load_preset(preset)
        path = resolve_network_weights(config, kind, weights.get(preset))
        if weights.get(preset) or path.is_file():
            model, _checkpoint, path = load_network_weights(config, kind, weights.get(preset))
            description = {'source': 'checkpoint', 'path': str(path)}
        else:
            torch.manual_seed(seed)
            model = make_peer(kind, config).eval()
            description = {'source': 'random-init', 'path': None,
                           'note': f'no {kind} checkpoint for {preset}'}
        pipeline = PeerPipeline(config, model, backend)
        used = 'synthetic' if source == 'real' and len(config.sensors) > 1 else source
        inputs = make_frames(config, used, frames, seed, real_data)
        pipeline.segment_messages(inputs[0])  # builds the engine on the projection's shapes
        if log:
            log(f'{preset}: {kind} on {pipeline.engine.name}; {cycles} cycles...')
        samples = time_interleaved({kind: pipeline}, inputs, cycles, warmup)[kind]
        results[preset] = {
            'stages': {stage: latency_summary(v) for stage, v in samples.items()
                       if stage != 'total'},
            'total': latency_summary(samples['total']), 'backend': pipeline.engine.name,
            'fallback': pipeline.engine.fallback, 'model': description,
            'config': dataclasses.asdict(model.config), 'source': used, 'frames': len(inputs),
            'cycles': cycles, 'warmup': warmup}
    return results


def format_peer_table(results: dict[str, Any]) -> str:
    """One line per preset: the engine, each stage's median and the cycle's median and p95."""
    lines = []
    for preset in results['presets']:
        row = results[preset]
        stages = ', '.join(f'{name} {s["median_ms"]:.1f}' for name, s in row['stages'].items())
        lines.append(f'{preset}: {results["model"]} on {row["backend"]} ({row["model"]["source"]}'
                     f'); median ms: {stages}; cycle {row["total"]["median_ms"]:.1f} '
                     f'(p95 {row["total"]["p95_ms"]:.1f})')
        if row['fallback']:
            lines.append(f'  (asked for another engine: {row["fallback"]})')
    return '\n'.join(lines)


def run(args: argparse.Namespace) -> int:
    from volmap_ros.config import ConfigError
    from volmap_ros.inference import EngineUnavailable
    from volmap_ros.model import WeightsError

    if getattr(args, 'model', 'volmap') != 'volmap':
        return _run_peer(args)
    try:
        presets, widths, weights = _options(args)
        results = run_bench(
            presets, cycles=args.cycles, warmup=args.warmup, threads=args.threads,
            backend=args.backend, weights=weights, widths=widths, source=args.source,
            frames=args.frames, seed=args.seed, peak_size=args.peak_size,
            iou_check=args.iou_check, low_precision=args.low_precision,
            real_data=args.real_data, compare=args.compare_backends, log=_log)
    except (BenchError, ConfigError, EngineUnavailable, WeightsError) as exc:
        print(f'volmap bench: {exc}', file=sys.stderr)
        return 2
    print(format_table(results))
    if args.json:
        path = Path(args.json)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(results, indent=2) + '\n')
        print(f'wrote {path}')
    return 0


def _run_peer(args: argparse.Namespace) -> int:
    """``run`` for ``--model`` a peer (the VolMap-only options are not used)."""
    from volmap_ros.config import ConfigError
    from volmap_ros.inference import EngineUnavailable
    from volmap_ros.model import WeightsError
    from volmap_ros.peers import PeerError

    try:
        presets, _widths, weights = _options(args)
        results = run_peer_bench(args.model, presets, args.cycles, args.warmup, args.threads,
                                 args.backend, weights, args.source, args.frames, args.seed,
                                 args.real_data, log=_log)
    except (BenchError, ConfigError, EngineUnavailable, PeerError, WeightsError) as exc:
        print(f'volmap bench: {exc}', file=sys.stderr)
        return 2
    print(format_peer_table(results))
    _write_json(args, results)
    return 0


def _write_json(args: argparse.Namespace, results: dict[str, Any]) -> None:
    if args.json:
        path = Path(args.json)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(results, indent=2) + '\n')
        print(f'wrote {path}')
