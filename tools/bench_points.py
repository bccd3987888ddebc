"""The point stages of one segmentation cycle, timed one by one on one core.

Everything of a cycle but the network: decode (``pointcloud.read_points``), the transform into
the vehicle frame with the ring assignment (``SensorFrontend.to_vehicle``), ``fusion.fuse``, the
volume encoding, the back-projection, the ground filter (``VolMapPipeline.segment``'s own stage
timings) and the output message as the node publishes it (``output_points`` + ``rclpy_cloud``).
The network is replaced by fixed random cell classes. Per stage: the median and p95 over
``--repeats`` cycles (:func:`volmap_ros.benchmark.time_interleaved`), and the memory floor of
``volmap bench`` (:func:`volmap_ros.benchmark.point_stage_bytes`: the bytes the stage must read
and write at the least, over the single-thread copy bandwidth of 2 MiB buffers measured in the
same run; the 64 MiB figure is printed too).

    python tools/bench_points.py [--repeats 300] [--baseline CHECKOUT] [--kernels numba,numpy]
                                 [--json FILE]

``--clock cpu`` times with the thread's CPU clock (``time.thread_time``, also patched into the
pipeline module for its stage timings): on a machine that other processes load, it leaves out
the time slices they take from this process, which wall-clock medians of millisecond stages
then include. ``--baseline CHECKOUT`` also loads the ``volmap_ros`` of another checkout (e.g.
a worktree of main; copied to a temporary folder as the package ``volmap_baseline``, with its
``config/``) and runs its cycles alternately with this tree's, on the same messages, so that
both see the same machine load; it prints both and their ratio, and checks that the outputs
(labels, confidence, cell index, ring, the volume, the output message's bytes) are identical.
``--kernels numba,numpy`` runs this tree's pipeline with both ``pipeline.kernels`` settings
alternately in the same way (one setting: that one only).

Inputs: the first real KITTI HDL-64E scan under ``--real-data`` (x, y, z, intensity; no ring
field, so the rings come from the elevation), a synthetic full-rate KITTI scan (with a ring
field) and the synthetic cocoon frame (five clouds), as rclpy PointCloud2 messages.
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib
import json
import os
from pathlib import Path
import re
import shutil
import sys
import tempfile
import time
from types import SimpleNamespace
from typing import Any

for _name in ('OMP_NUM_THREADS', 'OPENBLAS_NUM_THREADS', 'MKL_NUM_THREADS'):
    os.environ.setdefault(_name, '1')  # before numpy and torch start their thread pools

import numpy as np  # noqa: E402

STAGES = ('decode', 'to_vehicle', 'fusion', 'volume', 'backproject', 'ground_filter', 'encode')
OUTPUTS = ('labels', 'confidence', 'cell_index', 'ring', 'xyz', 'volume', 'message')


class FixedEngine:
    """Stands in for the network: the same random classes and confidences every call."""

    name = 'fixed'

    def __init__(self, shape: tuple[int, int, int], seed: int = 0) -> None:
        rng = np.random.default_rng(seed)
        self.classes = rng.integers(0, 6, shape[1:], dtype=np.uint8)
        self.confidence = rng.random(shape[1:], dtype=np.float32)

    def __call__(self, volume: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return self.classes, self.confidence


def load_tree(checkout: str | None) -> tuple[str, str]:
    """(package name, its folder): ``volmap_ros`` as imported, or the baseline's copy."""
    if checkout is None:
        import volmap_ros
        return 'volmap_ros', str(Path(volmap_ros.__file__).parent)
    source = Path(checkout) / 'volmap_ros'
    if not (source / 'pipeline.py').is_file():
        raise SystemExit(f'bench_points: --baseline {checkout}: no volmap_ros/pipeline.py')
    folder = Path(tempfile.mkdtemp(prefix='bench_points_'))
    target = folder / 'volmap_baseline'
    shutil.copytree(source, target, ignore=shutil.ignore_patterns('__pycache__', 'weights'))
    shutil.copytree(Path(checkout) / 'config', folder / 'config')  # its presets
    for path in target.rglob('*.py'):  # the imports only (not e.g. the ament package name)
        text = re.sub(r'\b(from|import) volmap_ros\b', r'\1 volmap_baseline', path.read_text())
        path.write_text(text)
    sys.path.insert(0, str(folder))
    importlib.import_module('volmap_baseline')
    return 'volmap_baseline', str(source)


class Tree:
    """One package's pipeline on one preset, and one timed cycle of it."""

    def __init__(self, package: str, preset: str, clock: str = 'wall',
                 kernels: str | None = None) -> None:
        from builtin_interfaces.msg import Time
        from std_msgs.msg import Header

        def module(name: str) -> Any:
            return importlib.import_module(f'{package}.{name}')

        self.clock = time.perf_counter if clock == 'wall' else time.thread_time
        if clock == 'cpu':  # the pipeline's own stage timings on the thread's CPU clock too
            module('pipeline').time = SimpleNamespace(perf_counter=time.thread_time)

        self.read_points = module('pointcloud').read_points
        self.rclpy_cloud = module('pointcloud').rclpy_cloud
        self.output_points = module('pipeline').output_points
        config = module('config').load_preset(preset)
        if kernels is not None:  # pipeline.kernels (a tree without that key: its only stages)
            if not hasattr(config, 'pipeline'):
                raise SystemExit(f'bench_points: {package} has no pipeline.kernels')
            config = dataclasses.replace(config, pipeline=dataclasses.replace(
                config.pipeline, kernels=kernels))
        self.config = config
        self.pipeline = module('pipeline').VolMapPipeline(config,
                                                          FixedEngine(config.grid.shape))
        self.header = Header(stamp=Time(sec=1), frame_id=config.vehicle_frame)
        self.last: tuple[Any, Any] | None = None

    def cycle(self, messages: dict[str, Any]) -> SimpleNamespace:
        """One cycle as the node runs it: decode and transform (in the node: on arrival),
        ``segment``, the output message. -> its ``timings_ms`` (ms per stage, and a ``total``
        without the stand-in network); ``last`` holds (result, message)."""
        clock = self.clock
        t0 = clock()
        clouds = {name: self.read_points(msg) for name, msg in messages.items()}
        t1 = clock()
        points = {name: self.pipeline.transform(name, cloud).points
                  for name, cloud in clouds.items()}
        t2 = clock()
        result = self.pipeline.segment(points)
        t3 = clock()
        message = self.rclpy_cloud(self.output_points(result), self.header, is_dense=True)
        t4 = clock()
        timings = {'decode': (t1 - t0) * 1e3, 'to_vehicle': (t2 - t1) * 1e3,
                   'encode': (t4 - t3) * 1e3}
        for stage in ('fusion', 'volume', 'backproject', 'ground_filter'):
            timings[stage] = result.timings_ms.get(stage, 0.0)
        timings['total'] = (t4 - t0) * 1e3 - result.timings_ms['inference']
        self.last = (result, message)
        return SimpleNamespace(timings_ms=timings)

    def outputs(self, result: Any, message: Any) -> dict[str, np.ndarray]:
        kernels = getattr(result, 'kernels', None)  # the volume as the cycle encoded it
        encoded = None if kernels is None else kernels.encode(self.pipeline.encoder,
                                                              result.points)
        volume = (self.pipeline.encoder.encode(result.points) if encoded is None
                  else encoded[0]).volume.copy()
        return {'labels': result.labels, 'confidence': result.confidence,
                'cell_index': result.cell_index, 'ring': result.points.ring,
                'xyz': np.asarray(result.points.xyz), 'volume': volume,
                'message': np.frombuffer(bytes(message.data), np.uint8)}


def make_inputs(config: Any, preset: str, real_data: Path | None) -> list[tuple[str, dict]]:
    """[(label, {sensor: structured cloud in the sensor frame})] for ``preset``."""
    from volmap_ros.data.kitti import read_velodyne
    from volmap_ros.sim.scans import real_scan_paths, synthetic_clouds

    inputs = [(f'{preset} synthetic', synthetic_clouds(config, 1, seed=0)[0])]
    if preset == 'kitti' and real_data is not None:
        paths = real_scan_paths(real_data)
        if paths:
            inputs.insert(0, (f'kitti real {paths[0].name}',
                              {config.sensors[0].name: read_velodyne(paths[0])}))
    return inputs


def run(args: argparse.Namespace) -> dict[str, Any]:
    import torch
    from builtin_interfaces.msg import Time
    from std_msgs.msg import Header

    from volmap_ros.benchmark import (copy_bandwidth, latency_summary, memory_floor_ms,
                                      point_stage_bytes, time_interleaved)
    from volmap_ros.config import load_preset
    from volmap_ros.pointcloud import rclpy_cloud

    torch.set_num_threads(1)
    trees = {'this': load_tree(None)}
    if args.baseline:
        trees['baseline'] = load_tree(args.baseline)
    real = Path(args.real_data) if args.real_data else None
    if real is not None and not real.is_dir():
        print(f'bench_points: no real data at {real}; synthetic inputs only', file=sys.stderr)
        real = None
    bandwidth = copy_bandwidth()  # bytes/s of the floor's 2 MiB buffers
    results: dict[str, Any] = {'trees': {k: v[1] for k, v in trees.items()},
                               'repeats': args.repeats, 'clock': args.clock,
                               'copy_gbps_2MiB': bandwidth / 1e9,
                               'copy_gbps_64MiB': copy_bandwidth(64 << 20, 20) / 1e9,
                               'inputs': {}}
    print(f'trees: {results["trees"]}; 1 thread, {args.clock} clock; copy bandwidth (r + w) '
          f'{bandwidth / 1e9:.1f} GB/s at 2 MiB, {results["copy_gbps_64MiB"]:.1f} GB/s at 64 MiB; '
          f'load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores')
    status = 0
    for preset in args.presets.split(','):
        config = load_preset(preset)
        modes = args.kernels.split(',') if args.kernels else [None]
        pipelines = {}  # the first column is the reference of the ratios and the outputs
        for name, (package, _) in trees.items():
            for mode in (modes if name == 'this' else [None]):
                key = name if mode is None or len(modes) == 1 else f'{name}:{mode}'
                pipelines[key] = Tree(package, preset, args.clock, mode)
        names = list(pipelines)
        first = names[0]
        for label, clouds in make_inputs(config, preset, real):
            messages = {s.name: rclpy_cloud(clouds[s.name],
                                            Header(stamp=Time(sec=1), frame_id=s.frame_id))
                        for s in config.sensors}
            samples = time_interleaved(pipelines, [messages], args.repeats, args.warmup,
                                       call='cycle')  # alternately: the same load for all
            last = {name: tree.last for name, tree in pipelines.items()}
            n = len(last[first][0].points)
            has_ring = 'ring' in next(iter(clouds.values())).dtype.names
            floor = point_stage_bytes(n, len(clouds), config.grid.shape, has_ring,
                                      config.model.ground_filter > 0)
            floor_ms = memory_floor_ms(floor, bandwidth)
            floor_ms['total'] = sum(floor_ms.values())
            entry = {'points': n, 'clouds': len(clouds), 'floor_ms': floor_ms,
                     'stages': {name: {s: latency_summary(tree_samples[s])
                                       for s in STAGES + ('total',)}
                                for name, tree_samples in samples.items()}}
            print(f'\n{label}: {n} points in {len(clouds)} clouds, '
                  f'{int(np.count_nonzero(last[first][0].cell_index >= 0))} in the ROI; '
                  f'median (p95) ms over {args.repeats} cycles; ratio: column / {first}')
            head = f'  {"stage":<14}' + f'{first:>16}'
            for name in names[1:]:
                head += f'{name:>16}{"ratio":>8}'
            print(head + f'{"floor":>8}')
            for stage in STAGES + ('total',):
                this = entry['stages'][first][stage]
                line = f'  {stage:<14}{this["median_ms"]:8.3f} ({this["p95_ms"]:5.2f})'
                for name in names[1:]:
                    base = entry['stages'][name][stage]
                    ratio = base['median_ms'] / this['median_ms'] if this['median_ms'] else 0
                    line += (f'{base["median_ms"]:8.3f} ({base["p95_ms"]:5.2f})'
                             f'{ratio:7.2f}x')
                print(line + f'{floor_ms[stage]:8.3f}')
            mine = pipelines[first].outputs(*last[first])
            for name in names[1:]:
                theirs = pipelines[name].outputs(*last[name])
                differ = {key: int(np.count_nonzero(mine[key] != theirs[key]))
                          if mine[key].shape == theirs[key].shape else -1 for key in OUTPUTS}
                entry['differ_from_baseline' if name == 'baseline' else f'differ_{name}'] = differ
                bad = {k: v for k, v in differ.items() if v}
                status |= bool(bad)
                print(f'  outputs of {name} vs {first}: {"identical" if not bad else bad} '
                      f'({", ".join(OUTPUTS)})')
            results['inputs'][label] = entry
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=2) + '\n')
        print(f'wrote {args.json}')
    results['status'] = status
    return results


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--presets', default='kitti,cocoon')
    parser.add_argument('--repeats', type=int, default=300)
    parser.add_argument('--warmup', type=int, default=20)
    default_real = Path(__file__).resolve().parent.parent.parent / 'shared' / 'data' / 'real'
    parser.add_argument('--real-data', default=str(default_real))
    parser.add_argument('--baseline', metavar='CHECKOUT',
                        help='also time the volmap_ros of this checkout, alternately')
    parser.add_argument('--clock', choices=('wall', 'cpu'), default='wall',
                        help='wall: perf_counter; cpu: the CPU time of the thread (leaves out the '
                             'time other processes hold the core, on a loaded machine)')
    parser.add_argument('--kernels', metavar='MODES',
                        help='pipeline.kernels of this tree: numba, numpy, or numba,numpy (both, '
                             'alternately, each a column; outputs compared with the first)')
    parser.add_argument('--json', help='write the results as JSON')
    return run(parser.parse_args(argv))['status']


if __name__ == '__main__':
    sys.exit(main())
