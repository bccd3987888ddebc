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

``--compare-backends`` also times the inference alone with every installed backend (and OpenVINO
at bf16 and int8); ``--compare-precisions`` runs the full cycle at each precision the CPU has;
``--compare-threads`` with 1 and 2 threads in alternating blocks, idle and with a busy core;
``--busy-core`` repeats the cycles with a spinning process on the other core (killed at the
end); ``--iou-check SPEC`` scores fp32 against ``--low-precision`` on held-out frames; ``--peers
FILE`` gives ``ratio_to_best_peer``. The JSON also holds the precision decision, the bf16 and
int8 matmul peaks and the shares of them, and the point stages' memory floor (their bytes over
the measured memcpy bandwidth). Timings are only as good as the machine is quiet: the load
average is recorded with them.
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
    from volmap_ros.config import PRECISIONS
    from volmap_ros.inference import BACKENDS

    parser.add_argument('--presets', default='cocoon,kitti',
                        help='comma-separated presets (names or YAML paths); default: %(default)s')
    parser.add_argument('--cycles', type=int, default=200, help='measured cycles per preset')
    parser.add_argument('--warmup', type=int, default=20, help='unmeasured cycles first')
    parser.add_argument('--threads', type=int, default=0, help='threads (0: all cores)')
    parser.add_argument('--backend', default='auto', choices=BACKENDS,
                        help='inference engine (auto: the fastest one available)')
    parser.add_argument('--precision', default='auto', choices=PRECISIONS,
                        help='model.precision of the OpenVINO engine (auto: the fastest within '
                             'the tolerance of fp32 on the check frames); default: %(default)s')
    parser.add_argument('--compare-precisions', action='store_true',
                        help='also run the full cycle at every precision this CPU has')
    parser.add_argument('--busy-core', action='store_true',
                        help='also run the cycles with a spinning process on another core')
    parser.add_argument('--compare-threads', action='store_true',
                        help='also run the cycle with 1 and with 2 threads in alternating '
                             'blocks, idle and with another process spinning')
    parser.add_argument('--peers', metavar='JSON', action='append', default=[],
                        help='median cycles of the peers: a `volmap compare --json` file, or '
                             '{preset: {peer: ms or {"median_ms": ms}}}; repeatable (one per '
                             'preset); gives ratio_to_best_peer')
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
                        choices=('openvino-bf16', 'openvino-int8'),
                        help='the reduced precision of --iou-check')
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


def measure_peak(size: int = 2048, seconds: float = 1.0, dtype: str = 'fp32'
                 ) -> dict[str, float]:
    """Matrix-multiply rate with torch's current threads: best and median over ~``seconds``,
    in GFLOP/s (GOP/s for int8).

    ``fp32`` and ``bf16``: ``torch.mm`` (bf16 goes to oneDNN, AMX where the CPU has it);
    ``int8``: ``torch._int_mm`` (int8 x int8 -> int32), a lower bound of the int8 peak where
    that kernel does not use AMX-INT8.
    """
    import torch

    if dtype == 'int8':
        a = torch.randint(-64, 64, (size, size), dtype=torch.int8)
        b = torch.randint(-64, 64, (size, size), dtype=torch.int8)

        def multiply() -> None:
            torch._int_mm(a, b)
    else:
        kind = {'fp32': torch.float32, 'bf16': torch.bfloat16}[dtype]
        a = torch.randn(size, size).to(kind)
        b = torch.randn(size, size).to(kind)
        out = torch.empty(size, size, dtype=kind)

        def multiply() -> None:
            torch.mm(a, b, out=out)
    for _ in range(2):
        multiply()
    rates = []
    end = time.perf_counter() + seconds
    while len(rates) < 5 or (time.perf_counter() < end and len(rates) < 200):
        start = time.perf_counter()
        multiply()
        rates.append(2.0 * size ** 3 / (time.perf_counter() - start) / 1e9)
    return {'best': float(max(rates)), 'median': float(np.median(rates))}


def measure_peaks(size: int, precisions: Sequence[str], seconds: float = 1.0
                  ) -> dict[str, dict[str, float]]:
    """{precision: measure_peak(...)} for fp32 and those of ``precisions`` the CPU has; a
    kernel that fails here is left out."""
    peaks = {}
    for dtype in ('fp32',) + tuple(p for p in ('bf16', 'int8') if p in precisions):
        try:
            peaks[dtype] = measure_peak(size, seconds, dtype)
        except (RuntimeError, NotImplementedError) as exc:
            print(f'{dtype} matmul peak: not measured ({exc})', file=sys.stderr)
    return peaks


def memcpy_bandwidth(megabytes: int = 64, repeats: int = 10) -> float:
    """Best copy rate of a ``megabytes`` array, bytes read + written per second."""
    source = np.ones(megabytes * 2 ** 20 // 8)
    target = np.empty_like(source)
    best = 0.0
    for _ in range(repeats):
        start = time.perf_counter()
        np.copyto(target, source)
        best = max(best, 2 * source.nbytes / (time.perf_counter() - start))
    return best


POINT_STAGES = ('decode', 'fusion', 'volume', 'backproject', 'ground_filter', 'encode')
"""The stages outside the network (issue #15: their memory floor)."""


def stage_bytes(config: Any, messages: dict[str, Any], ground_filter: bool) -> dict[str, int]:
    """Bytes each point stage must read and write at least, for one cycle of ``messages``.

    decode: the message data in, x, y, z, intensity, ring, sensor, layers out (23 bytes a point);
    fusion: those read and written once; volume: xyz, intensity, ring, layers read, the cell
    index (8 bytes) and the volume written; backproject: the cell index and the cells' class and
    confidence read, label and confidence (5 bytes) written; ground_filter: xyz and the cell
    index read, the labels rewritten; encode: the output fields read and the message written.
    """
    from volmap_ros.pipeline import OUTPUT_DTYPE

    n = sum(m.width * m.height for m in messages.values())
    message_in = sum(len(m.data) for m in messages.values())
    points = 23 * n
    channels, rows, cols = config.grid.shape
    cells = rows * cols
    return {
        'decode': message_in + points,
        'fusion': 2 * points if len(messages) > 1 else 0,
        'volume': (12 + 4 + 2 + 1) * n + 8 * n + 4 * channels * cells,
        'backproject': 8 * n + 5 * cells + 5 * n,
        'ground_filter': (12 + 8 + 1 + 1) * n if ground_filter else 0,
        'encode': 2 * OUTPUT_DTYPE.itemsize * n,
    }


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


class BusyCore:
    """A second process spinning on the CPU for the lifetime of the ``with`` block (killed at
    the end): what a node shares its two cores with on a loaded vehicle computer."""

    def __init__(self) -> None:
        self.process: Any = None

    def __enter__(self) -> 'BusyCore':
        import subprocess

        self.process = subprocess.Popen([sys.executable, '-c', 'while True: pass'])
        time.sleep(0.2)  # let it start spinning
        return self

    def __exit__(self, *_exc: Any) -> None:
        self.process.kill()
        self.process.wait()


def precision_check(model: Any, config: Any, spec: str, backend: str,
                    weights: str | None = None) -> dict[str, Any]:
    """Point IoU of fp32 (eager) and the reduced precision ``backend`` (``openvino-bf16`` or
    ``openvino-int8``, unchecked: this is the check) on the frames of ``spec``, and the gap."""
    import os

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
    scores = {}
    for name, engine in engines.items():
        pipelines = {config.sensor_names: VolMapPipeline(config, engine)}
        evaluation = evaluate_frames(pipelines, frames, config)[config.sensor_names]
        scores[name] = evaluation.to_dict(config.class_names)
    fp32, reduced = scores['eager'], scores[backend]
    gaps = [100 * (reduced['iou'][c] - fp32['iou'][c]) for c in config.class_names
            if fp32['iou'].get(c) is not None and reduced['iou'].get(c) is not None]
    both = fp32['miou_objects'] is not None and reduced['miou_objects'] is not None
    return {'data': spec, 'frames': len(frames), 'backend': backend, 'fp32': fp32,
            'low_precision': reduced,
            'miou_objects_gap_points': (100 * (reduced['miou_objects'] - fp32['miou_objects'])
                                        if both else None),
            'max_class_iou_gap_points': max((abs(g) for g in gaps), default=0.0)}


def compare_backends(model: Any, shape: tuple[int, ...], cycles: int, warmup: int,
                     rounds: int = 10, assets: Any = None) -> dict[str, dict[str, float]]:
    """The inference stage alone with each installed backend (and eager without BatchNorm
    folding), OpenVINO at each precision (``openvino-int8`` where ``assets`` has an int8 IR
    for these weights): {backend: {median_ms, p95_ms}}. One that cannot run is left out.

    The backends take turns in ``rounds`` blocks, so that a change in the machine's load hits
    them alike, with a pause before each block: the thread pools of the others (OpenMP, TBB,
    ONNX Runtime's) must stop spinning first, or they take the cores from the one measured.
    """
    import copy

    from volmap_ros.inference import (available_backends, check_volume, EagerEngine,
                                      EngineUnavailable, make_engine)

    volume = check_volume(shape, seed=1)
    engines = {'eager-unfolded': EagerEngine(copy.deepcopy(model))}
    names = list(available_backends()[1:])
    if 'openvino' in names:
        names.append('openvino-int8')
    for name in names:
        backend, _, precision = name.partition('-')
        if backend != 'openvino' or not precision:
            backend, precision = name, 'fp32'
        try:
            # Unchecked here (no check frames): the precisions' agreement is the decision's.
            engines[name] = make_engine(model, backend, shape, strict=True,
                                        precision=precision, assets=dataclasses.replace(
                                            assets, check=None) if assets else None)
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
    peaks = ', '.join(f'{d} {v:.0f}' for d, v in results.get('peaks', {}).items())
    lines = [f'volmap bench: {results["threads"]} threads on {results["cpu"]}; fp32 matmul '
             f'peak {results["peak_gflops"]:.0f} GFLOP/s ({results["peak_size"]}^3, best of '
             f'the run; median {results["peak_gflops_median"]:.0f}); peaks {peaks} G(FL)OP/s; '
             f'memcpy {results.get("memcpy_gb_per_s", 0):.1f} GB/s']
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
        shares = ', '.join(f'{100 * v:.0f} % of {d}' for d, v in r['peak_shares'].items())
        lines.append(f'  inference {r["gflop"]:.3f} GFLOP/frame at {r["gflops"]:.0f} GFLOP/s '
                     f'= {shares} matmul peak')
        decision = r.get('precision_decision')
        if decision:
            lines.append(f'  precision {decision["precision"]} ({decision["requested"]}): '
                         f'{decision["reason"]}')
        point = r['point_stages']
        lines.append(f'  point stages {point["median_ms"]:.2f} ms; memory floor '
                     f'{point["memory_floor_ms"]:.3f} ms')
        busy = r.get('busy_core')
        if busy:
            lines.append(f'  other core busy: total {busy["total"]["median_ms"]:.2f} / '
                         f'{busy["total"]["p95_ms"]:.2f} ms = {busy["ratio_to_idle"]:.2f} x idle')
        for count, entry in (r.get('threads') or {}).items():
            lines.append(f'  {count} thread(s), {entry["backend"]}: total idle '
                         f'{entry["idle"]["median_ms"]:.2f} / {entry["idle"]["p95_ms"]:.2f} ms, '
                         f'other core busy {entry["busy"]["median_ms"]:.2f} / '
                         f'{entry["busy"]["p95_ms"]:.2f} ms')
        for name, entry in (r.get('precisions') or {}).items():
            lines.append(f'  at {name:<5} total {entry["total"]["median_ms"]:6.2f} ms, '
                         f'inference {entry["stages"]["inference"]["median_ms"]:5.2f} ms, '
                         f'{entry["gflops"]:4.0f} GFLOP/s')
        if r.get('ratio_to_best_peer') is not None:
            lines.append(f'  best peer {r["best_peer"]}: ratio {r["ratio_to_best_peer"]:.2f}')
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
              compare: bool = False, log: Any = None, precision: str = 'auto',
              compare_precisions: bool = False, busy_core: bool = False,
              peers: str | Sequence[str] = (),
              compare_threads: bool = False) -> dict[str, Any]:
    """Benchmark ``presets``; the JSON-ready results (see the module docstring)."""
    from volmap_ros.config import load_preset
    from volmap_ros.inference import make_engine, precision_assets, set_threads
    from volmap_ros.precision import cpu_flags, cpu_precisions

    if cycles < 1 or warmup < 0 or frames < 1:
        raise BenchError(f'need --cycles >= 1, --warmup >= 0, --frames >= 1; got {cycles}, '
                         f'{warmup}, {frames}')
    peer_table = load_peers(peers) if peers else {}
    count = set_threads(threads)
    load_before = os.getloadavg()
    if log and load_before[0] > 0.5 * (os.cpu_count() or 1):
        log(f'warning: load average {load_before[0]:.1f} on {os.cpu_count()} cores; other '
            f'work on this machine inflates the timings')
    supported = cpu_precisions()
    peaks_before = measure_peaks(peak_size, supported)
    bandwidth = memcpy_bandwidth()
    results: dict[str, Any] = {'presets': list(presets)}
    for preset in presets:
        config = load_preset(preset)
        model, description = load_network(config, preset, (weights or {}).get(preset),
                                          widths, seed)
        assets = precision_assets(config, (weights or {}).get(preset))
        shape = config.grid.shape
        build_start = time.perf_counter()
        engine = make_engine(model, backend, shape, strict=backend != 'auto',
                             precision=precision, assets=assets)
        build_s = time.perf_counter() - build_start
        decision = getattr(engine, 'decision', None)
        # Real scans exist for the KITTI HDL-64 only; a multi-sensor rig gets synthetic ones.
        used = 'synthetic' if source == 'real' and len(config.sensors) > 1 else source
        inputs = make_frames(config, used, frames, seed, real_data)
        if log:
            log(f'{preset}: {engine.name} built in {build_s:.2f} s; {cycles} cycles...')
            if decision is not None:
                log(f'{preset}: {decision.line()}')
        run = bench_preset(config, engine, inputs, cycles, warmup)
        stages = {stage: summary(run['samples'][stage]) for stage in STAGES}
        gflop = model.gflop(shape[1], shape[2])
        volumes = stage_bytes(config, inputs[0], config.model.ground_filter > 0)
        floor = {stage: 1000.0 * b / bandwidth for stage, b in volumes.items()}
        point_total = float(np.median(np.sum([run['samples'][s] for s in POINT_STAGES],
                                             axis=0)))
        results[preset] = {
            'stages': stages,
            'total': summary(run['samples']['total']),
            'point_stages': {'median_ms': point_total,
                             'stages': list(POINT_STAGES),
                             'memory_floor_ms': sum(floor.values()),
                             'floor_ms': floor, 'bytes': volumes},
            'gflop': gflop,
            'gflops': gflop / stages['inference']['median_ms'] * 1e3,
            'backend': engine.name,
            'precision': getattr(engine, 'precision', 'fp32'),
            'precision_decision': decision.to_dict() if decision is not None else None,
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
        if busy_core:
            if log:
                log(f'{preset}: {cycles} cycles with another process spinning...')
            with BusyCore():
                busy = bench_preset(config, engine, inputs, cycles, warmup)
            total = summary(busy['samples']['total'])
            results[preset]['busy_core'] = {
                'total': total,
                'stages': {stage: summary(busy['samples'][stage]) for stage in STAGES},
                'ratio_to_idle': total['median_ms'] / results[preset]['total']['median_ms']}
        if compare_threads:
            if log:
                log(f'{preset}: 1 and 2 threads, idle and with another process spinning...')
            results[preset]['threads'] = _per_thread_count(
                config, model, backend, precision, assets, inputs, cycles)
            set_threads(threads)
        if compare_precisions:
            results[preset]['precisions'] = _per_precision(
                config, model, assets, inputs, cycles, warmup, supported, log)
        if compare:
            if log:
                log(f'{preset}: timing every installed backend...')
            timings = compare_backends(model, shape, cycles, warmup, assets=assets)
            results[preset]['backends'] = {
                name: {**t, 'gflops': gflop / t['median_ms'] * 1e3} for name, t in timings.items()}
        if iou_check and description['source'] != 'checkpoint':
            if log:
                log(f'{preset}: --iou-check skipped, a random-init network has no IoU to keep')
        elif iou_check:
            if log:
                log(f'{preset}: scoring fp32 and {low_precision} on {iou_check}...')
            results[preset]['precision_check'] = precision_check(
                model, config, iou_check, low_precision, (weights or {}).get(preset))
        known = peer_table.get(preset) or {}
        best = min(known.items(), key=lambda item: item[1]) if known else None
        results[preset]['peers'] = known or None
        results[preset]['best_peer'] = best[0] if best else None
        results[preset]['ratio_to_best_peer'] = (
            results[preset]['total']['median_ms'] / best[1] if best and best[1] > 0 else None)
    peaks_after = measure_peaks(peak_size, supported)
    peaks = {dtype: max(peaks_before[dtype], peaks_after.get(dtype, peaks_before[dtype]),
                        key=lambda p: p['best']) for dtype in peaks_before}
    peak = peaks['fp32']
    results.update({
        'peak_gflops': peak['best'],
        'peak_gflops_median': peak['median'],
        'peaks': {dtype: p['best'] for dtype, p in peaks.items()},
        'peak_size': peak_size,
        'memcpy_gb_per_s': bandwidth / 1e9,
        'cpu_precisions': list(supported),
        'cpu_flags': list(cpu_flags()),
        'threads': count,
        'busy_core': busy_core,
        'cpu': _cpu_name(),
        'cores': os.cpu_count(),
        'load_average': {'before': list(load_before), 'after': list(os.getloadavg())},
        'versions': _versions(),
        'command': 'volmap bench ' + ' '.join(sys.argv[2:]) if sys.argv[1:2] == ['bench']
        else None,
    })
    for preset in presets:
        r = results[preset]
        r['peak_share'] = r['gflops'] / peak['best']
        r['peak_shares'] = {dtype: r['gflops'] / p['best'] for dtype, p in peaks.items()}
        for entry in (r.get('precisions') or {}).values():
            entry['peak_shares'] = {dtype: entry['gflops'] / p['best']
                                    for dtype, p in peaks.items()}
    return results


def _per_thread_count(config: Any, model: Any, backend: str, precision: str, assets: Any,
                      inputs: Sequence[dict[str, Any]], cycles: int, rounds: int = 5
                      ) -> dict[str, dict[str, Any]]:
    """The full cycle with 1 and 2 threads (the engine built for each, at the precision its
    decision picks), in alternating blocks, idle and then with another process spinning:
    {threads: {idle, busy (median_ms, p95_ms), backend, precision}}."""
    import contextlib

    from volmap_ros.inference import make_engine, set_threads

    engines = {}
    for count in (1, 2):
        set_threads(count)
        engines[count] = make_engine(model, backend, config.grid.shape, precision=precision,
                                     assets=assets)
    samples: dict[tuple[int, bool], list[float]] = {
        (n, b): [] for n in engines for b in (False, True)}
    for busy in (False, True):
        with BusyCore() if busy else contextlib.nullcontext():
            for _ in range(rounds):
                for count, engine in engines.items():
                    set_threads(count)
                    time.sleep(0.05)  # the other engine's threads stop spinning first
                    run = bench_preset(config, engine, inputs, max(1, cycles // rounds), 2)
                    samples[(count, busy)] += run['samples']['total']
    return {str(count): {'idle': summary(samples[(count, False)]),
                         'busy': summary(samples[(count, True)]),
                         'backend': engine.name,
                         'precision': getattr(engine, 'precision', 'fp32')}
            for count, engine in engines.items()}


def _per_precision(config: Any, model: Any, assets: Any, inputs: Sequence[dict[str, Any]],
                   cycles: int, warmup: int, supported: Sequence[str], log: Any
                   ) -> dict[str, dict[str, Any]]:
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
            if log:
                log(f'{name}: not available ({exc})')
            continue
        if log:
            log(f'  full cycle at {name}...')
        run = bench_preset(config, engine, inputs, cycles, warmup)
        stages = {stage: summary(run['samples'][stage]) for stage in STAGES}
        out[name] = {'total': summary(run['samples']['total']), 'stages': stages,
                     'gflops': gflop / stages['inference']['median_ms'] * 1e3}
    return out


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
            real_data=args.real_data, compare=args.compare_backends, log=_log,
            precision=args.precision, compare_precisions=args.compare_precisions,
            busy_core=args.busy_core, peers=args.peers, compare_threads=args.compare_threads)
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
