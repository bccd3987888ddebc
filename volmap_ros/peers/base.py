"""What every peer network (SqueezeSeg, PointNet++) gives the shared training, evaluation and
benchmark code: its own projection of the fused points, a network, and the way back to points."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np
import torch
from torch import nn

from volmap_ros.errors import VolmapError
from volmap_ros.fusion import Points
from volmap_ros.inference import label_confidence_numpy
from volmap_ros.volume import cell_labels, labels_to_points, UNLABELLED
"""Label of a point no output position covers, and target of a position no label decides."""


class PeerError(VolmapError, ValueError):
    """A peer kind, config or checkpoint that cannot be used; the message names it."""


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


def gather_labels(point_index: np.ndarray, logits: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray]:
    """(N,) positions (-1 not covered) and (C, P) logits -> labels (N,) uint8 (255 where not
    covered) and confidence (N,) float32 (softmax probability of the label, 0 there).

    The softmax runs once per position (the network's output), then each point gathers its
    position's class, as VolMap's cells are painted onto points."""
    if not (point_index >= 0).any():
        return (np.full(point_index.shape[0], UNLABELLED, np.uint8),
                np.zeros(point_index.shape[0], np.float32))
    label, confidence = label_confidence_numpy(np.asarray(logits, np.float32))
    return (labels_to_points(label, point_index, UNLABELLED),
            labels_to_points(confidence.astype(np.float32, copy=False), point_index, 0.0))


class PeerNet(nn.Module):
    """Base of the peers. Subclasses set KIND and CONFIG_CLASS and take one config dataclass.

    The config must have ``num_classes`` and round-trip through ``dataclasses.asdict`` and
    ``CONFIG_CLASS(**dict)`` (tuples may come back as lists: the loader turns lists into
    tuples). :meth:`position_targets` and :meth:`backproject` have defaults (majority vote of
    the points per position; each point takes its position's class) that a peer may override.
    """

    KIND: ClassVar[str] = ''
    CONFIG_CLASS: ClassVar[type] = object
    EXPORTS: ClassVar[bool] = True
    """False: the network does not export to ONNX (OpenVINO then falls back to eager at once,
    instead of after a failed export)."""

    def __init__(self, config: Any) -> None:
        super().__init__()
        self.config = config

    @property
    def num_classes(self) -> int:
        """K, the classes of the logits."""
        return int(self.config.num_classes)

    def project(self, points: Points, rng: np.random.Generator | None = None) -> Projected:
        """Fused vehicle-frame points (N) -> this model's input; rng None = deterministic."""
        raise NotImplementedError

    def forward(self, inputs: torch.Tensor, **extra: torch.Tensor) -> torch.Tensor:
        """(B, *Projected.inputs.shape) [+ extra, each (B, ...)] -> logits (B, C, P)."""
        raise NotImplementedError

    def num_positions(self, projected: Projected) -> int:
        """P of this frame's logits (default: the product of the inputs' trailing axes after
        the first, i.e. H * W of a (C, H, W) image; override for other layouts)."""
        return int(np.prod(projected.inputs.shape[1:]))

    def position_targets(self, projected: Projected, point_labels: np.ndarray) -> np.ndarray:
        """(N,) uint8 point labels (255 unlabelled) -> (P,) int64 target per output position
        (255 where no labelled point decides it)."""
        return cell_labels(projected.point_index, point_labels, self.num_positions(projected),
                           self.num_classes).astype(np.int64)

    def backproject(self, projected: Projected, logits: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray]:
        """(C, P) logits of one frame -> labels (N,) uint8 (255 where not covered) and
        confidence (N,) float32 (softmax probability of the label, 0 where not covered)."""
        return gather_labels(projected.point_index, logits)
