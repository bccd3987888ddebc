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
