"""The loss choices for rare classes: focal, Lovász-softmax, class weightings, the DDP contract,
and the default that computes exactly the weighted cross-entropy of before."""

from dataclasses import dataclass, field
import itertools

import numpy as np
import pytest
import torch
import torch.nn.functional as F  # noqa: N812

from helpers import train_refusal
from volmap_ros.learning.distributed import DistContext
from volmap_ros.learning.losses import (class_weights, LossError, lovasz_softmax,
                                        make_criterion, step_loss)
from volmap_ros.learning.training import _step_loss
from volmap_ros.metrics import enet_class_weights, weighted_cross_entropy
from volmap_ros.volume import UNLABELLED

COUNTS = np.array([9000, 600, 40, 120, 12, 3])


def fixed_batch(seed: int = 0, classes: int = 6) -> tuple[torch.Tensor, torch.Tensor]:
    """(2, K, 5, 4) logits and a target with some UNLABELLED cells."""
    generator = torch.Generator().manual_seed(seed)
    logits = torch.randn(2, classes, 5, 4, generator=generator)
    target = torch.randint(0, classes, (2, 5, 4), generator=generator)
    target[torch.rand(2, 5, 4, generator=generator) < 0.3] = UNLABELLED
    return logits, target


def test_the_defaults_compute_todays_weighted_cross_entropy():
    logits, target = fixed_batch()
    weights = class_weights(COUNTS)
    np.testing.assert_array_equal(weights, enet_class_weights(COUNTS))
    assert make_criterion() is None  # the loop's own _step_loss
    loss, shown = _step_loss(logits, target, torch.from_numpy(weights), DistContext())
    expected = F.cross_entropy(logits, target, weight=torch.from_numpy(enet_class_weights(COUNTS)),
                               ignore_index=UNLABELLED)
    assert torch.equal(loss, expected) and shown == float(expected)


def test_focal_with_gamma_zero_is_the_weighted_cross_entropy():
    logits, target = fixed_batch(1)
    logits.requires_grad_(True)
    weights = torch.from_numpy(class_weights(COUNTS))
    focal, shown = step_loss(logits, target, weights, DistContext(), 'focal', 0.0)
    (focal_grad,) = torch.autograd.grad(focal, logits)
    ce = weighted_cross_entropy(logits, target, weights)
    (ce_grad,) = torch.autograd.grad(ce, logits)
    torch.testing.assert_close(focal, ce)
    torch.testing.assert_close(focal_grad, ce_grad)
    assert shown == pytest.approx(float(ce.detach()))
    # gamma > 0 weighs every cell by (1 - p_t)^gamma < 1: below the cross-entropy.
    assert step_loss(logits, target, weights, DistContext(), 'focal', 2.0)[1] < float(ce.detach())


def jaccard_set_loss(errors: set[int], truth: set[int]) -> float:
    """Jaccard loss of class c when the cells ``errors`` are wrong: |M| / |truth u M|."""
    return len(errors) / len(truth | errors) if errors else 0.0


def brute_force_lovasz(probabilities: np.ndarray, target: np.ndarray) -> float:
    """The Lovász extension of each present class's Jaccard loss as the maximum over all orders
    of the cells of the greedy sum (the extension of a submodular function), averaged."""
    cells = range(len(target))
    per_class = []
    for c in sorted(set(target.tolist())):
        truth = {i for i in cells if target[i] == c}
        errors = np.abs((target == c).astype(float) - probabilities[:, c])
        best = -np.inf
        for order in itertools.permutations(cells):
            total = sum(errors[order[k]] * (jaccard_set_loss(set(order[:k + 1]), truth)
                                            - jaccard_set_loss(set(order[:k]), truth))
                        for k in range(len(order)))
            best = max(best, total)
        per_class.append(best)
    return float(np.mean(per_class))


@pytest.mark.parametrize('seed', [0, 1, 2])
def test_lovasz_softmax_matches_the_brute_force_extension(seed):
    generator = torch.Generator().manual_seed(seed)
    logits = torch.randn(4, 3, generator=generator, dtype=torch.float64)
    target = torch.tensor([0, 2, 2, 1]) if seed else torch.tensor([1, 1, 0, 1])
    probabilities = F.softmax(logits, dim=1)
    value = lovasz_softmax(probabilities, target)
    assert float(value) == pytest.approx(brute_force_lovasz(probabilities.numpy(),
                                                            target.numpy()), abs=1e-12)
    # Autograd through the sorted errors gives the extension's gradient.
    assert torch.autograd.gradcheck(lambda x: lovasz_softmax(F.softmax(x, dim=1), target),
                                    (logits.clone().requires_grad_(True),))


def test_lovasz_is_zero_when_perfect_and_falls_as_the_prediction_improves():
    _, target = fixed_batch(2)
    labelled = target != UNLABELLED
    truth = F.one_hot(target.clamp_max(5), 6).permute(0, 3, 1, 2).float()
    noise = torch.randn(truth.shape, generator=torch.Generator().manual_seed(3))
    values = []
    for confidence in (0.0, 1.0, 3.0, 30.0):
        logits = noise + confidence * truth
        loss, shown = step_loss(logits, target, torch.ones(6), DistContext(), 'lovasz')
        values.append(float(loss))
        assert shown == pytest.approx(values[-1])
    assert values == sorted(values, reverse=True) and values[0] > 0.5
    assert values[-1] < 1e-6
    # ce+lovasz is the sum of the two.
    logits = noise + truth
    both = step_loss(logits, target, torch.ones(6), DistContext(), 'ce+lovasz')[0]
    alone = (weighted_cross_entropy(logits, target, torch.ones(6))
             + lovasz_softmax(F.softmax(logits.movedim(1, -1)[labelled], dim=1), target[labelled]))
    torch.testing.assert_close(both, alone)


def test_class_weightings_and_the_cap():
    share = COUNTS / COUNTS.sum()
    enet = class_weights(COUNTS)
    capped = class_weights(COUNTS, 'enet', cap=10.0)
    assert capped.max() == pytest.approx(10.0) and enet.max() > 10.0
    np.testing.assert_array_equal(capped[enet <= 10], enet[enet <= 10])
    root = class_weights(COUNTS, 'sqrt-inverse')
    assert float((share * root).sum()) == pytest.approx(1.0, rel=1e-6)
    assert root[1] / root[4] == pytest.approx(np.sqrt(share[4] / share[1]), rel=1e-6)
    with_absent = class_weights([10, 0, 5], 'sqrt-inverse')
    assert with_absent[1] == with_absent.max()
    np.testing.assert_array_equal(class_weights(COUNTS, 'none', cap=0.5), np.full(6, 0.5))
    with pytest.raises(LossError, match='class_weights'):
        class_weights(COUNTS, 'inverse')
    with pytest.raises(LossError, match='class_weight_cap'):
        class_weights(COUNTS, cap=-1.0)
    with pytest.raises(LossError, match="loss must be one of .*'dice'"):
        make_criterion('dice')
    with pytest.raises(LossError, match='focal_gamma'):
        make_criterion('focal', float('nan'))


@dataclass(frozen=True)
class HalfContext(DistContext):
    """Rank ``rank`` of 2, in one process: ``all_sum`` adds the values the other rank passed
    to the same call (``partner``: its calls, recorded by a first pass), and records its own."""

    partner: list = field(default_factory=list)
    calls: list = field(default_factory=list)

    def all_sum(self, values):
        index = len(self.calls)
        self.calls.append([float(v) for v in values])
        other = self.partner[index] if self.partner else [0.0] * len(values)
        return [float(v) + o for v, o in zip(values, other)]


def two_rank_step(kind, logits, target, weights):
    """Each half of the batch as one of 2 DDP ranks: (the ranks' losses, their mean gradient
    (DDP's all-reduce), the logged loss)."""
    halves = [(logits[:1], target[:1]), (logits[1:], target[1:])]
    recorded = []
    for part_logits, part_target in halves:
        context = HalfContext(rank=len(recorded), world_size=2)
        step_loss(part_logits.detach(), part_target, weights, context, kind)
        recorded.append(context.calls)
    grads, shown = [], []
    for rank, (part_logits, part_target) in enumerate(halves):
        leaf = part_logits.detach().requires_grad_(True)
        context = HalfContext(rank=rank, world_size=2, partner=recorded[1 - rank])
        loss, logged = step_loss(leaf, part_target, weights, context, kind)
        grads.append(torch.autograd.grad(loss, leaf)[0])
        shown.append(logged)
    assert shown[0] == pytest.approx(shown[1])
    return torch.cat(grads) / 2, shown[0]


def test_ddp_contract_weighted_terms_and_lovasz():
    logits, target = fixed_batch(4)
    weights = torch.from_numpy(class_weights(COUNTS))
    # focal: DDP's mean gradient is the gradient of the global batch's loss, one process's.
    whole = logits.clone().requires_grad_(True)
    loss, shown = step_loss(whole, target, weights, DistContext(), 'focal')
    grad, logged = two_rank_step('focal', logits, target, weights)
    torch.testing.assert_close(grad, torch.autograd.grad(loss, whole)[0])
    assert logged == pytest.approx(shown)
    # lovasz: the gradient of the mean of the ranks' own Lovász losses.
    per_rank = []
    leaves = [logits[i:i + 1].clone().requires_grad_(True) for i in (0, 1)]
    for leaf, part in zip(leaves, (target[:1], target[1:])):
        per_rank.append(step_loss(leaf, part, weights, DistContext(), 'lovasz')[0])
    alone = torch.autograd.grad(per_rank[0], leaves[0], retain_graph=True)[0]
    mean = (per_rank[0] + per_rank[1]) / 2
    expected = torch.cat(torch.autograd.grad(mean, leaves))
    grad, logged = two_rank_step('lovasz', logits, target, weights)
    torch.testing.assert_close(grad, expected)
    assert logged == pytest.approx(float(mean.detach()))
    # A rank without labelled cells: the mean over the rank that has some.
    empty = target.clone()
    empty[1] = UNLABELLED
    grad, logged = two_rank_step('lovasz', logits, empty, weights)
    assert logged == pytest.approx(float(per_rank[0]))
    assert not grad[1].any()
    torch.testing.assert_close(grad[:1], alone)


@pytest.mark.parametrize('argv, match', [
    (['--focal-gamma', '-1'], '--focal-gamma'),
    (['--class-weight-cap', 'nan'], '--class-weight-cap'),
    (['--balance-frames', '1.5'], '--balance-frames'),
])
def test_bad_values_are_named_before_anything_loads(argv, match, tmp_path, capsys):
    line = train_refusal(argv, tmp_path, capsys)
    assert match in line, line
