"""The augmentations added for real scans: scale, point dropout, ring dropout."""

import numpy as np

from volmap_ros.config import load_preset
from volmap_ros.data.augment import Augmentation
from volmap_ros.data.toy import toy_frames


def _frame():
    frame = toy_frames(load_preset('kitti'), 1, seed=2)[0]
    frame.points.ring = (np.arange(len(frame)) % 64).astype(np.uint16)
    frame.points.layers = np.full(len(frame), 64, np.uint16)
    return frame


def test_defaults_keep_the_old_draws():
    frame = _frame()
    old = Augmentation(10.0, 0.5, 0.1, 0.05, 0.25, 0.0)
    a = old(frame, np.random.default_rng(5))
    b = Augmentation()(frame, np.random.default_rng(5))
    np.testing.assert_array_equal(a.points.xyz, b.points.xyz)
    np.testing.assert_array_equal(a.points.intensity, b.points.intensity)


def test_dropouts_keep_labels_with_their_points():
    frame = _frame()
    key = {tuple(p): label for p, label in zip(frame.points.xyz.tolist(), frame.labels)}
    augment = Augmentation(0.0, 0.0, 0.0, 0.0, 0.0, point_dropout=0.5, ring_dropout=0.5)
    for seed in range(5):
        out = augment(frame, np.random.default_rng(seed))
        assert len(out) <= len(frame) and out.labels.shape == (len(out),)
        pairs = zip(out.points.xyz.tolist(), out.labels)
        assert all(key[tuple(p)] == label for p, label in pairs)
    counts = [len(augment(frame, np.random.default_rng(s))) for s in range(20)]
    assert min(counts) < 0.8 * len(frame)
    rings = Augmentation(0.0, 0.0, 0.0, 0.0, 0.0, ring_dropout=0.9)
    kept = [len(np.unique(rings(frame, np.random.default_rng(s)).points.ring))
            for s in range(10)]
    assert min(kept) < 40  # whole rings go


def test_scale_about_the_ground_origin():
    frame = _frame()
    out = Augmentation(0.0, 0.0, 0.0, 0.0, 0.0, scale=0.1)(frame, np.random.default_rng(1))
    ratio = out.points.xyz[:, 0] / frame.points.xyz[:, 0]
    assert np.allclose(ratio, ratio[0], rtol=1e-5) and 0.9 <= ratio[0] <= 1.1
    np.testing.assert_allclose(out.points.xyz, frame.points.xyz * ratio[0], rtol=1e-5)
