"""The PointNet++ peer: projection and back-projection on a real KITTI scan for any point count,
FPS, ball query, the exact nearest-sampled-point search, forward shapes, config round trip, a
training killed after a ``--checkpoint-minutes`` checkpoint that resumes bit for bit, and the
stages of tools/train_pointnet2.sh."""

from __future__ import annotations

from dataclasses import asdict, replace
import json
import os
from pathlib import Path
import subprocess
import sys

import numpy as np
import pytest
import torch

from helpers import REAL_DATA, require_real
from volmap_ros.config import load_preset
from volmap_ros.data.toy import toy_frames
from volmap_ros.learning import training
from volmap_ros.model import load_checkpoint
from volmap_ros.peers.pointnet2 import (ball_query, farthest_point_sample, nearest_index,
                                        PointNet2, PointNet2Config, PointNet2ConfigError)
from volmap_ros.volume import UNLABELLED

KITTI = REAL_DATA / 'kitti_object' / 'training'
REPO = Path(__file__).resolve().parents[2]
P = 256
TINY = {'num_points': P, 'npoints': (64, 16, 8, 2), 'nsamples': (8, 8, 8, 8),
        'sa_mlps': ((8, 8), (8, 16), (16, 16), (16, 24)),
        'fp_mlps': ((16,), (16,), (16,), (16, 8)), 'head_width': 8}
"""A tiny network over P sampled points: the layout of the real one, small widths."""


@pytest.fixture(scope='module')
def frame():
    from volmap_ros.data.sources import open_source

    require_real(KITTI / 'velodyne' / '000001.bin', 'the real KITTI object scan 000001')
    return next(iter(open_source(f'kitti:{KITTI}:000001', load_preset('kitti'))))


@pytest.fixture(scope='module')
def net() -> PointNet2:
    torch.manual_seed(0)
    return PointNet2(PointNet2Config.for_rig(load_preset('kitti'), **TINY)).eval()


def squared_distances(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(n, 3), (m, 3) -> (n, m) float64 (the reference for the tests: from the differences,
    not the |a|^2 - 2ab + |b|^2 expansion)."""
    return torch.cdist(torch.from_numpy(a.astype(np.float64)),
                       torch.from_numpy(b.astype(np.float64)),
                       compute_mode='donot_use_mm_for_euclid_dist').square_().numpy()


@pytest.mark.parametrize('count', [0, 1, 40, P - 1, 3000, 'all'])
@pytest.mark.parametrize('seed', [None, 5])
def test_points_take_their_nearest_sampled_points_class(frame, net, count, seed):
    points, truth = frame.points, frame.labels
    if count != 'all':
        pick = np.random.default_rng(count).permutation(len(points))
        # Mostly points the ROI covers, some it does not.
        covered = net.covered(points)
        pick = np.concatenate([pick[covered[pick]][:count - count // 4],
                               pick[~covered[pick]][:count // 4]])
        points, truth = points.select(pick), truth[pick]
    rng = None if seed is None else np.random.default_rng(seed)
    projected = net.project(points, rng)
    covered = net.covered(points)
    source = projected.source
    assert projected.inputs.shape == (4, P) and projected.inputs.dtype == np.float32
    assert projected.point_index.shape == (len(points),) and source.shape == (P,)
    inside = np.flatnonzero(covered)
    if inside.size == 0:
        assert (source == -1).all() and (projected.point_index == -1).all()
    else:
        assert covered[source].all()
        # All of the ROI when it has fewer than P points, else P distinct points.
        assert np.unique(source).size == min(inside.size, P)
        np.testing.assert_array_equal(projected.inputs[:3].T, points.xyz[source])
    # Per-position classes that are checkable: a function of the sampled point.
    position_class = (source * 7 + 3) % 6
    logits = np.full((6, P), -5.0, np.float32)
    logits[position_class, np.arange(P)] = 5.0
    labels, confidence = net.backproject(projected, logits)
    assert labels.dtype == np.uint8 and confidence.dtype == np.float32
    assert (labels[~covered] == UNLABELLED).all() and (confidence[~covered] == 0).all()
    if inside.size:
        d2 = squared_distances(points.xyz[inside], projected.inputs[:3].T)
        nearest = d2 <= d2.min(1, keepdims=True) + 1e-9
        takes = (position_class[None, :] == labels[inside, None]) & nearest
        assert takes.any(1).all(), 'a point missed its nearest sampled point class'
        np.testing.assert_allclose(confidence[inside], np.exp(5) / (np.exp(5) + 5 * np.exp(-5)),
                                   rtol=1e-5)
        # Targets: each sampled point's own label, its repeats ignored.
        targets = net.position_targets(projected, truth)
        assert targets.dtype == np.int64 and targets.shape == (P,)
        _, first = np.unique(source, return_index=True)
        np.testing.assert_array_equal(targets[first], truth[source[first]])
        assert (np.delete(targets, first) == UNLABELLED).all()


def test_deterministic_without_rng_random_with(frame, net):
    points = frame.points.select(np.arange(0, len(frame.points), 20))
    a, b = net.project(points), net.project(points)
    np.testing.assert_array_equal(a.inputs, b.inputs)
    np.testing.assert_array_equal(a.point_index, b.point_index)
    c = net.project(points, np.random.default_rng(1))
    assert not np.array_equal(a.source, c.source)


def test_forward_shapes_and_gradients_on_a_batch_of_two(frame, net):
    points = frame.points.select(np.arange(0, len(frame.points), 20))
    batch = np.stack([net.project(points).inputs,
                      net.project(points, np.random.default_rng(2)).inputs])
    threads = torch.get_num_threads()
    torch.set_num_threads(1)  # tiny ops: the intra-op pool's start costs more (~1 s, loaded)
    net.train()
    try:
        logits = net(torch.from_numpy(batch))
        assert logits.shape == (2, 6, P)
        logits.logsumexp(1).mean().backward()
        assert all(p.grad is not None for p in net.parameters())
    finally:
        net.zero_grad(set_to_none=True)
        net.eval()
        torch.set_num_threads(threads)


def test_fps_gives_distinct_points_and_picks_a_spread_set_first(frame):
    xyz = torch.from_numpy(frame.points.xyz[::50].copy())[None]
    chosen = farthest_point_sample(xyz.expand(2, -1, -1).contiguous(), 300)
    assert chosen.shape == (2, 300) and all(row.unique().numel() == 300 for row in chosen)
    rng = np.random.default_rng(0)
    spread = np.stack(np.meshgrid(*[np.arange(5)] * 3), -1).reshape(-1, 3) * 10.0   # 125
    # Repeats of the spread points (farthest only as long as their original is, and then the
    # lower index wins) and points around the first one (near the start: never farthest).
    near = np.concatenate([spread[rng.integers(0, 125, 300)],
                           spread[0] + rng.uniform(-1, 1, (100, 3))])
    near = near[rng.permutation(400)]
    cloud = torch.from_numpy(np.concatenate([spread, near]).astype(np.float32))[None]
    assert set(farthest_point_sample(cloud, 125)[0].tolist()) == set(range(125))


def test_ball_query_respects_the_radius_and_takes_the_first_in_index_order(frame, net):
    xyz = frame.points.xyz[net.covered(frame.points)][::4]
    xyz = torch.from_numpy(xyz - xyz.mean(0))[None]
    centres = xyz[:, farthest_point_sample(xyz, 64)[0]]
    radius, k = 1.5, 16
    group = ball_query(radius, k, xyz, centres)[0].numpy()
    d2 = squared_distances(centres[0].numpy(), xyz[0].numpy())
    assert (np.take_along_axis(d2, group, 1) <= radius ** 2 + 1e-3).all()
    for row, found in zip(d2, group):
        clearly_inside = np.flatnonzero(row <= radius ** 2 - 1e-3)
        assert np.unique(found).size >= min(k, clearly_inside.size)
        if np.flatnonzero(row <= radius ** 2 + 1e-3).size <= k:
            assert set(clearly_inside) <= set(found)


def test_nearest_index_is_exact_with_far_points_and_ties():
    rng = np.random.default_rng(3)
    reference = np.concatenate([rng.uniform(-20, 20, (300, 3)), [[500.0, 0, 0]]])
    reference = np.concatenate([reference, reference[:10]])       # ties: lowest index wins
    query = np.concatenate([rng.uniform(-25, 25, (2000, 3)), reference[:20],
                            [[400.0, 1, 1], [-300.0, 0, 0]]])
    index = nearest_index(query, reference)
    d2 = np.square(query[:, None] - reference[None]).sum(-1)
    np.testing.assert_array_equal(index, d2.argmin(1))  # exact ties: the first
    assert (nearest_index(query[:0], reference) == -1).all()
    assert (nearest_index(query[:5], reference[:0]) == -1).all()


def test_config_round_trips_and_names_bad_fields():
    config = PointNet2Config.for_rig(load_preset('cocoon'))
    assert config.num_points == 8192 and config.num_classes == 6 and config.x_min == -30.0
    assert PointNet2Config(**asdict(config)) == config
    assert PointNet2Config(**json.loads(json.dumps(asdict(config)))) == config
    kitti = PointNet2Config.for_rig(load_preset('kitti'))
    assert kitti.num_points == 16384 and kitti.azimuth_fov_deg == 90.0
    with pytest.raises(PointNet2ConfigError, match='npoints'):
        replace(kitti, npoints=(1024, 2048, 64, 16))
    with pytest.raises(PointNet2ConfigError, match='radii'):
        replace(kitti, radii=(1.0, 2.0))
    with pytest.raises(PointNet2ConfigError, match='unknown'):
        PointNet2Config.for_rig(load_preset('kitti'), widths=(1,))


def test_onnx_export_is_refused_at_once(net, monkeypatch):
    from volmap_ros.peers.pointnet2 import PointNet2ExportError

    monkeypatch.setattr(torch.onnx, 'is_in_onnx_export', lambda: True)
    with pytest.raises(PointNet2ExportError, match='eager'):
        net(torch.zeros(1, 4, P))


class Killed(Exception):
    """Stands in for a SIGKILL (or a power cut): the process ends with no checkpoint of its own."""


@pytest.mark.slow
def test_a_run_killed_after_a_minutes_checkpoint_resumes_bit_for_bit(tmp_path, monkeypatch):
    kitti = load_preset('kitti')
    frames = toy_frames(kitti, 4, seed=0, ground_points=400)
    # The --peer-option values as YAML reads them (lists), the tiny layout of TINY.
    peer = {'num_points': 64, 'npoints': [16, 8, 4, 2], 'nsamples': [4, 4, 4, 4],
            'sa_mlps': [[8], [8], [8], [8]], 'fp_mlps': [[8], [8], [8], [8]],
            'head_width': 8}

    def run(name, **overrides):
        options = training.TrainOptions(
            epochs=2, batch_size=2, optimizer='adam', lr=1e-2, progress=False, threads=1,
            model='pointnet2', peer=peer, output=str(tmp_path / name),
            **{'augmentation': training.Augmentation(point_dropout=0.3), **overrides})
        return training.train(kitti, frames, [], options)

    straight = run('straight')
    real_after_step = training._after_step

    def killed_after(run_, state, stop, done, running):
        stopping = real_after_step(run_, state, stop, done, running)
        if (state.epoch, done) == (1, 1):
            raise Killed
        return stopping

    monkeypatch.setattr(training, '_after_step', killed_after)
    # Every step is over the 60 us: --checkpoint-minutes saves each one.
    with pytest.raises(Killed):
        run('killed', checkpoint_minutes=1e-6)
    saved = load_checkpoint(tmp_path / 'killed' / 'last.pt')['extra']
    assert (saved['epoch'], saved['step']) == (1, 1)
    assert saved['training']['samples_seen'] == 4 + 2
    monkeypatch.setattr(training, '_after_step', real_after_step)
    resumed = run('killed', checkpoint_minutes=1e-6,
                  resume=str(tmp_path / 'killed' / 'last.pt'))
    a, b = load_checkpoint(resumed.last_path), load_checkpoint(straight.last_path)
    for name, tensor in b['state_dict'].items():
        assert torch.equal(a['state_dict'][name], tensor), name
    assert [h['loss'] for h in a['extra']['history']] == [h['loss'] for h in
                                                          b['extra']['history']]
    assert a['extra']['training']['samples_seen'] == b['extra']['training']['samples_seen'] == 8
    assert a['model_config'] == b['model_config'] and a['model_config']['npoints'] == (
        16, 8, 4, 2)


@pytest.mark.slow
def test_train_pointnet2_sh_runs_the_kitti_stages_and_resumes_a_stopped_one(tmp_path):
    # A stand-in interpreter logs each `volmap train` (and the malloc setting) and does nothing;
    # the script's own `python -c` (a last.pt's epochs) runs for real.
    log, stub, out = tmp_path / 'commands.log', tmp_path / 'python', tmp_path / 'run'
    stub.write_text(f'#!/usr/bin/env bash\nif [ "$1" = -m ]; then echo "$MALLOC_MMAP_MAX_ $*"'
                    f' >> {log}; exit 0; fi\nexec {sys.executable} "$@"\n')
    stub.chmod(0o755)
    for stage in ('sim', 'B', 'H3'):  # what `volmap train` would make
        (out / stage).mkdir(parents=True)

    def run_script(**env: str) -> list[str]:
        subprocess.run([str(REPO / 'tools' / 'train_pointnet2.sh'), str(out)], cwd=REPO,
                       check=True, env={**os.environ, 'PYTHON': str(stub), **env})
        commands = log.read_text().splitlines() if log.exists() else []
        log.unlink(missing_ok=True)
        return commands

    commands = run_script()
    assert [c.split('--output ')[1].split()[0] for c in commands] == [
        str(out / stage) for stage in ('sim', 'B', 'H3')]
    for command in commands:
        assert command.startswith('0 -m volmap_ros.cli train --preset kitti ')
        assert ('--model pointnet2 --peer-option num_points=8192 --checkpoint-minutes 5 '
                in command) and '--point-head' not in command
    assert '--init' not in commands[0] and f'--init {out}/sim/model.pt' in commands[1]
    assert f'--init {out}/B/model.pt' in commands[2]
    assert run_script() == []  # every stage is done
    # H3 stopped after 3 of its 10 epochs: resumed from its last.pt for the 7 left.
    (out / 'H3' / 'DONE').unlink()
    torch.save({'extra': {'history': [{}, {}, {}]}}, out / 'H3' / 'last.pt')
    (resumed,) = run_script()
    assert f'--output {out}/H3' in resumed and f'--resume {out}/H3/last.pt' in resumed
    assert '--stop-after 7 ' in resumed
    # SIM_EPOCHS=3 shortens the simulated stage only: 3 epochs of a 4-epoch cosine schedule
    for stage in ('sim', 'B', 'H3'):
        (out / stage / 'DONE').unlink(missing_ok=True)
        (out / stage / 'last.pt').unlink(missing_ok=True)
    sim, real, fine = run_script(SIM_EPOCHS='3')
    assert '--epochs 4 ' in sim and '--stop-after 3 ' in sim
    assert '--epochs 16 ' in real and '--stop-after 16 ' in real
    assert '--epochs 10 ' in fine and '--stop-after 10 ' in fine
