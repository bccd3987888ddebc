"""PointNet++ against VolMapNet, eager PyTorch, interleaved: the figures of docs/peers.md.

Usage (from the repository root, the real data beside it):
    python tools/pointnet2_speed.py speed THREADS     # forward, FPS, train steps, medians of 5
    python tools/pointnet2_speed.py nearest           # project() and the nearest-point search
"""

import statistics
import sys
from typing import Callable

import numpy as np
import torch

from volmap_ros.benchmark import time_interleaved
from volmap_ros.config import load_preset
from volmap_ros.data.sources import default_real_data, open_source
from volmap_ros.model import VolMapNet, VolMapNetConfig
from volmap_ros.peers.pointnet2 import (farthest_point_sample, nearest_index, PointNet2,
                                        PointNet2Config)

OBJECTS = default_real_data() / 'kitti_object' / 'training'


class Call:
    """A function in the shape of a timed pipeline: ``run(input)`` calls it (the input unused)."""

    def __init__(self, function: Callable[[], object]) -> None:
        self.function = function

    def run(self, _input: object) -> object:
        return self.function()


def times_ms(functions: dict[str, Callable[[], object]], repeats: int = 5, warmup: int = 0
             ) -> dict[str, list[float]]:
    """{name: (repeats,) ms} of each function, the functions taking turns (the bench's loop)."""
    samples = time_interleaved({name: Call(f) for name, f in functions.items()}, [None],
                               repeats, warmup, call='run')
    return {name: values['total'] for name, values in samples.items()}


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
    elif sys.argv[1:2] == ['nearest']:
        nearest()
    else:
        sys.exit(__doc__)
