"""What every peer network (SqueezeSeg, PointNet++) gives the shared training, evaluation and
benchmark code: its own projection of the fused points, a network, and the way back to points."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np
import torch
from torch import nn

from volmap_ros.fusion import Points


@dataclass
class Projected:
    """One frame in a peer's input layout.

    Attributes:
        inputs: the network input of one frame, float32, no batch axis (e.g. (5, 64, 512)).
        point_index: (N,) int64, for each fused point the flat output position whose class it
            takes (-1: not covered, e.g. outside the field of view).
        extra: per-frame arrays the network or the back-projection also needs (stacked along a
            new batch axis by the training loader; keep equal shapes per model config).
    """

    inputs: np.ndarray
    point_index: np.ndarray
    extra: dict[str, np.ndarray] = field(default_factory=dict)


class PeerNet(nn.Module):
    """Base of the peers. Subclasses set KIND and CONFIG_CLASS and take one config dataclass."""

    KIND: ClassVar[str] = ''
    CONFIG_CLASS: ClassVar[type] = object

    def __init__(self, config: Any) -> None:
        super().__init__()
        self.config = config

    def project(self, points: Points, rng: np.random.Generator | None = None) -> Projected:
        """Fused vehicle-frame points (N) -> this model's input; rng None = deterministic."""
        raise NotImplementedError

    def forward(self, inputs: torch.Tensor, **extra: torch.Tensor) -> torch.Tensor:
        """(B, *Projected.inputs.shape) [+ extra, each (B, ...)] -> logits (B, C, P)."""
        raise NotImplementedError

    def position_targets(self, projected: Projected, point_labels: np.ndarray) -> np.ndarray:
        """(N,) uint8 point labels (255 unlabelled) -> (P,) int64 target per output position
        (255 where no labelled point decides it)."""
        raise NotImplementedError

    def backproject(self, projected: Projected, logits: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray]:
        """(C, P) logits of one frame -> labels (N,) uint8 (255 where not covered) and
        confidence (N,) float32 (softmax probability of the label, 0 where not covered)."""
        raise NotImplementedError
