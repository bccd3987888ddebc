"""A tiny peer network for the tests of the peer plumbing: a bird's-eye-view grid of the fused
points and two 1 x 1 convolutions (with an ``extra`` input, the occupancy, to exercise that)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
from torch import nn

from volmap_ros.peers import PEERS
from volmap_ros.peers.base import PeerNet, Projected


@dataclass(frozen=True)
class TinyBevConfig:
    rows: int = 8
    cols: int = 8
    extent_m: tuple[float, float] = (40.0, 40.0)
    hidden: int = 4
    num_classes: int = 6
    in_channels: int = 3

    @classmethod
    def for_rig(cls, config) -> 'TinyBevConfig':
        return cls(num_classes=len(config.class_names))


class TinyBev(PeerNet):
    KIND = 'tinybev'
    CONFIG_CLASS = TinyBevConfig

    def __init__(self, config: TinyBevConfig) -> None:
        super().__init__(config)
        self.net = nn.Sequential(nn.Conv2d(config.in_channels, config.hidden, 1, bias=False),
                                 nn.BatchNorm2d(config.hidden), nn.ReLU(),
                                 nn.Conv2d(config.hidden, config.num_classes, 1))

    def project(self, points, rng=None) -> Projected:
        c = self.config
        half = np.asarray(c.extent_m, np.float32) / 2
        cell = (points.xyz[:, :2] + half) / (2 * half) * np.array([c.rows, c.cols])
        rc = np.floor(cell).astype(np.int64)
        inside = ((rc >= 0) & (rc < [c.rows, c.cols])).all(axis=1)
        index = np.where(inside, rc[:, 0] * c.cols + rc[:, 1], -1)
        inputs = np.zeros((c.in_channels, c.rows * c.cols), np.float32)
        keep = index >= 0
        np.add.at(inputs[0], index[keep], 1.0)
        np.maximum.at(inputs[1], index[keep], points.xyz[keep, 2])
        np.add.at(inputs[2], index[keep], points.intensity[keep])
        occupied = (inputs[0] > 0).astype(np.float32)
        inputs[2] /= np.maximum(inputs[0], 1)
        inputs[0] = np.log1p(inputs[0])
        shape = (c.in_channels, c.rows, c.cols)
        return Projected(inputs.reshape(shape), index,
                         {'occupied': occupied.reshape(1, c.rows, c.cols)})

    def forward(self, inputs: torch.Tensor, occupied: torch.Tensor) -> torch.Tensor:
        logits = self.net(inputs) * occupied
        return logits.flatten(2)


def register() -> None:
    """Put TinyBev into the registry (idempotent)."""
    if 'tinybev' not in PEERS:
        PEERS.register(TinyBev)
