"""The loss choices of ``volmap train`` for rare classes (pedestrians, cyclists).

``--loss`` picks the loss of a step over the labelled cells (a peer: labelled positions):

* ``ce`` (the default): cross-entropy weighted by the class weights, computed as it always was
  (:func:`volmap_ros.learning.training._step_loss`; :func:`make_criterion` returns None).
* ``focal``: the weighted cross-entropy of each cell times ``(1 - p_t) ** gamma`` (Lin et al.
  2017), ``p_t`` the probability of its true class, over the same weight sum as ``ce``: well
  classified cells count less; ``gamma`` 0 is ``ce``.
* ``lovasz``: Lovász-softmax (Berman et al. 2018): per class present in the batch's truth, the
  Lovász extension of the Jaccard loss of the errors ``|1[y = c] - p_c|``, averaged over those
  classes; a surrogate of the mean IoU, so a rare class weighs as much as a common one
  (the class weights do not enter).
* ``ce+lovasz``: their sum.

``--class-weights`` picks the weights of the cross-entropy: ``enet`` (``1 / ln(1.02 + p_c)``,
the default), ``sqrt-inverse`` (``1 / sqrt(p_c)``, scaled to a mean of 1 over the labelled
cells) or ``none``; ``--class-weight-cap C`` caps them at C.

Under DDP the weighted terms (``ce``, ``focal``) keep the contract of the cross-entropy: each
rank's weighted sum over the global batch's weight sum, times the world size
(:func:`global_weighted_mean`), so DDP's mean gradient is the global batch's. Lovász is not a
sum over cells: each rank takes the Lovász-softmax of its own part of the global batch, scaled
by the world size over the number of ranks that have labelled cells (:func:`rank_mean`), so
DDP's mean gradient is the gradient of the mean of the ranks' Lovász losses (the log shows that
mean). One process computes it over the whole batch: N ranks compute a slightly different loss,
as BatchNorm on CPU does.
"""

from __future__ import annotations

from functools import partial
import math
from typing import Callable, Sequence

import numpy as np
import torch
import torch.nn.functional as F  # noqa: N812

from volmap_ros.errors import VolmapError
from volmap_ros.learning.distributed import DistContext
from volmap_ros.metrics import enet_class_weights
from volmap_ros.volume import UNLABELLED

LOSSES = ('ce', 'focal', 'lovasz', 'ce+lovasz')
"""What ``--loss`` takes."""

CLASS_WEIGHTINGS = ('enet', 'sqrt-inverse', 'none')
"""What ``--class-weights`` takes."""

StepLoss = Callable[[torch.Tensor, torch.Tensor, torch.Tensor, DistContext],
                    tuple[torch.Tensor, float]]
"""(logits, target, class weights, context) -> (the loss to back-propagate, the global batch's
loss for the log)."""


class LossError(VolmapError, ValueError):
    """A loss or class weighting that does not exist, or an impossible parameter of one."""


def class_weights(counts: Sequence[int] | np.ndarray, kind: str = 'enet', cap: float = 0.0
                  ) -> np.ndarray:
    """The cross-entropy's class weights from the labelled cells per class; (K,) -> (K,) float32.

    Args:
        counts: labelled cells (a peer: output positions) per class over the training frames.
        kind: ``enet`` (:func:`volmap_ros.metrics.enet_class_weights`, unchanged),
            ``sqrt-inverse`` (``1 / sqrt(p_c)`` scaled so that the mean weight over the labelled
            cells is 1; an absent class gets the largest weight) or ``none`` (all 1).
        cap: the largest weight (0: no cap).
    """
    if kind not in CLASS_WEIGHTINGS:
        raise LossError(f'class_weights must be one of {", ".join(CLASS_WEIGHTINGS)}, got '
                        f'{kind!r}')
    if not (math.isfinite(cap) and cap >= 0):
        raise LossError(f'class_weight_cap must be a finite number >= 0 (0: no cap), got {cap}')
    if kind == 'enet':
        weights = enet_class_weights(counts)
    else:
        share = np.asarray(counts, np.float64)
        if share.ndim != 1 or share.size == 0 or (share < 0).any() or share.sum() <= 0:
            raise LossError(f'class counts: expected non-negative counts, not all 0, got {share}')
        share = share / share.sum()
        if kind == 'none':
            weights = np.ones(share.size, np.float32)
        else:
            root = np.sqrt(share)
            present = root > 0
            scaled = np.zeros_like(root)
            scaled[present] = 1.0 / (root[present] * root.sum())  # sum_c p_c w_c = 1
            scaled[~present] = scaled[present].max()
            weights = scaled.astype(np.float32)
    if cap > 0:
        weights = np.minimum(weights, np.float32(cap))
    return weights


def labelled_cells(logits: torch.Tensor, target: torch.Tensor
                   ) -> tuple[torch.Tensor, torch.Tensor]:
    """The labelled cells of a batch: (B, K, ...) logits, (B, ...) target -> (N, K), (N,)."""
    classes = logits.shape[1]
    flat_logits = logits.movedim(1, -1).reshape(-1, classes)
    flat_target = target.reshape(-1)
    labelled = flat_target != UNLABELLED
    return flat_logits[labelled], flat_target[labelled]


def focal_sums(logits: torch.Tensor, target: torch.Tensor, weights: torch.Tensor,
               gamma: float) -> tuple[torch.Tensor, torch.Tensor]:
    """Sum of ``w_t (1 - p_t) ** gamma (-ln p_t)`` over cells and the sum of ``w_t``.

    Args:
        logits: (N, K) of labelled cells; target: (N,) their classes; weights: (K,).
        gamma: the focusing exponent; 0 gives the weighted cross-entropy's sum.
    """
    log_p = F.log_softmax(logits.float(), dim=1).gather(1, target[:, None])[:, 0]
    cell_weight = weights[target]
    cell_loss = -log_p * cell_weight
    if gamma > 0:
        # Clamped: (1 - p) ** gamma has an infinite slope at p = 1 for gamma < 1.
        cell_loss = cell_loss * (1.0 - log_p.exp()).clamp_min(1e-12) ** gamma
    return cell_loss.sum(), cell_weight.sum()


def lovasz_gradient(truth_sorted: torch.Tensor) -> torch.Tensor:
    """The Lovász extension's gradient of the Jaccard loss at errors sorted in decreasing order:
    (N, K) 0/1 truth per class in that order -> (N, K) (Berman et al. 2018, Alg. 1)."""
    truth_count = truth_sorted.sum(dim=0)
    intersection = truth_count - truth_sorted.cumsum(dim=0)
    union = truth_count + (1.0 - truth_sorted).cumsum(dim=0)  # >= 1 from the first cell on
    jaccard = 1.0 - intersection / union
    return torch.cat([jaccard[:1], jaccard[1:] - jaccard[:-1]], dim=0)


def lovasz_softmax(probabilities: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    """Lovász-softmax over cells: the mean over the classes present in ``target`` of the Lovász
    extension of the Jaccard loss of the errors ``|1[y = c] - p_c|``.

    Args:
        probabilities: (N, K) softmax of labelled cells (N >= 1); target: (N,) their classes.

    Returns:
        Scalar in [0, 1]; 0 for a perfect one-hot prediction.
    """
    truth = F.one_hot(target, probabilities.shape[1]).to(probabilities.dtype)
    errors = (truth - probabilities).abs()
    errors_sorted, order = errors.sort(dim=0, descending=True)
    gradient = lovasz_gradient(truth.gather(0, order))  # no gradient flows through the sort
    per_class = (errors_sorted * gradient).sum(dim=0)
    return per_class[truth.sum(dim=0) > 0].mean()


def global_weighted_mean(total: torch.Tensor, weight: float, context: DistContext,
                         like: torch.Tensor) -> tuple[torch.Tensor, float]:
    """A weighted sum over this rank's cells -> its share of the global batch's weighted mean:
    the sum over the global batch's weight sum times the world size (DDP averages gradients),
    and the global batch's mean for the log; 0 (with a gradient through ``like``) when the
    global batch has no weight."""
    weight_sum, loss_sum = context.all_sum([weight, float(total.detach())])
    if weight_sum <= 0:
        return like.sum() * 0.0, 0.0
    return total * (context.world_size / weight_sum), loss_sum / weight_sum


def rank_mean(value: torch.Tensor | None, context: DistContext, like: torch.Tensor
              ) -> tuple[torch.Tensor, float]:
    """A loss that each rank computes on its own cells (None: it has none) -> what it
    back-propagates so that DDP's mean gradient is that of the mean over the ranks that have
    cells, and that mean for the log."""
    ranks, value_sum = context.all_sum([0.0 if value is None else 1.0,
                                        0.0 if value is None else float(value.detach())])
    if value is None or ranks <= 0:
        return like.sum() * 0.0, value_sum / ranks if ranks > 0 else 0.0
    return value * (context.world_size / ranks), value_sum / ranks


def step_loss(logits: torch.Tensor, target: torch.Tensor, weights: torch.Tensor,
              context: DistContext, kind: str = 'focal', gamma: float = 2.0
              ) -> tuple[torch.Tensor, float]:
    """The :data:`StepLoss` of ``--loss`` ``focal``, ``lovasz`` or ``ce+lovasz``.

    Args:
        logits: (B, K, ...) float; target: (B, ...) int64 with UNLABELLED (255) for no loss;
        weights: (K,) class weights of the cross-entropy terms.
        context: the process group (DDP contract: module docstring).
        kind: the loss; gamma: focal's exponent.
    """
    cells, labels = labelled_cells(logits, target)
    loss, shown = logits.sum() * 0.0, 0.0
    if kind in ('focal', 'ce+lovasz'):
        total, weight = focal_sums(cells, labels, weights, gamma if kind == 'focal' else 0.0)
        part, part_shown = global_weighted_mean(total, float(weight), context, logits)
        loss, shown = loss + part, shown + part_shown
    if kind in ('lovasz', 'ce+lovasz'):
        value = (lovasz_softmax(F.softmax(cells.float(), dim=1), labels) if labels.numel()
                 else None)
        part, part_shown = rank_mean(value, context, logits)
        loss, shown = loss + part, shown + part_shown
    return loss, shown


def describe_loss(kind: str, gamma: float, weighting: str, cap: float) -> str:
    """The start-of-run log line of a loss other than the default."""
    loss = f'focal (gamma {gamma:g})' if kind == 'focal' else kind
    capped = f', capped at {cap:g}' if cap else ''
    return f'loss {loss}; class weights {weighting}{capped}'


def make_criterion(kind: str = 'ce', gamma: float = 2.0) -> StepLoss | None:
    """The step loss of ``--loss kind`` (``--focal-gamma gamma``); None for ``ce``, which the
    training loop computes as it always did."""
    if kind not in LOSSES:
        raise LossError(f'loss must be one of {", ".join(LOSSES)}, got {kind!r}')
    if not (math.isfinite(gamma) and gamma >= 0):
        raise LossError(f'focal_gamma must be a finite number >= 0, got {gamma}')
    if kind == 'ce':
        return None
    return partial(step_loss, kind=kind, gamma=gamma)
