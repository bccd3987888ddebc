"""ENet weights, weighted cross-entropy over occupied cells, and IoU by hand."""

import numpy as np
import pytest
import torch

from volmap_ros.metrics import ConfusionMatrix, enet_class_weights, weighted_cross_entropy
from volmap_ros.volume import UNLABELLED


def test_enet_weights():
    weights = enet_class_weights([90, 10, 0])
    expected = [1 / np.log(1.02 + 0.9), 1 / np.log(1.02 + 0.1), 1 / np.log(1.02)]
    np.testing.assert_allclose(weights, expected, rtol=1e-6)
    with pytest.raises(ValueError, match='class_counts'):
        enet_class_weights([-1, 2])


def test_cross_entropy_ignores_empty_cells():
    logits = torch.zeros(1, 3, 2, 2, requires_grad=True)
    target = torch.full((1, 2, 2), UNLABELLED, dtype=torch.long)
    target[0, 0, 0] = 2
    loss = weighted_cross_entropy(logits, target, torch.tensor([1.0, 1.0, 5.0]))
    assert loss.item() == pytest.approx(np.log(3.0))
    loss.backward()
    grad = logits.grad[0]
    assert grad[:, 1, 1].abs().sum() == 0  # empty cells contribute nothing
    empty = weighted_cross_entropy(logits, torch.full((1, 2, 2), UNLABELLED), torch.ones(3))
    assert empty.item() == 0.0


def test_iou_against_hand_computed_example():
    cm = ConfusionMatrix(3)
    truth = np.array([0, 0, 0, 1, 1, 2, 2, 2, UNLABELLED, 1])
    pred = np.array([0, 1, 0, 1, 1, 2, 0, 255, 2, 1])
    cm.update(truth, pred)
    # class 0: TP 2, FN 1 (pred 1), FP 1 (truth 2 pred 0) -> 2/4
    # class 1: TP 3, FN 0, FP 1 -> 3/4
    # class 2: TP 1, FN 2 (one as 0, one unlabelled), FP 0 -> 1/3
    np.testing.assert_allclose(cm.iou(), [0.5, 0.75, 1 / 3])
    assert cm.miou() == pytest.approx((0.5 + 0.75 + 1 / 3) / 3)
    assert cm.points == 9
    second = ConfusionMatrix(3)
    second.update(truth, pred)
    cm.merge(second)
    np.testing.assert_allclose(cm.iou(), [0.5, 0.75, 1 / 3])
    text = cm.table(['bg', 'car', 'truck'])
    assert 'truck' in text and '33.3' in text


def test_absent_class_is_nan_and_skipped_in_miou():
    cm = ConfusionMatrix(3)
    cm.update(np.array([0, 1]), np.array([0, 1]))
    assert np.isnan(cm.iou()[2])
    assert cm.miou() == 1.0
