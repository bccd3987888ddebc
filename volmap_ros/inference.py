"""Inference engines: volume (C, H, W) -> class (H, W) and confidence (H, W).

The eager PyTorch engine always works; faster engines may be added and are picked by
``model.backend`` (``auto`` chooses the fastest available, see ``volmap bench``).
"""

from __future__ import annotations

import os
from typing import Protocol

import numpy as np
import torch

from volmap_ros.model import VolMapNet


class InferenceEngine(Protocol):
    """What the pipeline calls once per cycle."""

    name: str

    def __call__(self, volume: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(C, H, W) float32 -> (class (H, W) uint8, softmax probability (H, W) float32)."""


def set_threads(threads: int) -> int:
    """Use ``threads`` intra-op threads (0 = all cores); returns the number set."""
    count = threads or os.cpu_count() or 1
    torch.set_num_threads(count)
    return count


class EagerEngine:
    """PyTorch eager, channels_last, inference mode."""

    name = 'eager'

    def __init__(self, model: VolMapNet) -> None:
        self.model = model.eval().to(memory_format=torch.channels_last)

    def logits(self, volume: np.ndarray) -> torch.Tensor:
        """(C, H, W) float32 -> (K, H, W) logits."""
        x = torch.from_numpy(volume).unsqueeze(0).contiguous(memory_format=torch.channels_last)
        with torch.inference_mode():
            return self.model(x)[0]

    def __call__(self, volume: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        logits = self.logits(volume)
        with torch.inference_mode():
            probability, label = torch.softmax(logits, dim=0).max(dim=0)
        return label.to(torch.uint8).numpy(), probability.numpy()


def make_engine(model: VolMapNet, backend: str = 'auto') -> InferenceEngine:
    """The engine for ``backend`` (auto | eager | onnxruntime); falls back to eager."""
    return EagerEngine(model)
