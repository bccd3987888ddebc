"""PointNet++ against VolMapNet, eager PyTorch, interleaved: the figures of docs/peers.md.

Usage (from the repository root, the real data beside it):
    python tools/pointnet2_speed.py speed THREADS     # forward, FPS, train steps, medians of 5
    python tools/pointnet2_speed.py nearest           # project() and the nearest-point search
    python tools/pointnet2_speed.py configs THREADS BATCH [NAME...]  # lighter configurations
    python tools/pointnet2_speed.py ceiling           # what fewer sampled points cost in IoU

``configs`` times, per configuration of CONFIGS (all, or the NAMEs), the training step (batch
BATCH: forward, backward, Adam), the eval forward and the loader's per-sample work (the recipe's
augmentation, ``project``, ``position_targets``), the configurations taking turns; each with
the wall clock and the process's CPU clock (``time.process_time``: with one thread, the cost
on one core, which a loaded machine inflates less than the wall clock), medians. It ends with
the hours that the kitti recipe of tools/train_variant.sh (RECIPE_SAMPLES training samples,
RECIPE_VAL_FRAMES validation frames) takes on one core at those CPU times. Run it with
tools/train_pointnet2.sh's MALLOC_* settings in the environment to time what that run does (a
batch of 8 or 16 otherwise spends half its time in page faults).

``ceiling`` scores, on the validation sweeps (kitti-tracking 100-124), the labels that a
perfect network would give through the projection: each covered point takes the true class of
its nearest sampled point (the back-projection of ``project``), for P = 16384, 8192 and 4096:
the IoU that P alone caps.
"""

import statistics
import sys
import time
from types import SimpleNamespace
from typing import Any, Callable

import numpy as np
import torch

from volmap_ros.benchmark import time_interleaved
from volmap_ros.config import load_preset
from volmap_ros.data.augment import Augmentation
from volmap_ros.data.sources import default_real_data, open_source
from volmap_ros.metrics import ConfusionMatrix
from volmap_ros.model import VolMapNet, VolMapNetConfig
from volmap_ros.peers.pointnet2 import (farthest_point_sample, nearest_index, PointNet2,
                                        PointNet2Config)

OBJECTS = default_real_data() / 'kitti_object' / 'training'
TRACKING = default_real_data() / 'kitti_tracking'

CONFIGS: dict[str, dict[str, Any]] = {
    'published': {},
    'P8192': {'num_points': 8192},
    'P8192_k16': {'num_points': 8192, 'nsamples': (16, 16, 16, 16)},
    'P8192_c512': {'num_points': 8192, 'npoints': (512, 128, 32, 8)},
    'P4096': {'num_points': 4096},
    'P4096_c512': {'num_points': 4096, 'npoints': (512, 128, 32, 8)},
    'P4096_c512_k16': {'num_points': 4096, 'npoints': (512, 128, 32, 8),
                       'nsamples': (16, 16, 16, 16)},
}
"""PointNet2Config overrides (``--peer-option`` fields) of the lighter configurations: fewer
sampled points P, fewer centroids per level, fewer neighbours; the widths stay the paper's."""

RECIPE_SAMPLES = 12_000 + 6_656 + 4_320
"""Training samples of tools/train_variant.sh's kitti stages: sim 10 epochs x 1,200 frames
(batch 16), B 16 x 416 (batch 8), H3 10 x 432 (batch 8)."""
RECIPE_VAL_FRAMES = 10 * 60 + 16 * 25 + 10 * 33
"""Validation frames of those stages (one pass per epoch: sim 60, B 25, H3 33 frames)."""


class Call:
    """A function in the shape of a timed pipeline: ``run(input)`` calls it (the input unused)
    and reports the process's CPU time of the call as the stage ``cpu`` (ms)."""

    def __init__(self, function: Callable[[], object]) -> None:
        self.function = function

    def run(self, _input: object) -> SimpleNamespace:
        start = time.process_time()
        self.function()
        return SimpleNamespace(timings_ms={'cpu': (time.process_time() - start) * 1000.0})


def times_ms(functions: dict[str, Callable[[], object]], repeats: int = 5, warmup: int = 0,
             clock: str = 'total') -> dict[str, list[float]]:
    """{name: (repeats,) ms} of each function, the functions taking turns (the bench's loop);
    ``clock`` 'total' (wall) or 'cpu' (the process's CPU time)."""
    samples = time_interleaved({name: Call(f) for name, f in functions.items()}, [None],
                               repeats, warmup, call='run')
    return {name: values[clock] for name, values in samples.items()}


def both_clocks_ms(functions: dict[str, Callable[[], object]], repeats: int, warmup: int
                   ) -> dict[str, tuple[float, float]]:
    """{name: (median wall ms, median CPU ms)} of each function, the functions taking turns."""
    samples = time_interleaved({name: Call(f) for name, f in functions.items()}, [None],
                               repeats, warmup, call='run')
    return {name: (statistics.median(values['total']), statistics.median(values['cpu']))
            for name, values in samples.items()}


def median_ms(function: Callable[[], object], repeats: int = 5) -> float:
    """The median ms of ``repeats`` calls of ``function``."""
    return statistics.median(times_ms({'f': function}, repeats)['f'])


def speed(threads: int) -> None:
    torch.set_num_threads(threads)
    rig = load_preset('kitti')
    frame = next(iter(open_source(f'kitti:{OBJECTS}:000000', rig)))
    torch.manual_seed(0)
    net = PointNet2(PointNet2Config.for_rig(rig))
    volmap = VolMapNet(VolMapNetConfig(in_channels=10, num_classes=6)).eval()
    print('pointnet2 parameters', sum(p.numel() for p in net.parameters()))
    projected = [net.project(frame.points, np.random.default_rng(s)) for s in range(2)]
    one = torch.from_numpy(projected[0].inputs)[None]
    two = torch.from_numpy(np.stack([p.inputs for p in projected]))
    target = torch.from_numpy(np.stack([net.position_targets(p, frame.labels)
                                        for p in projected]))
    volume = torch.rand(8, 10, 160, 112) * (torch.rand(8, 1, 160, 112) < 0.2)
    cells = torch.randint(0, 6, (8, 160, 112))
    loss = torch.nn.CrossEntropyLoss(ignore_index=255)
    optimisers = {m: torch.optim.Adam(m.parameters(), 1e-3) for m in (net, volmap)}

    def forward(model: torch.nn.Module, inputs: torch.Tensor) -> None:
        model.eval()
        with torch.no_grad():
            model(inputs)

    def step(model: torch.nn.Module, inputs: torch.Tensor, truth: torch.Tensor) -> None:
        model.train()
        optimisers[model].zero_grad()
        loss(model(inputs), truth).backward()
        optimisers[model].step()

    xyz = one[:, :3].transpose(1, 2).contiguous()
    stages = {
        'project': lambda: net.project(frame.points),
        'volmap_fwd': lambda: forward(volmap, volume[:1]),
        'pn2_fwd': lambda: forward(net, one),
        'fps1024': lambda: farthest_point_sample(xyz, 1024),
        'pn2_train_step_b2': lambda: step(net, two, target),
        'volmap_train_step_b8': lambda: step(volmap, volume, cells),
    }
    times = times_ms(stages, 5, warmup=1)
    med = {name: statistics.median(values) for name, values in times.items()}
    for name, values in times.items():
        print(f'{name:22s} median {med[name]:8.1f} ms  all {[round(v) for v in values]}')
    print(f'ratio pn2_fwd / volmap_fwd {med["pn2_fwd"] / med["volmap_fwd"]:.1f}')
    pn2, vol = med['pn2_train_step_b2'] / 2, med['volmap_train_step_b8'] / 8
    print(f'training cost per sample: pn2 {pn2:.0f} ms, volmap {vol:.0f} ms, '
          f'ratio {pn2 / vol:.1f}')


def configs(threads: int, batch_size: int, names: list[str]) -> None:
    torch.set_num_threads(threads)
    rig = load_preset('kitti')
    frame = next(iter(open_source(f'kitti-tracking:{TRACKING}::0', rig)))
    augment = Augmentation(rotate_deg=10.0, mirror_p=0.5, intensity_scale=0.2,
                           intensity_noise=0.05, intensity_log_scale=0.7, scale=0.05,
                           point_dropout=0.3, ring_dropout=0.2)
    loss = torch.nn.CrossEntropyLoss(ignore_index=255)
    print(f'{torch.get_num_threads()} threads, batch {batch_size}; kitti-tracking 0000/000000, '
          f'{len(frame.points)} points')
    stages: dict[str, Callable[[], object]] = {}
    parameters = {}
    for name in names or list(CONFIGS):
        torch.manual_seed(0)
        net = PointNet2(PointNet2Config.for_rig(rig, **CONFIGS[name]))
        parameters[name] = sum(p.numel() for p in net.parameters())
        projected = [net.project(frame.points, np.random.default_rng(s))
                     for s in range(batch_size)]
        batch = torch.from_numpy(np.stack([p.inputs for p in projected]))
        target = torch.from_numpy(np.stack([net.position_targets(p, frame.labels)
                                            for p in projected]))
        optimiser = torch.optim.Adam(net.parameters(), 1e-3)

        def step(net=net, batch=batch, target=target, optimiser=optimiser) -> None:
            net.train()
            optimiser.zero_grad()
            loss(net(batch), target).backward()
            optimiser.step()

        def forward(net=net, one=batch[:1]) -> None:
            net.eval()
            with torch.no_grad():
                net(one)

        def load(net=net, seed=iter(range(10 ** 6))) -> None:
            augmented = augment(frame, np.random.default_rng(next(seed)))
            net.position_targets(net.project(augmented.points, np.random.default_rng(0)),
                                 augmented.labels)

        stages.update({f'{name} step': step, f'{name} fwd': forward, f'{name} load': load})
    medians = both_clocks_ms(stages, 3, warmup=1)
    print('| configuration | parameters | train s/sample wall / CPU | forward ms wall / CPU | '
          'loader ms/sample CPU | recipe CPU h |')
    for name in parameters:
        (step_wall, step_cpu), (fwd_wall, fwd_cpu), (_, load_cpu) = (
            medians[f'{name} {stage}'] for stage in ('step', 'fwd', 'load'))
        step_wall, step_cpu = step_wall / batch_size, step_cpu / batch_size
        hours = (RECIPE_SAMPLES * (step_cpu + load_cpu)
                 + RECIPE_VAL_FRAMES * (fwd_cpu + load_cpu)) / 3.6e6
        print(f'| {name} | {parameters[name]:,} | {step_wall / 1000:.2f} / {step_cpu / 1000:.2f}'
              f' | {fwd_wall:.0f} / {fwd_cpu:.0f} | {load_cpu:.0f} | {hours:.1f} |')


def ceiling() -> None:
    rig = load_preset('kitti')
    frames = list(open_source(f'kitti-tracking:{TRACKING}::100-124', rig))
    print(f'{len(frames)} frames (kitti-tracking 100-124), {rig.class_names}')
    for count in (16384, 8192, 4096):
        net = PointNet2(PointNet2Config.for_rig(rig, num_points=count))
        confusion = ConfusionMatrix(len(rig.class_names))
        covered = 0
        for frame in frames:  # frames, not points
            projected = net.project(frame.points)
            inside = projected.point_index >= 0
            covered += int(inside.sum())
            truth = frame.labels[inside]
            confusion.update(truth, frame.labels[projected.source[projected.point_index[inside]]])
        iou = ' '.join(f'{name} {100 * v:.1f}'
                       for name, v in zip(rig.class_names, confusion.iou()))
        print(f'P {count}: {covered / len(frames):.0f} covered points per frame; IoU % {iou}; '
              f'mIoU objects {100 * confusion.miou(range(1, len(rig.class_names))):.1f}')


def nearest() -> None:
    rig = load_preset('kitti')
    frame = next(iter(open_source(f'kitti:{OBJECTS}:000001', rig)))
    print('points', len(frame.points))
    full = {'x_min': -64.0, 'x_max': 64.0, 'y_min': -64.0, 'y_max': 64.0,
            'azimuth_fov_deg': 360.0}
    for count in (16384, 8192):
        for roi, overrides in (('kitti front 90', {}), ('360 +-64 m', full)):
            net = PointNet2(PointNet2Config.for_rig(rig, num_points=count, **overrides))
            project = median_ms(lambda: net.project(frame.points))
            source = net.project(frame.points).source
            inside = np.flatnonzero(net.covered(frame.points))
            rest = np.setdiff1d(inside, source)
            query, reference = frame.points.xyz[rest], frame.points.xyz[source]
            search = median_ms(lambda: nearest_index(query, reference))
            q, r = torch.from_numpy(query), torch.from_numpy(reference)

            def brute() -> None:
                for a in range(0, len(q), 4096):
                    torch.cdist(q[a:a + 4096], r).argmin(1)

            cdist = median_ms(brute, 2)
            print(f'P {count} ROI {roi}: {inside.size} covered, {rest.size} searched; project '
                  f'{project:.1f} ms; nearest_index {search:.1f} ms; cdist brute {cdist:.1f} ms')


if __name__ == '__main__':
    if sys.argv[1:2] == ['speed']:
        speed(int(sys.argv[2]) if len(sys.argv) > 2 else 1)
    elif sys.argv[1:2] == ['configs'] and len(sys.argv) > 3:
        configs(int(sys.argv[2]), int(sys.argv[3]), sys.argv[4:])
    elif sys.argv[1:2] == ['ceiling']:
        ceiling()
    elif sys.argv[1:2] == ['nearest']:
        nearest()
    else:
        sys.exit(__doc__)
