"""Training of VolMapNet (``volmap train``) on simulated drives, bags, KITTI or labelled bags.

The paper's recipe is the default: SGD (momentum 0.9), learning rate 1e-4, batch 16, weighted
cross-entropy with ENet class weights computed from the training set's labelled cells, the loss
taken over labelled (occupied) cells only. ``--optimizer adam`` is the faster alternative. Frames
are augmented before encoding (rotation about z, mirror y -> -y, intensity jitter, dropping
sensors), so the ground truth moves with the points.

Each epoch ends with a checkpoint ``last.pt`` (weights, optimizer, schedule, history: what
``--resume`` needs) and, when the validation IoU improves, ``best.pt`` and ``model.pt`` (weights
with config, class names and rig only: what the package ships); ``--checkpoint-every K`` adds
one every K steps and SIGTERM / SIGINT one at the step in flight, holding the sampler position
and the RNG states, so that ``--resume`` continues bit for bit. Under ``torchrun`` the same
loop runs DistributedDataParallel, each rank on its part of every global batch
(:mod:`volmap_ros.learning.distributed`); rank 0 alone writes. Every checkpoint's
``extra['training']`` records the training samples its weights have seen (``samples_seen``,
those of the ``--init`` chain included: :func:`samples_record`; read back by
:class:`SamplesSeen`): model.pt up to the end of the chosen epoch, last.pt up to where it
stopped, the global count under torchrun.

:func:`train` is a few named steps: :func:`set_up` (seeds, network, class weights, dataset,
optimiser), :func:`resume_state` (a ``last.pt`` back into a :class:`RunState`, the run's
position and history), :func:`run_epoch` (:func:`train_one_epoch` with the mid-epoch
checkpoints), :func:`select_and_save` (validation, best epoch, checkpoints) and :func:`finish`.
The frames come from :mod:`volmap_ros.data.run_frames`. Example, the shipped cocoon model::

    volmap train --preset cocoon --data sim:1000-1399:10 --val sim:5000-5019:5 \\
        --optimizer adam --lr 2e-3 --epochs 24 --output runs/cocoon
"""

from __future__ import annotations

import copy
import dataclasses
from dataclasses import asdict, dataclass, field
from functools import partial
import json
import logging
import math
import os
from pathlib import Path
import random
import signal
import sys
import time
from typing import Any, Callable, Mapping, Sequence

import numpy as np
import torch
import torch.nn.functional as F  # noqa: N812
from torch.utils.data import DataLoader

from volmap_ros.atomic import replacing
from volmap_ros.config import config_to_dict, VolMapConfig
from volmap_ros.data.augment import Augmentation
from volmap_ros.data.dataset import (class_cell_counts, class_point_counts, collate_points,
                                     PeerDataset, PointDataset, position_class_counts,
                                     VolumeDataset)
from volmap_ros.data.frames import LabelledFrame
from volmap_ros.data.paste import make_paste, PasteOptions
from volmap_ros.errors import VolmapError
from volmap_ros.learning.balance import frame_balance, FrameBalance, RepeatedFrames
from volmap_ros.learning.distill import Distillation, make_distillation
from volmap_ros.learning.distributed import (DistContext, epoch_steps, setup,
                                             ShardedBatchSampler)
from volmap_ros.learning.evaluation import evaluate_model
from volmap_ros.learning.losses import (class_weights as loss_class_weights, describe_loss,
                                        global_weighted_mean, make_criterion, StepLoss)
from volmap_ros.metrics import ConfusionMatrix, enet_class_weights, weighted_cross_entropy
from volmap_ros.model import (checkpoint_kind, load_checkpoint, network_section, save_checkpoint,
                              VARIANT_FIELDS, variant_fields, VolMapNet, VolMapNetConfig)
from volmap_ros.peers import make_peer, MODEL_KINDS, PeerError, PeerNet, PEERS
from volmap_ros.volume import UNLABELLED

LOG = logging.getLogger(__name__)


class TrainingError(VolmapError, RuntimeError):
    """Training cannot start or go on (no frames, a checkpoint that does not fit)."""


@dataclass
class TrainOptions:
    """Hyperparameters and bookkeeping of one training run.

    ``batch_size`` is the global batch (split over the ranks under torchrun); ``device`` cpu or
    cuda; ``checkpoint_every`` K: a resumable ``last.pt`` every K optimiser steps (0: at the
    end of each epoch only), ``checkpoint_minutes`` M: one at the first step after M minutes
    since the last (0: none; slow networks, e.g. PointNet++); ``trace`` a folder for each
    rank's frames and gradient checksums (tests, debugging); ``model`` the network (volmap,
    or a peer of :data:`volmap_ros.peers.PEERS`), ``peer`` overrides of the peer's preset config
    (``widths`` is VolMapNet's). For rare classes (:mod:`.losses`, :mod:`.balance`; the
    defaults train as before): ``loss`` ce, focal, lovasz or ce+lovasz, ``focal_gamma``,
    ``class_weights`` enet, sqrt-inverse or none, ``class_weight_cap`` (0: none),
    ``balance_frames`` T of repeat-factor sampling (0: off); ``point_head`` a VolMapNet with a
    point head trained ``joint`` (all weights, the cell loss plus ``point_loss_weight`` x the
    point loss) or ``frozen`` (the ``init`` weights fixed, BatchNorm statistics too: the head
    alone on the point loss), '' none; ``point_hidden`` its hidden width; ``net`` VolMapNet's
    variant fields (:data:`volmap_ros.model.VARIANT_FIELDS`; empty: today's network);
    ``distill`` a VolMapNet checkpoint to learn from as well as the labels (:mod:`.distill`;
    '' none), ``distill_weight`` its term's weight, ``distill_temperature`` its T.
    """

    epochs: int = 20
    batch_size: int = 16
    optimizer: str = 'sgd'
    lr: float = 1e-4
    momentum: float = 0.9
    weight_decay: float = 1e-4
    schedule: str = 'cosine'
    widths: tuple[int, ...] = VolMapNetConfig.widths
    seed: int = 0
    loader_workers: int = 0
    threads: int = 0
    augmentation: Augmentation = field(default_factory=Augmentation)
    paste: PasteOptions = field(default_factory=PasteOptions)
    output: str = 'runs/train'
    resume: str = ''
    init: str = ''
    max_minutes: float = 0.0
    stop_after: int = 0
    progress: bool = True
    device: str = 'cpu'
    checkpoint_every: int = 0
    checkpoint_minutes: float = 0.0
    trace: str = ''
    select: str = 'objects'
    model: str = 'volmap'
    peer: dict[str, Any] = field(default_factory=dict)
    loss: str = 'ce'
    focal_gamma: float = 2.0
    class_weights: str = 'enet'
    class_weight_cap: float = 0.0
    balance_frames: float = 0.0
    point_head: str = ''
    point_loss_weight: float = 1.0
    point_hidden: int = 16
    net: dict[str, Any] = field(default_factory=dict)
    distill: str = ''
    distill_weight: float = 1.0
    distill_temperature: float = 2.0

    def to_dict(self) -> dict[str, Any]:
        data = asdict(self)
        data['widths'] = list(self.widths)
        return data


@dataclass
class TrainResult:
    """What a run produced: the model (best on validation, else last) and its history."""

    model: torch.nn.Module
    history: list[dict[str, Any]]
    best_path: Path | None
    last_path: Path
    export_path: Path
    elapsed_s: float
    interrupted: str = ''


# --------------------------------------------------------------------------- building blocks

POINT_HEAD_MODES = ('joint', 'frozen')
"""``--point-head``: train the point head with the network, or alone on fixed weights."""


def make_model(config: VolMapConfig, widths: Sequence[int], point_hidden: int = 0,
               variant: dict[str, Any] | None = None) -> VolMapNet:
    """A fresh VolMapNet for the rig's channels and classes (with a point head of
    ``point_hidden`` units where that is > 0; ``variant``: its variant fields)."""
    from volmap_ros.point_head import POINT_FEATURES

    net = VolMapNetConfig(in_channels=config.grid.channels, num_classes=len(config.class_names),
                          widths=tuple(int(w) for w in widths), point_hidden=int(point_hidden),
                          point_features=len(POINT_FEATURES) if point_hidden else 0,
                          **(variant or {}))
    return VolMapNet(net).to(memory_format=torch.channels_last)


def make_network(config: VolMapConfig, options: TrainOptions) -> torch.nn.Module:
    """A fresh network of ``options.model``: VolMapNet of ``options.widths``, or the peer's
    preset config for the rig with ``options.peer`` replaced."""
    if options.point_head and (options.model != 'volmap'
                               or options.point_head not in POINT_HEAD_MODES):
        raise TrainingError(f'--point-head must be one of {", ".join(POINT_HEAD_MODES)} and '
                            f'is for VolMapNet (got {options.point_head!r} with --model '
                            f'{options.model})')
    if options.model == 'volmap':
        return make_model(config, options.widths,
                          options.point_hidden if options.point_head else 0, options.net)
    if options.model not in PEERS:
        raise TrainingError(f'model must be one of {", ".join(MODEL_KINDS)}, got '
                            f'{options.model!r}')
    try:
        return make_peer(options.model, config, **options.peer)
    except PeerError as exc:
        raise TrainingError(str(exc)) from None


def network_class_weights(frames: Sequence[LabelledFrame], config: VolMapConfig,
                          network: torch.nn.Module) -> tuple[np.ndarray, np.ndarray]:
    """The ENet class weights of the loss from the training frames, counted where this network
    is scored: VolMapNet's labelled cells in the ROI, a peer's labelled output positions;
    -> counts (K,), weights (K,)."""
    if isinstance(network, PeerNet):
        counts = position_class_counts(frames, network)
        if counts.sum() == 0:
            raise TrainingError(f'the training frames give {network.KIND} no labelled position')
    else:
        counts = class_cell_counts(frames, config)
        if counts.sum() == 0:
            raise TrainingError('the training frames have no labelled cell in the ROI')
    return counts, enet_class_weights(counts)


def network_frame_counts(frames: Sequence[LabelledFrame], config: VolMapConfig,
                         network: torch.nn.Module) -> np.ndarray:
    """Labelled cells (a peer: output positions) per class of each frame, counted where
    :func:`network_class_weights` counts them, for ``--balance-frames``; -> (F, K)."""
    if isinstance(network, PeerNet):
        return np.stack([position_class_counts([frame], network) for frame in frames])
    return np.stack([class_cell_counts([frame], config) for frame in frames])


def make_optimizer(model: torch.nn.Module, options: TrainOptions) -> torch.optim.Optimizer:
    """The optimiser over the weights that train (all but a frozen backbone's)."""
    parameters = [p for p in model.parameters() if p.requires_grad]
    if options.optimizer == 'sgd':
        return torch.optim.SGD(parameters, lr=options.lr, momentum=options.momentum,
                               weight_decay=options.weight_decay)
    if options.optimizer == 'adam':
        return torch.optim.AdamW(parameters, lr=options.lr,
                                 weight_decay=options.weight_decay)
    raise TrainingError(f'optimizer must be sgd or adam, got {options.optimizer!r}')


def make_scheduler(optimizer: torch.optim.Optimizer, options: TrainOptions, total_steps: int
                   ) -> torch.optim.lr_scheduler.LRScheduler | None:
    """Per-step schedule: cosine to 1 % of the rate, step (x0.1 at 60 % and 85 %), constant."""
    if options.schedule == 'cosine':
        return torch.optim.lr_scheduler.CosineAnnealingLR(optimizer, T_max=max(total_steps, 1),
                                                          eta_min=options.lr * 0.01)
    if options.schedule == 'step':
        milestones = [int(total_steps * 0.6), int(total_steps * 0.85)]
        return torch.optim.lr_scheduler.MultiStepLR(optimizer, milestones, gamma=0.1)
    if options.schedule == 'constant':
        return None
    raise TrainingError(f'schedule must be cosine, step or constant, got {options.schedule!r}')


def make_loader(dataset: VolumeDataset, options: TrainOptions, epoch: int,
                context: DistContext = DistContext(), start_step: int = 0,
                balance: FrameBalance | None = None) -> DataLoader:
    """This rank's batches of an epoch from ``start_step`` on; the order depends on the seed
    and the epoch only (resumable), the split on the rank (see :mod:`.distributed`), the
    repeats on ``balance`` (``--balance-frames``)."""
    dataset.set_epoch(epoch)
    sampler = ShardedBatchSampler(len(dataset), options.batch_size, options.seed, epoch,
                                  context.rank, context.world_size, start_step,
                                  balance.frame_factors if balance is not None else None)
    extra = {'collate_fn': collate_points} if isinstance(dataset, PointDataset) else {}
    # The loader's own generator: each iterator draws its workers' base seed from it, not from
    # the global torch RNG, which a mid-epoch last.pt saves after the iterator's draw (a
    # resumed epoch would draw once more, and shift the dropout masks of its steps).
    generator = torch.Generator().manual_seed(
        int(np.random.SeedSequence((options.seed, epoch)).generate_state(1)[0]))
    return DataLoader(dataset, batch_sampler=sampler, num_workers=options.loader_workers,
                      pin_memory=context.device != 'cpu', generator=generator, **extra)


@dataclass
class PointLoss:
    """The point head's loss: ENet ``weights`` (K,) from the training frames' labelled ROI
    points, ``scale`` (``--point-loss-weight``), ``frozen``: the cell loss is left out (the
    backbone does not train)."""

    weights: torch.Tensor
    scale: float
    frozen: bool

    def combine(self, cell_loss: torch.Tensor, cell_shown: float, point_logits: torch.Tensor,
                labels: torch.Tensor) -> tuple[torch.Tensor, float]:
        """(loss to back-propagate, loss for the log) of a batch with its points."""
        if labels.numel():
            point = F.cross_entropy(point_logits, labels, weight=self.weights.to(
                point_logits.device))
        else:
            point = point_logits.sum() * 0.0
        point = point * self.scale
        if self.frozen:
            return point, float(point.detach())
        return cell_loss + point, cell_shown + float(point.detach())


@dataclass
class EpochProgress:
    """The running figures of the epoch in progress (kept in a mid-epoch checkpoint)."""

    num_classes: int
    losses: list[float] = field(default_factory=list)
    samples: int = 0
    seconds: float = 0.0
    confusion: ConfusionMatrix | None = None

    def __post_init__(self) -> None:
        if self.confusion is None:
            self.confusion = ConfusionMatrix(self.num_classes)

    def to_dict(self) -> dict[str, Any]:
        """Plain lists and numbers (loadable with ``weights_only=True``)."""
        return {'losses': list(self.losses), 'samples': self.samples, 'seconds': self.seconds,
                'confusion': self.confusion.matrix.tolist()}

    @classmethod
    def from_dict(cls, num_classes: int, data: dict[str, Any]) -> 'EpochProgress':
        """The inverse of :meth:`to_dict` (an empty dict: a fresh epoch)."""
        progress = cls(num_classes, [float(v) for v in data.get('losses', [])],
                       int(data.get('samples', 0)), float(data.get('seconds', 0.0)))
        if data.get('confusion'):
            progress.confusion.matrix = np.asarray(data['confusion'], np.int64)
        return progress


StepHook = Callable[[int, EpochProgress], bool]
"""Called after each optimiser step with the number of steps done in the epoch and the running
figures; returns True to stop the epoch there (a signal)."""


def _step_loss(logits: torch.Tensor, target: torch.Tensor, class_weights: torch.Tensor,
               context: DistContext) -> tuple[torch.Tensor, float]:
    """The loss to back-propagate and the loss of the global batch (for the log).

    Under DDP each rank's loss is its weighted sum over the global batch's weight sum, times the
    world size: DDP's gradient mean is then the gradient of the global batch's weighted mean,
    as one process would compute it on the whole batch.
    """
    if not context.distributed:
        loss = weighted_cross_entropy(logits, target, class_weights)
        return loss, float(loss.detach())
    labelled = target != UNLABELLED
    total = F.cross_entropy(logits, target, weight=class_weights, ignore_index=UNLABELLED,
                            reduction='sum')
    return global_weighted_mean(total, float(class_weights[target[labelled]].sum()), context,
                                logits)


def grad_checksum(model: torch.nn.Module) -> list[float]:
    """(sum, sum of squares) of all gradients in float64: equal on all ranks after a DDP step."""
    grads = [p.grad.detach().double().reshape(-1) for p in model.parameters()
             if p.grad is not None]
    flat = torch.cat(grads) if grads else torch.zeros(1, dtype=torch.float64)
    return [float(flat.sum()), float((flat * flat).sum())]


def _batch_on(device: torch.device, batch: Sequence[Any]
              ) -> tuple[torch.Tensor, torch.Tensor, dict[str, torch.Tensor]]:
    """A loader batch on the device: volume (N, C, H, W) or a peer's input, target, and a
    peer's further inputs by name (empty for VolMapNet)."""
    volume = batch[0].to(device, non_blocking=True)
    if volume.dim() == 4:
        volume = volume.contiguous(memory_format=torch.channels_last)  # the network's layout
    target = batch[1].to(device, non_blocking=True)
    extra = ({name: value.to(device, non_blocking=True) for name, value in batch[2].items()}
             if len(batch) > 2 else {})
    return volume, target, extra


def _bar_figures(confusion: ConfusionMatrix, losses: Sequence[float],
                 class_names: Sequence[str], optimizer: torch.optim.Optimizer
                 ) -> dict[str, str]:
    """The progress bar's figures: the loss of the last 20 steps, the training cells' mIoU over
    the object classes and the IoU of car and truck (where the rig has them), the rate."""
    iou = confusion.iou()
    figures = {'loss': f'{np.mean(losses[-20:]):.3f}',
               'mIoU': f'{100 * confusion.miou(range(1, len(class_names))):.1f}'}
    for name in ('car', 'truck'):
        if name in class_names:
            figures[name] = f'{100 * np.nan_to_num(iou[class_names.index(name)]):.1f}'
    figures['lr'] = f'{optimizer.param_groups[0]["lr"]:.1e}'
    return figures


def train_one_epoch(model: torch.nn.Module, loader: DataLoader, optimizer: torch.optim.Optimizer,
                    scheduler: torch.optim.lr_scheduler.LRScheduler | None,
                    class_weights: torch.Tensor, epoch: int, class_names: Sequence[str],
                    progress: bool = True, context: DistContext = DistContext(),
                    state: EpochProgress | None = None, start_step: int = 0,
                    after_step: StepHook | None = None, trace: list | None = None,
                    criterion: StepLoss | None = None,
                    point_loss: PointLoss | None = None,
                    distillation: Distillation | None = None) -> tuple[dict[str, Any], bool]:
    """One pass over the loader (from ``start_step``); -> (mean loss, cell-level IoU and the
    throughput; whether ``after_step`` stopped the epoch early). ``criterion``: the step's
    loss (:func:`.losses.make_criterion`; None: the weighted cross-entropy).

    The progress bar shows the running loss and the running IoU on the training cells
    (augmented, before back-projection) of car, truck and the mean over object classes; under
    DDP the loss is the global batch's, the IoU this rank's cells. Throughput counts the global
    batch (all ranks). With ``point_loss`` the batches carry points (:func:`collate_points`)
    and the loss is :meth:`PointLoss.combine`'s; ``distillation`` adds its term to the cell
    loss (:meth:`.distill.Distillation.combine`).
    """
    model.train()
    state = state or EpochProgress(len(class_names))
    confusion = state.confusion
    losses = state.losses
    start = time.perf_counter() - state.seconds  # a resumed epoch's clock goes on
    iterator = loader
    bar = None
    if progress:
        from volmap_ros.progress import progress_bar
        bar = progress_bar(loader, desc=f'epoch {epoch}', unit='batch', leave=False)
        iterator = bar
    stopped = False
    device = torch.device(context.device)
    for step, batch in enumerate(iterator, start=start_step):
        volume, target, extra = _batch_on(device, batch)
        point_labels = extra.pop('point_labels', None)
        logits = model(volume, **extra)
        if point_labels is not None:
            logits, point_logits = logits
        loss, shown = (criterion or _step_loss)(logits, target, class_weights, context)
        if distillation is not None:
            loss, shown = distillation.combine(loss, shown, volume, logits, target,
                                               class_weights)
        if point_labels is not None and point_loss is not None:
            loss, shown = point_loss.combine(loss, shown, point_logits, point_labels)
        optimizer.zero_grad(set_to_none=True)
        loss.backward()
        if trace is not None:
            trace.append({'epoch': epoch, 'step': step, 'grad': grad_checksum(model)})
        optimizer.step()
        if scheduler is not None:
            scheduler.step()  # per step: the schedule does not depend on the epoch length
        losses.append(shown)
        state.samples += volume.shape[0] * context.world_size
        labelled = target != UNLABELLED
        with torch.no_grad():
            prediction = logits.argmax(dim=1)
        confusion.update(target[labelled].cpu().numpy(), prediction[labelled].cpu().numpy())
        if bar is not None and (step % 5 == 0 or step == start_step + len(loader) - 1):
            bar.set_postfix(_bar_figures(confusion, losses, class_names, optimizer))
        state.seconds = time.perf_counter() - start
        if after_step is not None and after_step(step + 1, state):
            stopped = True
            break
    if bar is not None:
        bar.close()
    elapsed = time.perf_counter() - start
    iou = confusion.iou()
    return {
        'loss': float(np.mean(losses)) if losses else float('nan'),
        'train_cell_iou': {name: _plain(v) for name, v in zip(class_names, iou)},
        'train_cell_miou_objects': _plain(confusion.miou(range(1, len(class_names)))),
        'samples': state.samples,
        'samples_per_s': state.samples / elapsed if elapsed > 0 else 0.0,
        'epoch_s': elapsed,
        'lr': optimizer.param_groups[0]['lr'],
    }, stopped


def validate(model: torch.nn.Module, frames: Sequence[LabelledFrame], config: VolMapConfig
             ) -> dict[str, Any]:
    """Point-level IoU on the validation frames through the pipeline (eager engine, on CPU).

    The network's own output is scored (``model.ground_filter`` off): the epoch is chosen on
    what training changes, not on the fixed post-process.
    """
    config = dataclasses.replace(config, model=dataclasses.replace(config.model,
                                                                   ground_filter=0.0))
    on_cpu = next(model.parameters()).device.type == 'cpu'
    net = model if on_cpu else copy.deepcopy(model).cpu()
    net.eval()
    evaluation = evaluate_model(net, config, frames, backend='eager')[config.sensor_names]
    model.train()
    result = evaluation.to_dict(config.class_names)
    truth = evaluation.confusion.matrix.sum(axis=1)
    present = [c for c in range(1, len(config.class_names)) if truth[c] > 0]
    return {'val_iou': result['iou'], 'val_miou_objects': result['miou_objects'],
            'val_miou_present': (_plain(evaluation.confusion.miou(present)) if present
                                 else None),
            'val_points': result['points']}


def _plain(value: float) -> float | None:
    return None if math.isnan(value) else float(value)


def git_commit() -> str:
    """The commit of the package's checkout ('' when it is not one, or git is missing)."""
    import subprocess
    here = Path(__file__).resolve().parent
    try:
        done = subprocess.run(['git', '-C', str(here), 'rev-parse', 'HEAD'], capture_output=True,
                              text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return ''
    if done.returncode != 0:
        return ''
    dirty = subprocess.run(['git', '-C', str(here), 'status', '--porcelain', '-uno'],
                           capture_output=True, text=True, timeout=10)
    suffix = '-dirty' if dirty.returncode == 0 and dirty.stdout.strip() else ''
    return done.stdout.strip() + suffix


def provenance(world_size: int = 1) -> dict[str, Any]:
    """What produced a checkpoint: package, torch and git commit, the command, the world."""
    from volmap_ros import __version__
    return {'package': 'volmap_ros', 'version': __version__, 'git_commit': git_commit(),
            'torch': str(torch.__version__), 'python': sys.version.split()[0],
            'command': ' '.join(sys.argv) if sys.argv else '', 'world_size': world_size}


def training_summary(options: TrainOptions, sources: dict[str, Any], counts: np.ndarray,
                     weights: np.ndarray, history: list[dict[str, Any]], elapsed: float,
                     origin: dict[str, Any] | None = None,
                     samples: dict[str, Any] | None = None) -> dict[str, Any]:
    """What the model card needs, stored in the checkpoint's ``extra['training']``;
    ``samples``: the budget of :func:`samples_record`."""
    origin = origin or provenance()
    return {
        **(samples or {}),
        'options': options.to_dict(),
        'sources': sources,
        'class_cell_counts': counts.tolist(),
        'class_weights': [float(w) for w in weights],
        'epochs_done': len(history),
        'elapsed_s': elapsed,
        'last': history[-1] if history else {},
        'command': origin['command'],
        'torch': origin['torch'],
        'version': origin['version'],
        'git_commit': origin['git_commit'],
        'python': origin['python'],
        'world_size': origin['world_size'],
    }


# --------------------------------------------------------------------------- RNG and signals

def rng_state() -> dict[str, Any]:
    """The torch, numpy and python global RNG states as tensors and lists (loadable with
    ``torch.load(weights_only=True)``)."""
    kind, key, pos, has_gauss, cached = np.random.get_state()
    version, internal, gauss = random.getstate()
    state: dict[str, Any] = {
        'torch': torch.get_rng_state(),
        'numpy': {'kind': str(kind), 'key': torch.from_numpy(key.astype(np.int64)),
                  'pos': int(pos), 'has_gauss': int(has_gauss), 'cached': float(cached)},
        'python': {'version': int(version), 'state': list(internal), 'gauss': gauss},
    }
    if torch.cuda.is_available() and torch.cuda.is_initialized():
        state['cuda'] = torch.cuda.get_rng_state_all()
    return state


def set_rng_state(state: dict[str, Any]) -> None:
    """Restore what :func:`rng_state` saved."""
    torch.set_rng_state(state['torch'])
    numpy = state['numpy']
    np.random.set_state((numpy['kind'], numpy['key'].numpy().astype(np.uint32), numpy['pos'],
                         numpy['has_gauss'], numpy['cached']))
    python = state['python']
    random.setstate((python['version'], tuple(python['state']), python['gauss']))
    if state.get('cuda') and torch.cuda.is_available():
        torch.cuda.set_rng_state_all(state['cuda'])


class StopRequest:
    """SIGTERM / SIGINT set a flag (the loop checkpoints and stops after the step in flight);
    the previous handlers come back on exit."""

    SIGNALS = (signal.SIGTERM, signal.SIGINT)

    def __init__(self) -> None:
        self.signal: int | None = None
        self._saved: dict[int, Any] = {}

    def _handle(self, signum: int, _frame: Any) -> None:
        self.signal = signum

    def __enter__(self) -> 'StopRequest':
        import threading
        if threading.current_thread() is threading.main_thread():
            for signum in self.SIGNALS:
                self._saved[signum] = signal.signal(signum, self._handle)
        return self

    def __exit__(self, *_exc: Any) -> None:
        for signum, handler in self._saved.items():
            signal.signal(signum, handler)
        self._saved.clear()

    @property
    def name(self) -> str:
        """The signal's name (SIGTERM, SIGINT), '' before one came."""
        return signal.Signals(self.signal).name if self.signal is not None else ''


# --------------------------------------------------------------------------- the run

@dataclass
class Run:
    """The parts of one training run, built by :func:`set_up` and fixed while it runs.

    ``network`` is the bare network (what the checkpoints hold), ``model`` what the steps call:
    the network or, under torchrun, its DistributedDataParallel wrapper (:func:`distribute`);
    ``counts`` and ``weights`` the training frames' class counts and ENet class weights (K,),
    which a resume replaces with the saved ones; ``steps`` the optimiser steps per epoch (with
    ``balance``, the repeat factors of ``--balance-frames``, those of epoch 0: the epochs'
    lengths vary, :meth:`steps_of`); ``trace`` the records of ``--trace`` (None without it);
    ``progress`` whether this rank shows the progress bar (rank 0 alone); ``init_record`` the
    ``--init`` checkpoint and its samples seen (:func:`init_record`; empty without ``--init``);
    ``distillation`` the ``--distill`` teacher (None without it).
    """

    config: VolMapConfig
    options: TrainOptions
    context: DistContext
    sources: dict[str, Any]
    network: torch.nn.Module
    dataset: VolumeDataset | PeerDataset
    steps: int
    optimizer: torch.optim.Optimizer
    scheduler: torch.optim.lr_scheduler.LRScheduler | None
    counts: np.ndarray
    weights: np.ndarray
    origin: dict[str, Any]
    balance: FrameBalance | None = None
    point_loss: PointLoss | None = None
    distillation: Distillation | None = None
    init_record: dict[str, Any] = field(default_factory=dict)
    model: torch.nn.Module = field(init=False)
    trace: list[dict[str, Any]] | None = field(init=False)
    progress: bool = field(init=False)
    last_path: Path = field(init=False)
    best_path: Path = field(init=False)
    export_path: Path = field(init=False)
    saved_at: float = field(init=False)
    """time.monotonic() of the last checkpoint (or of the start): ``checkpoint_minutes``."""

    def __post_init__(self) -> None:
        self.saved_at = time.monotonic()
        self.model = self.network
        self.trace = [] if self.options.trace else None
        self.progress = self.options.progress and self.context.is_main
        self.last_path, self.best_path, self.export_path = checkpoint_paths(self.options.output)

    def steps_of(self, epoch: int) -> int:
        """Optimiser steps of epoch ``epoch``: ``steps``, unless ``balance`` varies them."""
        if self.balance is None:
            return self.steps
        return epoch_steps(len(self.dataset), self.options.batch_size, self.options.seed, epoch,
                           self.balance.frame_factors)

    def steps_before(self, epoch: int) -> int:
        """Optimiser steps of the epochs before ``epoch`` (the run's step count at its start)."""
        if self.balance is None:
            return epoch * self.steps
        return sum(self.steps_of(e) for e in range(epoch))


def checkpoint_paths(output: str | os.PathLike) -> tuple[Path, Path, Path]:
    """``last.pt``, ``best.pt`` and ``model.pt`` of the folder ``output``: the checkpoints a run
    writes there."""
    output = Path(output)
    return output / 'last.pt', output / 'best.pt', output / 'model.pt'


@dataclass
class RunState:
    """Where a run stands: what ``last.pt`` saves and ``--resume`` restores.

    Attributes:
        counts: labelled cells (a peer: output positions) per class, (K,).
        weights: their ENet class weights, (K,): the loss's.
        history: the figures of each completed epoch.
        epoch: the epoch in flight.
        step: optimiser steps done in it (the run's ``steps`` once it is complete).
        epoch_progress: its running figures: those a run resumes mid-epoch with, then
            after each step the step's (a model.pt of an unfinished epoch counts them).
        best_metric: the selection key of the best epoch so far (see :func:`select_and_save`).
        elapsed_before: seconds spent in the sessions before this one.
        samples_done: training samples of the completed epochs, every session's (global under
            torchrun; :func:`samples_before` on a resume); None where unknown.
        started: ``time.perf_counter()`` when this session's first epoch began.
        interrupted: the signal (SIGTERM, SIGINT) that stopped the run, '' while none came.
    """

    counts: np.ndarray
    weights: np.ndarray
    history: list[dict[str, Any]] = field(default_factory=list)
    epoch: int = 0
    step: int = 0
    epoch_progress: EpochProgress | None = None
    best_metric: list[float] = field(default_factory=lambda: [-1.0, -math.inf])
    elapsed_before: float = 0.0
    samples_done: int | None = 0
    started: float = field(default_factory=time.perf_counter)
    interrupted: str = ''

    def elapsed_s(self) -> float:
        """Training seconds of the whole run, the earlier sessions included."""
        return self.elapsed_before + time.perf_counter() - self.started


def set_up(config: VolMapConfig, train_frames: Sequence[LabelledFrame], options: TrainOptions,
           sources: dict[str, Any], context: DistContext) -> Run:
    """The run's parts: threads and seeds, the output folder, the network (from ``--init``
    weights unless it resumes) on its device, its class weights and dataset, the optimiser and
    the schedule."""
    from volmap_ros.inference import set_threads
    set_threads(options.threads)
    # One seed for the initial weights and every global RNG: the same options, the same run.
    torch.manual_seed(options.seed)
    np.random.seed(options.seed)
    random.seed(options.seed)
    if context.is_main:
        Path(options.output).mkdir(parents=True, exist_ok=True)
    origin = provenance(context.world_size)
    network = make_network(config, options)
    distillation = _distillation(config, options, context)
    if options.point_head == 'frozen' and not options.init:
        raise TrainingError('--point-head frozen trains the head alone on fixed weights: name '
                            'them with --init')
    fresh_head = getattr(network, 'point_head', None) is not None
    start = {}
    if options.init and not options.resume:
        init_checkpoint = load_checkpoint(options.init)
        fresh_head = load_init(network, init_checkpoint, options.init) and fresh_head
        start = init_record(init_checkpoint, options.init)
    if fresh_head:  # a new head starts as the painting of the cells and refines it
        network.point_head.start_as_cells(network.head)
    counts, weights = network_class_weights(train_frames, config, network)
    weights = loss_class_weights(counts, options.class_weights, options.class_weight_cap)
    make_criterion(options.loss, options.focal_gamma)  # a bad loss fails before training
    paste = make_paste(options.paste, config)  # None unless --paste
    point_loss = None
    if isinstance(network, PeerNet):
        dataset = PeerDataset(train_frames, config, network, options.augmentation, options.seed,
                              paste=paste)
    elif options.point_head:
        dataset = PointDataset(train_frames, config, options.augmentation, options.seed,
                               paste=paste)
        point_counts = class_point_counts(train_frames, config)
        point_loss = PointLoss(torch.from_numpy(enet_class_weights(point_counts)),
                               options.point_loss_weight, options.point_head == 'frozen')
        if point_loss.frozen:
            network.freeze_backbone()
    else:
        dataset = VolumeDataset(train_frames, config, options.augmentation, options.seed,
                                paste=paste)
    balance = None
    if options.balance_frames:
        balance = frame_balance(network_frame_counts(train_frames, config, network),
                                options.balance_frames)
        dataset = RepeatedFrames(dataset)
    repeats = balance.frame_factors if balance is not None else None
    steps = epoch_steps(len(dataset), options.batch_size, options.seed, 0, repeats)
    network.to(torch.device(context.device))
    if context.distributed and context.device != 'cpu':
        # BatchNorm over the global batch; gloo on CPU has no SyncBatchNorm (each rank its own).
        network = torch.nn.SyncBatchNorm.convert_sync_batchnorm(network)
    optimizer = make_optimizer(network, options)
    # The schedule spans all epochs, also when --stop-after runs only some of them now.
    total_steps = sum(epoch_steps(len(dataset), options.batch_size, options.seed, epoch,
                                  repeats) for epoch in range(options.epochs))
    scheduler = make_scheduler(optimizer, options, total_steps)
    return Run(config, options, context, sources, network, dataset, steps, optimizer, scheduler,
               counts, weights, origin, balance, point_loss, distillation, start)


def _distillation(config: VolMapConfig, options: TrainOptions, context: DistContext
                  ) -> Distillation | None:
    """The ``--distill`` teacher on the run's device; TrainingError where it cannot teach."""
    if not options.distill:
        return None
    if options.model != 'volmap' or options.point_head == 'frozen':
        frozen = ', --point-head frozen' if options.point_head == 'frozen' else ''
        raise TrainingError('--distill teaches the cells of a VolMapNet that trains (got '
                            f'--model {options.model}{frozen})')
    return make_distillation(config, options.distill, options.distill_weight,
                             options.distill_temperature, torch.device(context.device))


def load_init(network: torch.nn.Module, checkpoint: dict[str, Any], source: str) -> bool:
    """``--init`` weights into ``network``; a network with a point head takes head-less
    weights (its head starts fresh), otherwise every weight must fit. -> whether the head was
    left fresh."""
    if getattr(network, 'point_head', None) is None:
        network.load_state_dict(checkpoint['state_dict'])
        return False
    try:
        missing, unexpected = network.load_state_dict(checkpoint['state_dict'], strict=False)
    except RuntimeError as exc:
        raise TrainingError(f'--init {source}: its weights do not fit the network: {exc}'
                            ) from None
    unfit = [k for k in missing if not k.startswith('point_head.')] + list(unexpected)
    if unfit:
        raise TrainingError(f'--init {source}: its weights do not fit the network (missing or '
                            f'unexpected: {", ".join(unfit[:5])})')
    return bool(missing)


def resume_state(run: Run, checkpoint: dict[str, Any]) -> RunState:
    """The state a ``last.pt`` (``run.options.resume``, loaded) saved, once it is checked to fit
    the run; its weights, optimiser, schedule and RNG states go into ``run``. TrainingError
    names what does not fit (another network, widths, or steps per epoch)."""
    options, path = run.options, run.options.resume
    extra = checkpoint.get('extra', {})
    if 'optimizer' not in extra:
        raise TrainingError(f'{path} holds no training state to resume '
                            '(use --init to start from its weights)')
    if checkpoint_kind(checkpoint) != options.model:
        raise TrainingError(f'{path} holds a {checkpoint_kind(checkpoint)!r} network,'
                            f' not --model {options.model}')
    if isinstance(run.network, PeerNet):
        section = network_section(run.network)
        if checkpoint['model_config'] != section:
            raise TrainingError(f'{path} has the {options.model} config '
                                f'{checkpoint["model_config"]}, not {section}')
    elif tuple(checkpoint['model_config']['widths']) != tuple(options.widths):
        raise TrainingError(f'{path} has widths {checkpoint["model_config"]["widths"]}'
                            f', not {list(options.widths)}')
    else:
        saved, ours = (_variant_of(section) for section in (
            checkpoint['model_config'], network_section(run.network)))
        if saved != ours:
            raise TrainingError(f'{path} has the network variant {saved or "(the default)"}, '
                                f'not --net-option {ours or "(none)"}')
    saved_options = extra.get('training', {}).get('options', {})
    saved_teacher = (str(saved_options.get('distill', '')),
                     float(saved_options.get('distill_weight', TrainOptions.distill_weight)),
                     float(saved_options.get('distill_temperature',
                                             TrainOptions.distill_temperature)))
    teacher = (options.distill, options.distill_weight, options.distill_temperature)
    if saved_teacher[0] != teacher[0] or (teacher[0] and saved_teacher != teacher):
        raise TrainingError(f'{path} ran with --distill {saved_teacher[0] or "(none)"} (weight '
                            f'{saved_teacher[1]:g}, temperature {saved_teacher[2]:g}), this run '
                            f'--distill {teacher[0] or "(none)"}: not the same loss')
    saved_balance = float(saved_options.get('balance_frames', 0))
    if saved_balance != options.balance_frames:
        raise TrainingError(f'{path} ran with --balance-frames {saved_balance:g}, this run '
                            f'{options.balance_frames:g}: not the same epoch order')
    # The steps of the saved epoch: with --balance-frames each epoch has its own.
    steps = run.steps_of(int(extra.get('epoch', 0)))
    saved_steps = int(extra.get('steps_per_epoch', steps))
    if not isinstance(run.network, PeerNet) and (
            int(checkpoint['model_config'].get('point_hidden', 0))
            != run.network.config.point_hidden):
        raise TrainingError(f'{path} has a point head of '
                            f'{checkpoint["model_config"].get("point_hidden", 0)} units, this '
                            f'run {run.network.config.point_hidden} (--point-head)')
    # The sampler's position means nothing over other data or another batch.
    if saved_steps != steps:
        raise TrainingError(f'{path} ran {saved_steps} steps per epoch, this run '
                            f'{steps} ({len(run.dataset)} frames, batch {options.batch_size}, '
                            f'--balance-frames {options.balance_frames:g}):'
                            ' not the same data, batch or balance')
    run.network.load_state_dict(checkpoint['state_dict'])
    run.optimizer.load_state_dict(extra['optimizer'])
    if run.scheduler is not None and extra.get('scheduler'):
        run.scheduler.load_state_dict(extra['scheduler'])
    if extra.get('rng'):
        set_rng_state(extra['rng'])  # the same augmentation and dropout draws as unbroken
    # The class weights the run began with, not the ones of today's frames.
    state = RunState(np.asarray(extra.get('class_cell_counts', run.counts), np.int64),
                     np.asarray(extra.get('class_weights', run.weights), np.float32),
                     history=list(extra.get('history', [])),
                     best_metric=[float(v) for v in extra.get('best_metric', [-1.0, -math.inf])],
                     elapsed_before=float(extra.get('elapsed_s', 0.0)),
                     samples_done=samples_before(extra))
    run.init_record = resumed_init_record(extra.get('training', {}))
    if state.samples_done is None:
        LOG.info(f'{path} does not count its training samples: the samples seen of this run '
                 'are unknown')
    done = int(extra.get('step', steps))
    if done < steps:  # saved mid-epoch: that epoch goes on from the next step
        state.epoch, state.step = int(extra['epoch']), done
        state.epoch_progress = EpochProgress.from_dict(len(run.config.class_names),
                                                       extra.get('epoch_progress', {}))
    else:
        state.epoch = int(extra['epoch']) + 1
    return state


def distribute(run: Run) -> None:
    """Under torchrun, the steps call the network through DistributedDataParallel. After the
    resume: DDP copies rank 0's weights to the other ranks when it is built."""
    if run.context.distributed:
        from torch.nn.parallel import DistributedDataParallel
        run.model = DistributedDataParallel(
            run.network, device_ids=[run.context.local_rank] if run.context.device != 'cpu'
            else None)


def checkpoint_extra(run: Run, state: RunState, running: EpochProgress | None
                     ) -> dict[str, Any]:
    """Everything ``--resume`` needs after ``state.step`` steps of ``state.epoch`` (``running``:
    the figures of that epoch so far, None once it is complete)."""
    elapsed = state.elapsed_s()
    return {'epoch': state.epoch, 'step': state.step,
            'steps_per_epoch': run.steps_of(state.epoch),
            'optimizer': run.optimizer.state_dict(),
            'scheduler': run.scheduler.state_dict() if run.scheduler is not None else {},
            'history': state.history, 'best_metric': state.best_metric, 'elapsed_s': elapsed,
            'epoch_progress': running.to_dict() if running else {},
            'rng': rng_state(), 'class_cell_counts': state.counts.tolist(),
            'class_weights': [float(w) for w in state.weights],
            'samples_done': state.samples_done,
            'training': _summary(run, state, elapsed, running)}


# --------------------------------------------------------------------------- samples seen

SAMPLES_COUNTED = 'counted by volmap train'
"""``samples_seen_source`` of a count made while training (a backfill names its own)."""


@dataclass(frozen=True)
class SamplesSeen:
    """The training budget a checkpoint records in ``extra.training``.

    Attributes:
        count: ``samples_seen``, the training samples its weights have seen, those of its
            ``--init`` chain included (model.pt: up to the end of the chosen epoch; last.pt: up
            to where it stopped); None where the file does not record it (older checkpoints).
        exact: False for a backfill whose records bound the count only (``count`` is then the
            upper bound).
        source: ``samples_seen_source``, how it was counted.
    """

    count: int | None
    exact: bool = True
    source: str = ''

    @classmethod
    def of(cls, checkpoint: dict[str, Any]) -> 'SamplesSeen':
        """The record of a loaded checkpoint (``count`` None where it has none)."""
        return cls.from_fields(checkpoint.get('extra', {}).get('training', {}))

    @classmethod
    def from_fields(cls, fields: Mapping[str, Any]) -> 'SamplesSeen':
        """The record of a mapping with the :meth:`to_dict` fields (``extra.training``, an
        ``--init`` record, a comparison row); absent ones are unknown, exact, no source."""
        return cls(_count(fields.get('samples_seen')),
                   bool(fields.get('samples_seen_exact', True)),
                   str(fields.get('samples_seen_source', '')))

    def text(self) -> str:
        """``12,345``; ``<= 15,000`` for an upper bound; ``unknown`` where not recorded."""
        if self.count is None:
            return 'unknown'
        return f'{"" if self.exact else "<= "}{self.count:,}'

    def to_dict(self) -> dict[str, Any]:
        """The JSON fields of a table row."""
        return {'samples_seen': self.count, 'samples_seen_exact': self.exact,
                'samples_seen_source': self.source}


def _count(value: Any) -> int | None:
    return int(value) if isinstance(value, (int, float)) and not isinstance(value, bool) \
        else None


def samples_before(extra: dict[str, Any]) -> int | None:
    """The samples of a ``last.pt``'s completed epochs: its ``samples_done``; for an older
    file the sum over its history, each epoch's ``samples_per_s x epoch_s`` (its samples over
    its seconds, times its seconds); None where neither is there."""
    if 'samples_done' in extra:
        return _count(extra['samples_done'])
    try:
        return sum(int(epoch['samples']) if 'samples' in epoch
                   else round(epoch['samples_per_s'] * epoch['epoch_s'])
                   for epoch in extra.get('history', []))
    except (KeyError, TypeError, ValueError):
        return None


def init_record(checkpoint: dict[str, Any], path: str) -> dict[str, Any]:
    """What a run keeps of its ``--init`` checkpoint: path, file name, its samples seen (None:
    not recorded) and how exact, and its own ``--init`` record (the chain back to the first
    run)."""
    training = checkpoint.get('extra', {}).get('training', {})
    return {'path': str(path), 'name': Path(path).name,
            **SamplesSeen.from_fields(training).to_dict(),
            'init_checkpoint': dict(training.get('init_checkpoint') or {})}


def resumed_init_record(training: dict[str, Any]) -> dict[str, Any]:
    """The ``--init`` record a resumed run goes on with: the one its ``last.pt`` saved; an
    older file names only the path (its samples seen unknown)."""
    if training.get('init_checkpoint'):
        return dict(training['init_checkpoint'])
    path = training.get('options', {}).get('init', '')
    return ({'path': path, 'name': Path(path).name, **SamplesSeen(None).to_dict(),
             'init_checkpoint': {}} if path else {})


def samples_record(init: dict[str, Any], samples_done: int | None,
                   running: EpochProgress | None) -> dict[str, Any]:
    """The ``extra.training`` budget fields: ``samples_trained`` (this run's, every session's:
    the completed epochs' ``samples_done`` plus the ``running`` epoch's so far),
    ``samples_seen`` (those plus the ``--init`` checkpoint's; None where either is unknown),
    ``init_samples_seen`` and ``init_checkpoint`` (with ``--init``), exactness and source."""
    trained = None if samples_done is None else samples_done + (running.samples if running
                                                                else 0)
    before = init.get('samples_seen') if init else 0
    exact = bool(init.get('samples_seen_exact', True)) if init else True
    record = {'samples_seen': None if trained is None or before is None else trained + before,
              'samples_trained': trained, 'samples_seen_exact': exact,
              'samples_seen_source': SAMPLES_COUNTED if exact else
              f'{SAMPLES_COUNTED}; the --init {init.get("name", "")} records an upper bound'}
    if init:
        record.update(init_samples_seen=before, init_checkpoint=init)
    return record


def _summary(run: Run, state: RunState, elapsed: float, running: EpochProgress | None = None
             ) -> dict[str, Any]:
    return training_summary(run.options, run.sources, state.counts, state.weights,
                            state.history, elapsed, run.origin,
                            samples_record(run.init_record, state.samples_done, running))


def _variant_of(section: dict[str, Any]) -> dict[str, Any]:
    """The variant fields of a VolMapNet ``model_config`` (absent: the default network), as
    ``--net-option`` reads them (:func:`volmap_ros.model.variant_fields`)."""
    return variant_fields({name: value for name, value in section.items()
                           if name in VARIANT_FIELDS})


def _save(run: Run, path: Path, extra: dict[str, Any]) -> None:
    """A checkpoint of the network (rank 0 alone writes; atomic)."""
    run.saved_at = time.monotonic()
    if run.context.is_main:
        save_checkpoint(path, run.network, class_names=run.config.class_names,
                        rig=config_to_dict(run.config), extra=extra)


def _log_start(run: Run, state: RunState, train_count: int, val_count: int) -> None:
    options, context = run.options, run.context
    sampler = ShardedBatchSampler(len(run.dataset), options.batch_size, options.seed, 0,
                                  context.rank, context.world_size)
    LOG.info(f'{sampler.describe()}; device {context.device}'
             + ('' if context.device != 'cpu' or not context.distributed else
                ' (BatchNorm statistics per rank: SyncBatchNorm needs CUDA)'))
    LOG.info(f'training on {train_count} frames ({run.steps} batches of '
             f'{options.batch_size}), validating on {val_count}; {options.optimizer} lr '
             f'{options.lr:g}, {options.epochs} epochs, {torch.get_num_threads()} threads; '
             f'labelled cells per class {state.counts.tolist()}, '
             f'{"ENet" if options.class_weights == "enet" else options.class_weights} weights '
             f'{[round(float(w), 2) for w in state.weights]}')
    if options.loss != 'ce' or options.class_weights != 'enet' or options.class_weight_cap:
        LOG.info(describe_loss(options.loss, options.focal_gamma, options.class_weights,
                               options.class_weight_cap))
    if run.balance is not None:
        LOG.info(run.balance.describe(run.config.class_names))
    if run.distillation is not None:
        LOG.info(run.distillation.describe())
    if run.init_record:
        before = SamplesSeen.from_fields(run.init_record)
        LOG.info(f'from --init {run.init_record["path"]}: {before.text()} samples seen before '
                 'this run')
    if state.step:
        LOG.info(f'resuming epoch {state.epoch} at step {state.step} of '
                 f'{run.steps_of(state.epoch)}')


def _after_step(run: Run, state: RunState, stop: StopRequest, done: int,
                running: EpochProgress) -> bool:
    """The :data:`StepHook` of the run: ``last.pt`` every ``--checkpoint-every`` steps, after
    ``--checkpoint-minutes`` and at a signal; True: stop the epoch. The ranks agree on the signal
    and on the clock (any rank's), so that all stop and save together."""
    stopping = run.context.any_rank(stop.signal is not None)
    state.step, state.epoch_progress = done, running
    every, minutes = run.options.checkpoint_every, run.options.checkpoint_minutes
    due = bool(every) and (run.steps_before(state.epoch) + done) % every == 0
    if minutes:
        due = run.context.any_rank(time.monotonic() - run.saved_at >= 60.0 * minutes) or due
    # The epoch's last step is saved by select_and_save, with the validation.
    if done < run.steps_of(state.epoch) and (stopping or due):
        _save(run, run.last_path, checkpoint_extra(run, state, running))
    return stopping


def run_epoch(run: Run, state: RunState, stop: StopRequest) -> dict[str, Any] | None:
    """Epoch ``state.epoch`` from step ``state.step`` on, with its mid-epoch checkpoints; -> its
    figures (:func:`train_one_epoch`), None when a signal stopped it before its last step."""
    loader = make_loader(run.dataset, run.options, state.epoch, run.context, state.step,
                         run.balance)
    if run.trace is not None:
        run.trace.append({'epoch': state.epoch, 'frames': list(loader.batch_sampler)})
    class_weights = torch.from_numpy(np.asarray(state.weights, np.float32)).to(
        torch.device(run.context.device))
    stats, stopped = train_one_epoch(
        run.model, loader, run.optimizer, run.scheduler, class_weights, state.epoch,
        run.config.class_names, run.progress, run.context, state.epoch_progress, state.step,
        partial(_after_step, run, state, stop), run.trace,
        make_criterion(run.options.loss, run.options.focal_gamma), run.point_loss,
        run.distillation)
    if stopped:
        state.interrupted = stop.name or 'signal'
        if state.step < run.steps_of(state.epoch):
            LOG.info(f'{state.interrupted}: stopped in epoch {state.epoch} after step '
                     f'{state.step} of {run.steps_of(state.epoch)}; state saved in '
                     f'{run.last_path}, '
                     f'continue with --resume {run.last_path}')
            return None
    stats['epoch'] = state.epoch
    return stats


def select_and_save(run: Run, state: RunState, stats: dict[str, Any],
                    val_frames: Sequence[LabelledFrame]) -> None:
    """The end of a complete epoch: validation (rank 0), the history, ``last.pt``, and
    ``best.pt`` and ``model.pt`` when the epoch is the best so far; logs the epoch."""
    context = run.context
    if val_frames and context.is_main:
        stats.update(validate(run.network, val_frames, run.config))
    context.barrier()
    # Best: the validation IoU over object classes; ties (or no validation) by the loss.
    metric = [stats.get(f'val_miou_{run.options.select}') or 0.0, -stats['loss']]
    stats['elapsed_s'] = state.elapsed_s()
    state.history.append(stats)
    improved = metric > state.best_metric
    state.best_metric = max(state.best_metric, metric)
    state.step = run.steps_of(state.epoch)
    if state.samples_done is not None:
        state.samples_done += int(stats['samples'])
    extra = checkpoint_extra(run, state, None)
    _save(run, run.last_path, extra)
    if improved:
        _save(run, run.best_path, extra)
        # The shipped file: weights and the model card, no optimiser state.
        _save(run, run.export_path, {'training': extra['training'], 'epoch': state.epoch})
    _log_epoch(stats, run.config.class_names, improved)


def _stop_after_epoch(run: Run, state: RunState, stats: dict[str, Any], first_epoch: int
                      ) -> bool:
    """Whether the run ends after this epoch, and why (logged): a signal, ``--stop-after``
    epochs done in this session, or ``--max-minutes`` passed on some rank."""
    options, epoch = run.options, state.epoch
    if state.interrupted:
        LOG.info(f'{state.interrupted}: stopped after epoch {epoch}; continue with '
                 f'--resume {run.last_path}')
        return True
    if options.stop_after and epoch + 1 - first_epoch >= options.stop_after:
        LOG.info(f'stopping after epoch {epoch} (--stop-after {options.stop_after}); '
                 f'resume with --resume {run.last_path}')
        return True
    over = bool(options.max_minutes and stats['elapsed_s'] > options.max_minutes * 60)
    if run.context.any_rank(over):
        LOG.info(f'stopping after epoch {epoch}: {stats["elapsed_s"] / 60:.1f} min > '
                 f'--max-minutes {options.max_minutes}')
        return True
    return False


def finish(run: Run, state: RunState) -> TrainResult:
    """The trace, ``model.pt`` if no epoch was completed, and the result: rank 0's model is
    read back from ``model.pt`` (the best epoch), the other ranks' is their last one."""
    history = state.history
    if state.interrupted and history and history[-1]['epoch'] == run.options.epochs - 1:
        state.interrupted = ''  # the signal came with the last step: the run is complete
    elapsed = state.elapsed_s()
    if run.trace is not None:
        _write_trace(Path(run.options.trace), run.context, run.trace, run.network)
    if run.context.is_main and not run.export_path.exists():
        partial = state.epoch_progress if state.step < run.steps_of(state.epoch) else None
        _save(run, run.export_path, {'training': _summary(run, state, elapsed, partial)})
    run.context.barrier()
    if run.context.is_main:
        from volmap_ros.peers import load_network
        best_model, _ = load_network(run.export_path)
    else:
        best_model = copy.deepcopy(run.network).cpu().eval()
    return TrainResult(best_model, state.history,
                       run.best_path if run.best_path.exists() else None, run.last_path,
                       run.export_path, elapsed, state.interrupted)


def train(config: VolMapConfig, train_frames: Sequence[LabelledFrame],
          val_frames: Sequence[LabelledFrame], options: TrainOptions,
          sources: dict[str, Any] | None = None, context: DistContext | None = None
          ) -> TrainResult:
    """Train (or resume) and write the checkpoints into ``options.output`` (rank 0 only).

    Under torchrun (``WORLD_SIZE`` > 1) this joins the process group, wraps the model in
    DistributedDataParallel and runs this rank's share of every global batch.
    """
    if not train_frames:
        raise TrainingError('no training frames')
    written = {path.resolve() for path in checkpoint_paths(options.output)}
    if options.init and Path(options.init).resolve() in written:
        raise TrainingError(f'--init {options.init}: the run would overwrite the checkpoint it '
                            f'starts from (it writes {options.output}/last.pt, best.pt, model.pt);'
                            ' copy it elsewhere or choose another --output')
    context = context or setup(options.device)
    run = set_up(config, train_frames, options, sources or {}, context)
    state = (resume_state(run, load_checkpoint(options.resume)) if options.resume
             else RunState(run.counts, run.weights))
    distribute(run)
    _log_start(run, state, len(train_frames), len(val_frames))
    first_epoch = state.epoch
    state.started = time.perf_counter()  # this session's clock; elapsed_s adds the earlier ones
    with StopRequest() as stop:
        while state.epoch < options.epochs:
            stats = run_epoch(run, state, stop)
            if stats is None:
                break  # a signal mid-epoch: last.pt holds the step it stopped at
            select_and_save(run, state, stats, val_frames)
            if _stop_after_epoch(run, state, stats, first_epoch):
                break
            state.epoch, state.step, state.epoch_progress = state.epoch + 1, 0, None
    return finish(run, state)


def _write_trace(folder: Path, context: DistContext, steps: list[dict[str, Any]],
                 model: torch.nn.Module) -> None:
    """Per rank: its frames of every epoch's batches, the gradient checksums, the final
    weights' checksum (``--trace DIR``: for the tests and for debugging a sharding)."""
    folder.mkdir(parents=True, exist_ok=True)
    weights = torch.cat([p.detach().double().reshape(-1).cpu() for p in model.parameters()])
    record = {'rank': context.rank, 'world_size': context.world_size, 'steps': steps,
              'weights': [float(weights.sum()), float((weights * weights).sum())]}
    path = folder / f'rank{context.rank}.json'
    with replacing(path, path.with_name(path.name + '.tmp')) as tmp:
        tmp.write_text(json.dumps(record))


def _log_epoch(stats: dict[str, Any], class_names: Sequence[str], improved: bool) -> None:
    parts = [f'epoch {stats["epoch"]}', f'loss {stats["loss"]:.4f}',
             f'{stats["samples_per_s"]:.1f} samples/s', f'{stats["epoch_s"]:.0f} s']
    iou = stats.get('val_iou')
    if iou:
        shown = ' '.join(f'{n} {100 * v:.1f}' for n, v in iou.items() if v is not None)
        parts.append(f'val IoU % {shown}; objects {100 * (stats["val_miou_objects"] or 0):.1f}')
    if improved:
        parts.append('(best)')
    LOG.info('; '.join(parts))
