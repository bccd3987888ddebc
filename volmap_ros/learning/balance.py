"""Class-balanced frame sampling (``volmap train --balance-frames T``): repeat-factor sampling.

LVIS's repeat-factor sampling (Gupta et al. 2019) on frames: with ``f_c`` the share of the
training frames that hold class c (one labelled cell or more), class c has the repeat factor
``r_c = max(1, sqrt(T / f_c))`` and frame f ``r_f = max(r_c for the classes c in it)`` (1 for a
frame with no labelled cell). Each epoch holds frame f ``floor(r_f)`` or ``floor(r_f) + 1`` times
(stochastic rounding, drawn from the seed and the epoch:
:func:`volmap_ros.learning.distributed.epoch_order`), so frames with a class rarer than T are
seen more often, about ``sum_f r_f`` frames per epoch. Every copy of a frame has its own
augmentation (:class:`RepeatedFrames`).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
import math
from typing import Any, Sequence

import numpy as np
from torch.utils.data import Dataset

from volmap_ros.errors import VolmapError

COPY_SEED_STRIDE = 1_000_003
"""Copy c of a frame draws its augmentation with the dataset's seed + c x this."""


class BalanceError(VolmapError, ValueError):
    """A threshold or frame counts that repeat-factor sampling cannot use."""


@dataclass(frozen=True)
class FrameBalance:
    """The repeat factors of one training set.

    Attributes:
        threshold: T of ``--balance-frames``.
        frame_share: (K,) share of the frames holding each class, f_c.
        class_factors: (K,) r_c (1 for a class in no frame).
        frame_factors: (F,) r_f, each >= 1.
    """

    threshold: float
    frame_share: np.ndarray
    class_factors: np.ndarray
    frame_factors: np.ndarray

    @property
    def expected_frames(self) -> float:
        """Frames per epoch on average: the sum of the frame factors."""
        return float(self.frame_factors.sum())

    def describe(self, class_names: Sequence[str]) -> str:
        """The start-of-run log line: the expected epoch and each class's share and factor."""
        classes = ', '.join(f'{name} {100 * share:.0f} % x{factor:.2f}' for name, share, factor
                            in zip(class_names, self.frame_share, self.class_factors))
        return (f'--balance-frames {self.threshold:g}: {self.expected_frames:.1f} frames per '
                f'epoch expected (of {self.frame_factors.size}); frames holding each class and '
                f'its repeat factor: {classes}')


def frame_balance(frame_counts: np.ndarray, threshold: float) -> FrameBalance:
    """Repeat factors from the labelled cells per class of each frame.

    Args:
        frame_counts: (F, K) labelled cells (a peer: positions) per frame and class, F >= 1.
        threshold: T in (0, 1]: classes in a smaller share of the frames are repeated.
    """
    if not (math.isfinite(threshold) and 0 < threshold <= 1):
        raise BalanceError(f'balance_frames must be a share in (0, 1] (0: off), got {threshold}')
    counts = np.asarray(frame_counts)
    if counts.ndim != 2 or counts.shape[0] == 0 or (counts < 0).any():
        raise BalanceError(f'frame counts: expected (frames, classes) counts >= 0, got shape '
                           f'{counts.shape}')
    present = counts > 0
    share = present.mean(axis=0)
    class_factors = np.ones(share.size)
    seen = share > 0
    class_factors[seen] = np.maximum(1.0, np.sqrt(threshold / share[seen]))
    frame_factors = np.where(present, class_factors[None, :], 1.0).max(axis=1)
    return FrameBalance(float(threshold), share, class_factors, frame_factors)


class RepeatedFrames(Dataset):
    """A frame dataset whose index ``c * F + f`` is copy c of its frame f (F = ``len``), as
    :func:`volmap_ros.learning.distributed.epoch_order` numbers repeated frames: copy 0 is the
    frame as without balance, copy c >= 1 draws its augmentation from another seed.

    Args:
        frames: a :class:`volmap_ros.data.dataset.VolumeDataset` (or a peer's).
    """

    def __init__(self, frames: Any) -> None:
        self.frames = frames

    def set_epoch(self, epoch: int) -> None:
        self.frames.set_epoch(epoch)

    def __len__(self) -> int:
        return len(self.frames)

    def __getitem__(self, index: int) -> Any:
        number, frame = divmod(int(index), len(self.frames))
        if number == 0:
            return self.frames[frame]
        twin = copy.copy(self.frames)  # shares the frames; its own seed
        twin.seed = self.frames.seed + number * COPY_SEED_STRIDE
        return twin[frame]
