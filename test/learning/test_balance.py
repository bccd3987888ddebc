"""Class-balanced frame sampling (--balance-frames): repeat factors, the epoch's order, the
copies' own augmentation, and a resumed run that equals the unbroken one."""

import logging
import math

import numpy as np
import pytest
import torch

from helpers import sigterm_in_training
from volmap_ros.config import load_preset
from volmap_ros.data.augment import Augmentation
from volmap_ros.data.dataset import VolumeDataset
from volmap_ros.data.toy import toy_frames
from volmap_ros.learning import training
from volmap_ros.learning.balance import BalanceError, frame_balance, RepeatedFrames
from volmap_ros.learning.distributed import epoch_order, epoch_steps, ShardedBatchSampler
from volmap_ros.learning.training import train, TrainOptions
from volmap_ros.model import load_checkpoint


@pytest.fixture(scope='module')
def cocoon():
    return load_preset('cocoon')


@pytest.fixture(scope='module')
def frames(cocoon):
    """12 frames: 6 of background only, 6 with one car or truck each (rare classes)."""
    return (toy_frames(cocoon, 6, seed=1, ground_points=300, objects=0)
            + toy_frames(cocoon, 6, seed=2, ground_points=300, objects=1))


def test_repeat_factors_of_a_constructed_frame_set():
    # 10 frames, 4 classes: 0 in all, 1 in half, 2 in one, 3 in none; frame 9 has no cell.
    counts = np.zeros((10, 4), np.int64)
    counts[:9, 0] = 50
    counts[:5, 1] = 7
    counts[4, 2] = 1
    balance = frame_balance(counts, 0.5)
    np.testing.assert_allclose(balance.frame_share, [0.9, 0.5, 0.1, 0.0])
    np.testing.assert_allclose(balance.class_factors, [1.0, 1.0, math.sqrt(5.0), 1.0])
    np.testing.assert_allclose(balance.frame_factors, [1, 1, 1, 1, math.sqrt(5)] + [1] * 5)
    assert balance.expected_frames == pytest.approx(9 + math.sqrt(5))
    # A higher threshold repeats class 1 too: each frame takes its rarest class's factor.
    high = frame_balance(counts, 1.0)
    np.testing.assert_allclose(high.frame_factors[:5], [math.sqrt(2)] * 4 + [math.sqrt(10)])
    assert 'x2.24' in balance.describe(['a', 'b', 'c', 'd']) and '11.2 frames' in \
        balance.describe(['a', 'b', 'c', 'd'])
    for bad in (0.0, 1.5, float('nan')):
        with pytest.raises(BalanceError, match='balance_frames'):
            frame_balance(counts, bad)


def test_the_epoch_order_repeats_frames_by_stochastic_rounding():
    factors = np.array([1.0, 1.0, 2.5, 1.25, 3.0])
    orders = [epoch_order(5, 7, epoch, factors) for epoch in range(400)]
    assert orders[3] == epoch_order(5, 7, 3, factors)  # the seed and the epoch only
    assert orders[3] != orders[4] and orders[3] != epoch_order(5, 8, 3, factors)
    copies = np.array([np.bincount(np.asarray(order) % 5, minlength=5) for order in orders])
    assert (copies >= np.floor(factors)).all() and (copies <= np.ceil(factors)).all()
    np.testing.assert_allclose(copies.mean(axis=0), factors, atol=0.08)
    for order in orders[:20]:  # copy c of frame f is c * 5 + f, each once
        assert len(set(order)) == len(order)
        assert all(entry // 5 < np.bincount(np.asarray(order) % 5, minlength=5)[entry % 5]
                   for entry in order)
    # Factors of 1 keep today's permutation; no factors is today's order.
    assert epoch_order(5, 7, 3, np.ones(5)) == epoch_order(5, 7, 3)
    # The sampler runs the order's steps; two ranks split each global batch.
    steps = {epoch_steps(5, 2, 7, epoch, factors) for epoch in range(10)}
    assert len(steps) > 1  # the epochs' lengths vary
    ranks = [list(ShardedBatchSampler(5, 2, 7, 4, rank, 2, repeat_factors=factors))
             for rank in (0, 1)]
    single = ShardedBatchSampler(5, 2, 7, 4, repeat_factors=factors)
    assert len(ranks[0]) == len(single) == epoch_steps(5, 2, 7, 4, factors)
    assert [a + b for a, b in zip(*ranks)] == list(single)


def test_each_copy_of_a_frame_has_its_own_augmentation(cocoon, frames):
    dataset = RepeatedFrames(VolumeDataset(frames, cocoon, Augmentation(), seed=3))
    dataset.set_epoch(2)
    plain = VolumeDataset(frames, cocoon, Augmentation(), seed=3)
    plain.set_epoch(2)
    first, target = dataset[4]
    assert torch.equal(first, plain[4][0]) and torch.equal(target, plain[4][1])
    second, _ = dataset[len(frames) + 4]
    assert not torch.equal(first, second)
    assert torch.equal(second, dataset[len(frames) + 4][0])
    assert len(dataset) == len(frames) and dataset.frames.seed == 3


def options(tmp_path, name, **overrides):
    values = {'epochs': 3, 'batch_size': 4, 'optimizer': 'adam', 'lr': 2e-3,
              'widths': (8, 8, 16, 16), 'output': str(tmp_path / name), 'progress': False,
              'seed': 5, 'threads': 1, 'balance_frames': 0.5, 'checkpoint_every': 2}
    values.update(overrides)
    return TrainOptions(**values)


def test_a_balanced_run_stopped_mid_epoch_resumes_bit_for_bit(
        tmp_path, cocoon, frames, monkeypatch, caplog):
    with caplog.at_level(logging.INFO, logger='volmap_ros.learning.training'):
        straight = train(cocoon, frames, [], options(tmp_path, 'straight'))
    assert 'frames per epoch expected (of 12)' in caplog.text
    state = load_checkpoint(straight.last_path)['extra']
    steps = [epoch_steps(12, 4, 5, epoch, straight_factors(cocoon, frames))
             for epoch in range(3)]
    assert len(set(steps)) > 1 and state['steps_per_epoch'] == steps[2]
    assert state['training']['options']['balance_frames'] == 0.5

    restore_after_step = sigterm_in_training(monkeypatch, epoch=1, step=1)
    stopped = train(cocoon, frames, [], options(tmp_path, 'stopped'))
    assert stopped.interrupted == 'SIGTERM'
    saved = load_checkpoint(stopped.last_path)['extra']
    assert (saved['epoch'], saved['step'], saved['steps_per_epoch']) == (1, 1, steps[1])
    restore_after_step()
    resumed = train(cocoon, frames, [], options(tmp_path, 'stopped',
                                                resume=str(stopped.last_path)))
    a, b = load_checkpoint(resumed.last_path), load_checkpoint(straight.last_path)
    for name, tensor in b['state_dict'].items():
        assert torch.equal(a['state_dict'][name], tensor), name
    assert [h['loss'] for h in a['extra']['history']] == [h['loss'] for h in
                                                          b['extra']['history']]
    # Without the balance the saved epoch's steps do not fit: refused by name.
    with pytest.raises(training.TrainingError, match='balance'):
        train(cocoon, frames, [], options(tmp_path, 'stopped', balance_frames=0.0,
                                          resume=str(stopped.last_path)))


def straight_factors(cocoon, frames):
    from volmap_ros.learning.training import make_network, network_frame_counts
    network = make_network(cocoon, TrainOptions(widths=(8, 8, 16, 16)))
    return frame_balance(network_frame_counts(frames, cocoon, network), 0.5).frame_factors
