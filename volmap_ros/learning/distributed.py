"""Training over several processes: the process group, the frame sharding, the global batch.

``volmap train`` runs as one process, or as N under ``torchrun`` (which sets ``RANK``,
``WORLD_SIZE``, ``LOCAL_RANK`` and the rendezvous). :func:`setup` joins the process group (gloo
on CPU, nccl on CUDA) and returns a :class:`DistContext`; with one process nothing is joined.

The data order is one global order per epoch (a permutation of the frames from the seed and the
epoch), cut into global batches of ``batch_size``; each global batch is split into
``world_size`` equal contiguous parts, rank r taking part r (:class:`ShardedBatchSampler`).
When the batch does not divide by the world size (or for the last, short batch of an epoch),
the batch is filled up to a multiple of the world size with the first frames of the epoch's
order, so every rank runs the same number of steps with the same batch size.

With repeat factors (``--balance-frames``, :mod:`volmap_ros.learning.balance`) the epoch's
order holds each frame as often as the stochastic rounding of its factor says, drawn from the
seed and the epoch too (:func:`epoch_order`): the epochs' lengths then vary, each known from
the seed (:func:`epoch_steps`).
"""

from __future__ import annotations

from dataclasses import dataclass
import logging
import math
import os
from typing import Iterator, Sequence

import numpy as np
import torch
import torch.distributed as dist
from torch.utils.data import Sampler

from volmap_ros.errors import VolmapError

LOG = logging.getLogger(__name__)

DEVICES = ('cpu', 'cuda')
"""What ``--device`` takes."""


class DistributedError(VolmapError, RuntimeError):
    """The process group cannot be set up as asked (a device or environment that does not fit)."""


@dataclass(frozen=True)
class DistContext:
    """Where this process stands among the training processes.

    Attributes:
        rank: this process's index, 0 .. world_size - 1 (0 writes checkpoints and logs).
        world_size: number of processes (1: no process group).
        local_rank: index on this machine (the CUDA device it uses).
        device: the torch device the model and batches live on.
    """

    rank: int = 0
    world_size: int = 1
    local_rank: int = 0
    device: str = 'cpu'

    @property
    def is_main(self) -> bool:
        """Whether this process writes the checkpoints, logs and model card."""
        return self.rank == 0

    @property
    def distributed(self) -> bool:
        """Whether a process group is in use."""
        return self.world_size > 1

    def barrier(self) -> None:
        """Wait for every process (nothing with one process)."""
        if self.distributed:
            dist.barrier()

    def all_sum(self, values: Sequence[float]) -> list[float]:
        """Element-wise sum of ``values`` over all processes (float64)."""
        if not self.distributed:
            return [float(v) for v in values]
        tensor = torch.tensor(list(values), dtype=torch.float64, device=self.device)
        dist.all_reduce(tensor, op=dist.ReduceOp.SUM)
        return tensor.cpu().tolist()

    def any_rank(self, flag: bool) -> bool:
        """True on every process if ``flag`` is true on any (to stop all ranks together)."""
        return self.all_sum([1.0 if flag else 0.0])[0] > 0


def env_world() -> tuple[int, int, int]:
    """(rank, world size, local rank) from torchrun's environment; (0, 1, 0) without."""
    try:
        world = int(os.environ.get('WORLD_SIZE', '1'))
        rank = int(os.environ.get('RANK', '0'))
        local = int(os.environ.get('LOCAL_RANK', '0'))
    except ValueError as exc:
        raise DistributedError(f'torchrun environment is not integer: {exc}') from None
    if world < 1 or not 0 <= rank < world:
        raise DistributedError(f'RANK {rank} does not fit WORLD_SIZE {world}')
    return rank, world, local


def setup(device: str = 'cpu') -> DistContext:
    """Join the process group torchrun describes (once; later calls return the same context).

    Args:
        device: ``cpu`` (gloo) or ``cuda`` (nccl, one GPU per process by ``LOCAL_RANK``).
    """
    if device not in DEVICES:
        raise DistributedError(f'device must be one of {", ".join(DEVICES)}, got {device!r}')
    if device == 'cuda' and not torch.cuda.is_available():
        raise DistributedError('--device cuda: no CUDA device is available here')
    rank, world, local = env_world()
    where = f'cuda:{local}' if device == 'cuda' else 'cpu'
    if device == 'cuda':
        if local >= torch.cuda.device_count():
            raise DistributedError(f'LOCAL_RANK {local}: only {torch.cuda.device_count()} '
                                   'CUDA devices here')
        torch.cuda.set_device(local)
    if world > 1 and not dist.is_initialized():
        backend = 'nccl' if device == 'cuda' else 'gloo'
        dist.init_process_group(backend=backend)
    return DistContext(rank, world, local, where)


def teardown() -> None:
    """Leave the process group if one was joined."""
    if dist.is_available() and dist.is_initialized():
        dist.destroy_process_group()


def per_rank_batch(batch_size: int, world_size: int) -> int:
    """The batch each rank runs: ``ceil(batch_size / world_size)``."""
    if batch_size < 1:
        raise DistributedError(f'batch size must be >= 1, got {batch_size}')
    return math.ceil(batch_size / world_size)


def steps_per_epoch(frames: int, batch_size: int) -> int:
    """Global batches per epoch: the last short batch is dropped when there are at least two
    full batches, kept otherwise (as the one-process loader always did)."""
    if frames >= 2 * batch_size:
        return frames // batch_size
    return math.ceil(frames / batch_size)


def epoch_order(frames: int, seed: int, epoch: int,
                repeat_factors: np.ndarray | None = None) -> list[int]:
    """The epoch's order of the frames, from ``seed`` and ``epoch`` only.

    Without ``repeat_factors``: ``torch.randperm`` of the frames, the order of the shuffled
    one-process DataLoader used before this module, so seeds keep their order. With them
    (F,), each >= 1: frame f appears ``floor(r_f)`` times, once more with probability
    ``r_f - floor(r_f)`` (stochastic rounding), copy c as the index ``c * frames + f``
    (:class:`volmap_ros.learning.balance.RepeatedFrames` gives each copy its own augmentation),
    shuffled.
    """
    generator = torch.Generator().manual_seed(seed * 100_003 + epoch)
    # The draw a shuffled DataLoader makes for its workers' base seed, then its sampler's
    # permutation: the order one process had before this sampler.
    torch.empty((), dtype=torch.int64).random_(generator=generator)
    if repeat_factors is None:
        return torch.randperm(frames, generator=generator).tolist()
    factors = torch.as_tensor(np.asarray(repeat_factors, np.float64))
    copies = torch.floor(factors)
    fraction = factors - copies
    if bool((fraction > 0).any()):  # integer factors draw nothing: all 1 is the plain order
        copies = copies + (torch.rand(frames, generator=generator, dtype=torch.float64)
                           < fraction)
    copies = copies.long()
    frame = torch.repeat_interleave(torch.arange(frames), copies)
    # The copy number of each entry: its rank among the entries of its frame.
    starts = torch.cumsum(copies, 0) - copies
    copy = torch.arange(frame.numel()) - torch.repeat_interleave(starts, copies)
    entries = copy * frames + frame
    return entries[torch.randperm(entries.numel(), generator=generator)].tolist()


def epoch_steps(frames: int, batch_size: int, seed: int, epoch: int,
                repeat_factors: np.ndarray | None = None) -> int:
    """Global batches of epoch ``epoch`` (:func:`steps_per_epoch` of its order's length)."""
    if repeat_factors is None:
        return steps_per_epoch(frames, batch_size)
    return steps_per_epoch(len(epoch_order(frames, seed, epoch, repeat_factors)), batch_size)


class ShardedBatchSampler(Sampler[list[int]]):
    """This rank's part of each global batch of one epoch, from step ``start_step`` on.

    The epoch's order is :func:`epoch_order` (``torch.randperm`` of the frames with a generator
    seeded from ``seed`` and ``epoch`` only; with ``repeat_factors``, repeated frames), so every
    rank computes the same order and a resumed run the same batches.
    """

    def __init__(self, frames: int, batch_size: int, seed: int, epoch: int,
                 rank: int = 0, world_size: int = 1, start_step: int = 0,
                 repeat_factors: np.ndarray | None = None) -> None:
        if frames < 1:
            raise DistributedError(f'no frames to sample from (got {frames})')
        self.frames = frames
        self.batch_size = batch_size
        self.rank = rank
        self.world_size = world_size
        self.part = per_rank_batch(batch_size, world_size)
        self.order = epoch_order(frames, seed, epoch, repeat_factors)
        self.steps = steps_per_epoch(len(self.order), batch_size)
        if not 0 <= start_step <= self.steps:
            raise DistributedError(f'start step {start_step} outside the epoch of '
                                   f'{self.steps} steps')
        self.start_step = start_step

    def global_batch(self, step: int) -> list[int]:
        """The frames of global batch ``step``, filled up to ``world_size`` equal parts."""
        batch = self.order[step * self.batch_size:(step + 1) * self.batch_size]
        need = self.part * self.world_size - len(batch)
        if need > 0 and self.world_size > 1:
            batch = batch + [self.order[i % len(self.order)] for i in range(need)]
        return batch

    def __iter__(self) -> Iterator[list[int]]:
        for step in range(self.start_step, self.steps):
            batch = self.global_batch(step)
            if self.world_size == 1:
                yield batch
            else:
                yield batch[self.rank * self.part:(self.rank + 1) * self.part]

    def __len__(self) -> int:
        return self.steps - self.start_step

    def describe(self) -> str:
        """Which part of a global batch each rank takes, for the start-of-run log."""
        parts = ', '.join(f'rank {r}: frames {r * self.part}-{(r + 1) * self.part - 1}'
                          for r in range(self.world_size))
        filled = self.part * self.world_size
        note = (f'; batch {self.batch_size} does not divide by {self.world_size}: filled to '
                f'{filled} with frames from the start of the epoch' if filled != self.batch_size
                else '')
        return (f'world size {self.world_size}, {parts} of each shuffled global batch of '
                f'{self.batch_size} ({self.part} per rank){note}')
