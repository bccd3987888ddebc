"""Knowledge distillation (``volmap train --distill TEACHER.pt``): a cheaper VolMapNet variant
learns a trained network's class distributions as well as the labels (Hinton et al. 2015).

The step's loss gains ``--distill-weight`` x the KL divergence, at temperature
``--distill-temperature`` T and scaled by T^2 (so that the gradient's size does not depend on
T), of the student's class distribution from the teacher's over the cells with points (those
the pipeline paints back onto points), averaged with the loss's class weights of the teacher's
class at each cell: as in the weighted cross-entropy, a cyclist's cell counts as much as its
class weight, so the rare classes, where a cheap network loses most, are taught most.

The teacher is any VolMapNet checkpoint that fits the rig (its widths and variant may differ;
its point head, if any, is not used), run in eval mode on the same augmented volume as the
student, its weights fixed. Under torchrun each rank averages over its own cells, so DDP's mean
gradient is that of the ranks' averages.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import torch
from torch import nn
import torch.nn.functional as F  # noqa: N812

from volmap_ros.errors import VolmapError
from volmap_ros.volume import UNLABELLED

if TYPE_CHECKING:
    from volmap_ros.config import VolMapConfig


class DistillError(VolmapError, ValueError):
    """A teacher that cannot teach this run, or an impossible distillation parameter."""


def class_divergence(student: torch.Tensor, teacher: torch.Tensor, cells: torch.Tensor,
                     temperature: float = 1.0, cell_weights: torch.Tensor | None = None
                     ) -> torch.Tensor:
    """KL(teacher || student) of the class distributions, averaged over ``cells``, times T^2.

    Args:
        student: (B, K, H, W) logits that learn.
        teacher: (B, K, H, W) logits to learn from.
        cells: (B, H, W) bool, the cells that count.
        temperature: T, dividing both logits before the softmax.
        cell_weights: (B, H, W) weights of the average (None: the plain mean).

    Returns:
        A scalar; zero (with the student's graph) where no cell counts.
    """
    divergence = F.kl_div(F.log_softmax(student / temperature, 1),
                          F.log_softmax(teacher / temperature, 1),
                          log_target=True, reduction='none').sum(1)
    picked = divergence[cells]
    if not picked.numel():
        return student.sum() * 0.0
    if cell_weights is None:
        return picked.mean() * temperature ** 2
    weights = cell_weights[cells]
    return (picked * weights).sum() / weights.sum().clamp_min(1e-12) * temperature ** 2


@dataclass
class Distillation:
    """The teacher (eval mode, weights fixed), ``weight`` of its term in the step's loss, the
    ``temperature`` and the teacher's ``source`` path (for the log)."""

    teacher: nn.Module
    weight: float
    temperature: float
    source: str

    def combine(self, loss: torch.Tensor, shown: float, volume: torch.Tensor,
                logits: torch.Tensor, target: torch.Tensor, class_weights: torch.Tensor
                ) -> tuple[torch.Tensor, float]:
        """(loss to back-propagate, loss for the log) with the distillation term added.

        Args:
            loss: the step's loss so far; shown: its value for the log.
            volume: (B, C, H, W) the batch the student saw.
            logits: (B, K, H, W) the student's cell logits.
            target: (B, H, W) the cells' labels, UNLABELLED where a cell has no labelled point.
            class_weights: (K,) the loss's class weights.
        """
        with torch.no_grad():
            taught = self.teacher(volume)
            cell_weights = class_weights[taught.argmax(dim=1)]
        cells = (target != UNLABELLED) | (volume.abs().amax(dim=1) > 0)
        term = self.weight * class_divergence(logits, taught, cells, self.temperature,
                                              cell_weights)
        return loss + term, shown + float(term.detach())

    def describe(self) -> str:
        """One log line."""
        return (f'distilling from {self.source}: {self.weight:g} x T^2 KL at temperature '
                f'{self.temperature:g} over the cells with points, weighted by the class '
                "weights of the teacher's classes")


def make_distillation(config: VolMapConfig, teacher_path: str, weight: float,
                      temperature: float, device: torch.device) -> Distillation:
    """The :class:`Distillation` of a VolMapNet checkpoint; DistillError where the checkpoint
    is not a VolMapNet that fits the rig, or a parameter is impossible."""
    from volmap_ros.model import WeightsError
    from volmap_ros.peers import load_network_weights

    if not weight > 0:
        raise DistillError(f'--distill-weight must be > 0, got {weight}')
    if not temperature > 0:
        raise DistillError(f'--distill-temperature must be > 0, got {temperature}')
    try:
        teacher, _checkpoint, _path = load_network_weights(config, 'volmap', teacher_path)
    except WeightsError as exc:
        raise DistillError(f'--distill {teacher_path}: {exc}') from None
    teacher = teacher.to(device).to(memory_format=torch.channels_last).eval()
    teacher.requires_grad_(False)
    return Distillation(teacher, float(weight), float(temperature), str(teacher_path))
