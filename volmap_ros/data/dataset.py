"""Training samples: a frame's volume, its per-cell target and per-point truth; the torch dataset.

A :class:`Sample` is the encoded volume, the per-cell target (the majority class of the cell's
labelled points, UNLABELLED for empty cells) and the per-point ground truth with each point's
cell for the IoU on raw points.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Iterable, Sequence

import numpy as np
import torch
from torch.utils.data import Dataset

from volmap_ros.config import VolMapConfig
from volmap_ros.data.augment import Augmentation
from volmap_ros.data.frames import LabelledFrame
from volmap_ros.peers.base import PeerNet
from volmap_ros.point_head import cell_ground, point_features
from volmap_ros.volume import cell_labels, VolumeEncoder


@dataclass
class Sample:
    """One encoded frame.

    Attributes:
        volume: (C, H, W) float32 VolMap volume.
        target: (H, W) int64 class per cell, UNLABELLED for cells with no labelled point.
        labels: (N,) uint8 per-point ground truth.
        cell_index: (N,) int64 flat cell of each point, OUTSIDE_ROI (-1) outside.
    """

    volume: np.ndarray
    target: np.ndarray
    labels: np.ndarray
    cell_index: np.ndarray


def encode_frame(encoder: VolumeEncoder, frame: LabelledFrame, num_classes: int) -> Sample:
    """A frame -> its volume (a new array), per-cell target and per-point ground truth."""
    volume = np.empty(encoder.grid.shape, np.float32)
    encoded = encoder.encode(frame.points, out=volume)
    target = cell_labels(encoded.cell_index, frame.labels, encoder.num_cells, num_classes)
    return Sample(volume, target.reshape(encoder.rows, encoder.cols).astype(np.int64),
                  frame.labels, encoded.cell_index)


def class_cell_counts(frames: Iterable[LabelledFrame], config: VolMapConfig) -> np.ndarray:
    """Labelled cells per class over a set of frames (for ENet weights); -> (K,) int64."""
    encoder = VolumeEncoder(config.grid)
    k = len(config.class_names)
    counts = np.zeros(k, np.int64)
    for frame in frames:
        cell = encoder.cell_index(frame.points.xyz)
        target = cell_labels(cell, frame.labels, encoder.num_cells, k)
        counts += np.bincount(target[target < k], minlength=k)[:k]
    return counts


class VolumeDataset(Dataset):
    """In-memory frames -> (volume (C, H, W), target (H, W)) tensors, augmented per epoch.

    The augmentation of item ``i`` in epoch ``e`` is drawn from ``seed``, ``e`` and ``i`` only, so
    a run is repeatable whatever the number of workers; so is the paste augmentation
    (``paste(frame, rng)``, :mod:`volmap_ros.data.paste`), applied before it.
    """

    def __init__(self, frames: Sequence[LabelledFrame], config: VolMapConfig,
                 augmentation: Augmentation | None = None, seed: int = 0,
                 transform: Callable[[LabelledFrame], LabelledFrame] | None = None,
                 paste: Callable[[LabelledFrame, np.random.Generator], LabelledFrame] | None
                 = None) -> None:
        self.frames = frames
        self.paste = paste
        self.config = config
        self.augmentation = augmentation
        self.seed = seed
        self.epoch = 0
        self.transform = transform
        self.encoder = VolumeEncoder(config.grid)
        self.num_classes = len(config.class_names)

    def set_epoch(self, epoch: int) -> None:
        self.epoch = epoch

    def __len__(self) -> int:
        return len(self.frames)

    def augmented_frame(self, index: int) -> LabelledFrame:
        """Frame ``index`` through the transform, the pastes and this epoch's augmentation (their
        random draws fixed by the seed, the epoch and the index, so every rank and resume sees
        the same)."""
        frame = self.frames[index]
        if self.transform is not None:
            frame = self.transform(frame)
        if self.paste is not None:
            frame = self.paste(frame, np.random.default_rng((self.seed, self.epoch, index, 2)))
        if self.augmentation is not None:
            rng = np.random.default_rng((self.seed, self.epoch, index))
            frame = self.augmentation(frame, rng)
        return frame

    def __getitem__(self, index: int) -> tuple[torch.Tensor, torch.Tensor]:
        sample = encode_frame(self.encoder, self.augmented_frame(index), self.num_classes)
        return torch.from_numpy(sample.volume), torch.from_numpy(sample.target)


def position_class_counts(frames: Iterable[LabelledFrame], model: PeerNet) -> np.ndarray:
    """Labelled output positions per class of a peer over a set of frames (deterministic
    projection; for ENet weights); -> (K,) int64."""
    k = model.num_classes
    counts = np.zeros(k, np.int64)
    for frame in frames:
        target = model.position_targets(model.project(frame.points), frame.labels)
        counts += np.bincount(target[target < k], minlength=k)[:k]
    return counts


class PeerDataset(VolumeDataset):
    """In-memory frames -> (inputs, target (P,), extra {name: array}) tensors of a peer network,
    augmented per epoch before the peer's projection (the same augmentation as
    :class:`VolumeDataset`); the projection's own randomness (e.g. point sampling) is drawn
    from ``seed``, the epoch and the index too."""

    def __init__(self, frames: Sequence[LabelledFrame], config: VolMapConfig, model: PeerNet,
                 augmentation: Augmentation | None = None, seed: int = 0,
                 transform: Callable[[LabelledFrame], LabelledFrame] | None = None,
                 paste: Callable[[LabelledFrame, np.random.Generator], LabelledFrame] | None
                 = None) -> None:
        super().__init__(frames, config, augmentation, seed, transform, paste)
        self.model = model

    def __getitem__(self, index: int) -> tuple[torch.Tensor, torch.Tensor,
                                               dict[str, Any]]:
        frame = self.augmented_frame(index)
        projected = self.model.project(frame.points,
                                       np.random.default_rng((self.seed, self.epoch, index, 1)))
        target = self.model.position_targets(projected, frame.labels)
        extra = {name: torch.from_numpy(np.ascontiguousarray(value))
                 for name, value in projected.extra.items()}
        return (torch.from_numpy(np.ascontiguousarray(projected.inputs, np.float32)),
                torch.from_numpy(target.astype(np.int64)), extra)


@dataclass
class PointSample:
    """The point head's training data of one frame: its labelled ROI points.

    Attributes:
        features: (M, P) float32 :data:`~volmap_ros.point_head.POINT_FEATURES`.
        cell: (M,) int64 flat cell of each.
        labels: (M,) int64 class of each.
    """

    features: np.ndarray
    cell: np.ndarray
    labels: np.ndarray


def frame_points(frame: LabelledFrame, cell_index: np.ndarray, encoder: VolumeEncoder,
                 num_classes: int) -> PointSample:
    """The labelled ROI points of a frame with the features the pipeline computes for them
    (the local ground over all its ROI points, labelled or not)."""
    roi = np.flatnonzero(cell_index >= 0)
    cell = cell_index[roi]
    points = frame.points
    z = points.xyz[:, 2].take(roi)
    lowest, ground = cell_ground(z, cell, encoder.grid)
    labelled = frame.labels.take(roi) < num_classes
    index, cell = roi[labelled], cell[labelled]
    features = point_features(points.xyz.take(index, axis=0), points.intensity.take(index),
                              points.ring.take(index), points.layers.take(index), cell, lowest,
                              ground, encoder.grid)
    return PointSample(features, cell, frame.labels.take(index).astype(np.int64))


def class_point_counts(frames: Iterable[LabelledFrame], config: VolMapConfig) -> np.ndarray:
    """Labelled ROI points per class over a set of frames (the point loss's ENet weights);
    -> (K,) int64."""
    encoder = VolumeEncoder(config.grid)
    k = len(config.class_names)
    counts = np.zeros(k, np.int64)
    for frame in frames:
        inside = encoder.cell_index(frame.points.xyz) >= 0
        labels = frame.labels[inside]
        counts += np.bincount(labels[labels < k], minlength=k)[:k]
    return counts


class PointDataset(VolumeDataset):
    """:class:`VolumeDataset` with the point head's data: (volume, target, PointSample arrays
    as tensors) per frame; batch them with :func:`collate_points`."""

    def __getitem__(self, index: int) -> tuple[torch.Tensor, ...]:
        frame = self.augmented_frame(index)
        sample = encode_frame(self.encoder, frame, self.num_classes)
        points = frame_points(frame, sample.cell_index, self.encoder, self.num_classes)
        return (torch.from_numpy(sample.volume), torch.from_numpy(sample.target),
                torch.from_numpy(points.features), torch.from_numpy(points.cell),
                torch.from_numpy(points.labels))


def collate_points(batch: Sequence[tuple[torch.Tensor, ...]]
                   ) -> tuple[torch.Tensor, torch.Tensor, dict[str, torch.Tensor]]:
    """:class:`PointDataset` items -> (volumes (B, C, H, W), targets (B, H, W), the points of
    all frames concatenated: ``point_features`` (M, P), ``point_batch`` (M,) the frame of each,
    ``point_cell`` (M,), ``point_labels`` (M,))."""
    volumes, targets, features, cells, labels = zip(*batch)
    frame = torch.cat([torch.full((len(c),), i, dtype=torch.int64)
                       for i, c in enumerate(cells)])
    return torch.stack(volumes), torch.stack(targets), {
        'point_features': torch.cat(features), 'point_batch': frame,
        'point_cell': torch.cat(cells), 'point_labels': torch.cat(labels)}
