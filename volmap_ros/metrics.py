"""Loss and metric: ENet class weights, weighted cross-entropy over occupied cells, IoU on points.

IoU is computed from a confusion matrix accumulated over frames (torchvision references style):
IoU_c = TP_c / (TP_c + FP_c + FN_c), on the raw points, with an ignore label.
"""

from __future__ import annotations

from typing import Sequence, TYPE_CHECKING

import numpy as np

from volmap_ros.volume import UNLABELLED

if TYPE_CHECKING:  # torch only where the loss runs: the IoU tools are numpy (2-3 s of import)
    import torch

ENET_C = 1.02


def enet_class_weights(class_counts: Sequence[int] | np.ndarray) -> np.ndarray:
    """ENet weights w_c = 1 / ln(1.02 + p_c), p_c the class frequency; (K,) -> (K,) float32.

    ``class_counts`` counts the labelled cells of the training set per class. A class that never
    occurs gets the weight of p_c = 0 (1 / ln 1.02, the largest).
    """
    counts = np.asarray(class_counts, dtype=np.float64)
    if counts.ndim != 1 or counts.size == 0 or (counts < 0).any():
        raise ValueError(f'class_counts: expected non-negative counts per class, got {counts}')
    total = counts.sum()
    frequency = counts / total if total > 0 else np.zeros_like(counts)
    return (1.0 / np.log(ENET_C + frequency)).astype(np.float32)


def weighted_cross_entropy(logits: torch.Tensor, target: torch.Tensor,
                           class_weights: torch.Tensor) -> torch.Tensor:
    """Weighted cross-entropy over the labelled (occupied) cells only.

    Args:
        logits: (B, K, H, W) float.
        target: (B, H, W) int64 class per cell, UNLABELLED (255) for empty or ignored cells.
        class_weights: (K,) float.

    Returns:
        Scalar: the weighted mean over labelled cells (0 with a gradient if there are none).
    """
    import torch.nn.functional as F  # noqa: N812

    if not bool((target != UNLABELLED).any()):
        return logits.sum() * 0.0
    return F.cross_entropy(logits, target, weight=class_weights, ignore_index=UNLABELLED)


class ConfusionMatrix:
    """Confusion matrix over K classes, rows = ground truth, columns = prediction.

    Points whose ground truth is ``ignore_label`` (or any value >= K) are not counted; a
    prediction outside [0, K) (an unlabelled point) counts as a miss of its true class, column
    ``K`` of the internal (K, K + 1) matrix.
    """

    def __init__(self, num_classes: int, ignore_label: int = UNLABELLED) -> None:
        self.num_classes = num_classes
        self.ignore_label = ignore_label
        self.matrix = np.zeros((num_classes, num_classes + 1), np.int64)

    def update(self, truth: np.ndarray, prediction: np.ndarray) -> None:
        """Add one frame; truth and prediction (N,) integer class ids."""
        truth = np.asarray(truth).astype(np.int64).reshape(-1)
        prediction = np.asarray(prediction).astype(np.int64).reshape(-1)
        if truth.shape != prediction.shape:
            raise ValueError(f'truth {truth.shape} and prediction {prediction.shape} differ')
        k = self.num_classes
        keep = (truth >= 0) & (truth < k) & (truth != self.ignore_label)
        predicted = prediction[keep]
        predicted = np.where((predicted >= 0) & (predicted < k), predicted, k)
        self.matrix += np.bincount(truth[keep] * (k + 1) + predicted,
                                   minlength=k * (k + 1)).reshape(k, k + 1)

    def merge(self, other: 'ConfusionMatrix') -> None:
        self.matrix += other.matrix

    @property
    def points(self) -> int:
        return int(self.matrix.sum())

    def iou(self) -> np.ndarray:
        """(K,) float64 IoU per class; NaN for a class absent from truth and prediction."""
        k = self.num_classes
        square = self.matrix[:, :k]
        true_positive = np.diag(square).astype(np.float64)
        false_negative = self.matrix.sum(axis=1) - true_positive
        false_positive = square.sum(axis=0) - true_positive
        union = true_positive + false_negative + false_positive
        with np.errstate(invalid='ignore', divide='ignore'):
            return np.where(union > 0, true_positive / union, np.nan)

    def miou(self, classes: Sequence[int] | None = None) -> float:
        """Mean IoU over ``classes`` (default: all) that occur; NaN if none does."""
        iou = self.iou()
        if classes is not None:
            iou = iou[list(classes)]
        present = iou[~np.isnan(iou)]
        return float(present.mean()) if present.size else float('nan')

    def table(self, class_names: Sequence[str]) -> str:
        """Per-class IoU and the confusion matrix as aligned text."""
        iou = self.iou()
        width = max(12, max(len(n) for n in class_names) + 2)
        lines = [f'{"class":<{width}}{"IoU %":>8}{"points":>12}']
        for name, value, count in zip(class_names, iou, self.matrix.sum(axis=1)):
            shown = '     n/a' if np.isnan(value) else f'{100 * value:8.1f}'
            lines.append(f'{name:<{width}}{shown}{count:>12}')
        lines.append(f'{"mIoU":<{width}}{100 * self.miou():8.1f}{self.points:>12}')
        lines.append('')
        header = ''.join(f'{n[:9]:>10}' for n in class_names) + f'{"unlab.":>10}'
        corner = 'truth \\ pred'
        lines.append(f'{corner:<{width}}{header}')
        for name, row in zip(class_names, self.matrix):
            lines.append(f'{name:<{width}}' + ''.join(f'{v:>10}' for v in row))
        return '\n'.join(lines)
