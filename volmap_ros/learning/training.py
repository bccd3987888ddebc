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
(:mod:`volmap_ros.learning.distributed`); rank 0 alone writes. Example, the shipped cocoon
model::

    volmap train --preset cocoon --data sim:1000-1399:10 --val sim:5000-5019:5 \\
        --optimizer adam --lr 2e-3 --epochs 24 --output runs/cocoon
"""

from __future__ import annotations

import copy
import dataclasses
from dataclasses import asdict, dataclass, field
import json
import logging
import math
import os
from pathlib import Path
import random
import signal
import sys
import time
from typing import Any, Callable, Sequence

import numpy as np
import torch
import torch.nn.functional as F  # noqa: N812
from torch.utils.data import DataLoader

from volmap_ros.config import config_to_dict, VolMapConfig
from volmap_ros.data.augment import Augmentation
from volmap_ros.data.cache import cached_frames
from volmap_ros.data.dataset import (class_cell_counts, PeerDataset, position_class_counts,
                                     VolumeDataset)
from volmap_ros.data.frames import LabelledFrame
from volmap_ros.data.sources import load_sources, SourceOptions
from volmap_ros.errors import VolmapError
from volmap_ros.learning.distributed import (DistContext, DistributedError, setup,
                                             ShardedBatchSampler, steps_per_epoch)
from volmap_ros.learning.evaluation import evaluate_model
from volmap_ros.metrics import ConfusionMatrix, enet_class_weights, weighted_cross_entropy
from volmap_ros.model import (checkpoint_kind, load_checkpoint, network_section, save_checkpoint,
                              VolMapNet, VolMapNetConfig)
from volmap_ros.peers import make_peer, MODEL_KINDS, PeerError, PeerNet, PEERS
from volmap_ros.volume import UNLABELLED

LOG = logging.getLogger(__name__)
HELD_OUT_SEEDS_FROM = 9000
"""Simulation seeds from here on are the held-out test set: never train or select on them."""


class TrainingError(VolmapError, RuntimeError):
    """Training cannot start or go on (no frames, a checkpoint that does not fit)."""


@dataclass
class TrainOptions:
    """Hyperparameters and bookkeeping of one training run.

    ``batch_size`` is the global batch (split over the ranks under torchrun); ``device`` cpu or
    cuda; ``checkpoint_every`` K: a resumable ``last.pt`` every K optimiser steps (0: at the
    end of each epoch only); ``trace`` a folder for each rank's frames and gradient checksums
    (tests, debugging); ``model`` the network (volmap, or a peer of
    :data:`volmap_ros.peers.PEERS`), ``peer`` overrides of the peer's preset config
    (``widths`` is VolMapNet's).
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
    output: str = 'runs/train'
    resume: str = ''
    init: str = ''
    max_minutes: float = 0.0
    stop_after: int = 0
    progress: bool = True
    device: str = 'cpu'
    checkpoint_every: int = 0
    trace: str = ''
    select: str = 'objects'
    model: str = 'volmap'
    peer: dict[str, Any] = field(default_factory=dict)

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

def make_model(config: VolMapConfig, widths: Sequence[int]) -> VolMapNet:
    """A fresh VolMapNet for the rig's channels and classes."""
    net = VolMapNetConfig(in_channels=config.grid.channels, num_classes=len(config.class_names),
                          widths=tuple(int(w) for w in widths))
    return VolMapNet(net).to(memory_format=torch.channels_last)


def make_network(config: VolMapConfig, options: TrainOptions) -> torch.nn.Module:
    """A fresh network of ``options.model``: VolMapNet of ``options.widths``, or the peer's
    preset config for the rig with ``options.peer`` replaced."""
    if options.model == 'volmap':
        return make_model(config, options.widths)
    if options.model not in PEERS:
        raise TrainingError(f'model must be one of {", ".join(MODEL_KINDS)}, got '
                            f'{options.model!r}')
    try:
        return make_peer(options.model, config, **options.peer)
    except PeerError as exc:
        raise TrainingError(str(exc)) from None


def network_weights_for(frames: Sequence[LabelledFrame], config: VolMapConfig,
                        model: torch.nn.Module) -> tuple[np.ndarray, np.ndarray]:
    """ENet weights of the training frames for this network: VolMapNet's labelled cells, a
    peer's labelled output positions; -> counts (K,), weights (K,)."""
    if not isinstance(model, PeerNet):
        return class_weights_for(frames, config)
    counts = position_class_counts(frames, model)
    if counts.sum() == 0:
        raise TrainingError(f'the training frames give {model.KIND} no labelled position')
    return counts, enet_class_weights(counts)


def make_optimizer(model: torch.nn.Module, options: TrainOptions) -> torch.optim.Optimizer:
    if options.optimizer == 'sgd':
        return torch.optim.SGD(model.parameters(), lr=options.lr, momentum=options.momentum,
                               weight_decay=options.weight_decay)
    if options.optimizer == 'adam':
        return torch.optim.AdamW(model.parameters(), lr=options.lr,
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


def class_weights_for(frames: Sequence[LabelledFrame], config: VolMapConfig
                      ) -> tuple[np.ndarray, np.ndarray]:
    """ENet weights from the labelled cells of the training frames; -> counts (K,), weights (K,).
    """
    counts = class_cell_counts(frames, config)
    if counts.sum() == 0:
        raise TrainingError('the training frames have no labelled cell in the ROI')
    return counts, enet_class_weights(counts)


def make_loader(dataset: VolumeDataset, options: TrainOptions, epoch: int,
                context: DistContext = DistContext(), start_step: int = 0) -> DataLoader:
    """This rank's batches of an epoch from ``start_step`` on; the order depends on the seed
    and the epoch only (resumable), the split on the rank (see :mod:`.distributed`)."""
    dataset.set_epoch(epoch)
    sampler = ShardedBatchSampler(len(dataset), options.batch_size, options.seed, epoch,
                                  context.rank, context.world_size, start_step)
    return DataLoader(dataset, batch_sampler=sampler, num_workers=options.loader_workers,
                      pin_memory=context.device != 'cpu')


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
    weight, loss_sum = context.all_sum([float(class_weights[target[labelled]].sum()),
                                        float(total.detach())])
    if weight <= 0:
        return logits.sum() * 0.0, 0.0
    return total * (context.world_size / weight), loss_sum / weight


def grad_checksum(model: torch.nn.Module) -> list[float]:
    """(sum, sum of squares) of all gradients in float64: equal on all ranks after a DDP step."""
    grads = [p.grad.detach().double().reshape(-1) for p in model.parameters()
             if p.grad is not None]
    flat = torch.cat(grads) if grads else torch.zeros(1, dtype=torch.float64)
    return [float(flat.sum()), float((flat * flat).sum())]


def train_one_epoch(model: torch.nn.Module, loader: DataLoader, optimizer: torch.optim.Optimizer,
                    scheduler: torch.optim.lr_scheduler.LRScheduler | None,
                    class_weights: torch.Tensor, epoch: int, class_names: Sequence[str],
                    progress: bool = True, context: DistContext = DistContext(),
                    state: EpochProgress | None = None, start_step: int = 0,
                    after_step: StepHook | None = None, trace: list | None = None
                    ) -> tuple[dict[str, Any], bool]:
    """One pass over the loader (from ``start_step``); -> (mean loss, cell-level IoU and the
    throughput; whether ``after_step`` stopped the epoch early).

    The progress bar shows the running loss and the running IoU on the training cells
    (augmented, before back-projection) of car, truck and the mean over object classes; under
    DDP the loss is the global batch's, the IoU this rank's cells. Throughput counts the global
    batch (all ranks).
    """
    model.train()
    state = state or EpochProgress(len(class_names))
    confusion = state.confusion
    losses = state.losses
    start = time.perf_counter() - state.seconds
    iterator = loader
    bar = None
    if progress:
        from volmap_ros.progress import progress_bar
        bar = progress_bar(loader, desc=f'epoch {epoch}', unit='batch', leave=False)
        iterator = bar
    car = class_names.index('car') if 'car' in class_names else None
    truck = class_names.index('truck') if 'truck' in class_names else None
    stopped = False
    device = torch.device(context.device)
    for step, batch in enumerate(iterator, start=start_step):
        volume, target = batch[0], batch[1]
        volume = volume.to(device, non_blocking=True)
        if volume.dim() == 4:
            volume = volume.contiguous(memory_format=torch.channels_last)
        target = target.to(device, non_blocking=True)
        extra = ({name: value.to(device, non_blocking=True) for name, value in batch[2].items()}
                 if len(batch) > 2 else {})
        logits = model(volume, **extra)
        loss, shown = _step_loss(logits, target, class_weights, context)
        optimizer.zero_grad(set_to_none=True)
        loss.backward()
        if trace is not None:
            trace.append({'epoch': epoch, 'step': step, 'grad': grad_checksum(model)})
        optimizer.step()
        if scheduler is not None:
            scheduler.step()
        losses.append(shown)
        state.samples += volume.shape[0] * context.world_size
        labelled = target != UNLABELLED
        with torch.no_grad():
            prediction = logits.argmax(dim=1)
        confusion.update(target[labelled].cpu().numpy(), prediction[labelled].cpu().numpy())
        if bar is not None and (step % 5 == 0 or step == start_step + len(loader) - 1):
            iou = confusion.iou()
            postfix = {'loss': f'{np.mean(losses[-20:]):.3f}',
                       'mIoU': f'{100 * confusion.miou(range(1, len(class_names))):.1f}'}
            if car is not None:
                postfix['car'] = f'{100 * np.nan_to_num(iou[car]):.1f}'
            if truck is not None:
                postfix['truck'] = f'{100 * np.nan_to_num(iou[truck]):.1f}'
            postfix['lr'] = f'{optimizer.param_groups[0]["lr"]:.1e}'
            bar.set_postfix(postfix)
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
                     origin: dict[str, Any] | None = None) -> dict[str, Any]:
    """What the model card needs, stored in the checkpoint's ``extra['training']``."""
    origin = origin or provenance()
    return {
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


# --------------------------------------------------------------------------- the loop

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
    try:
        context = context or setup(options.device)
    except DistributedError as exc:
        raise TrainingError(str(exc)) from None
    from volmap_ros.inference import set_threads
    set_threads(options.threads)
    torch.manual_seed(options.seed)
    np.random.seed(options.seed)
    random.seed(options.seed)
    output = Path(options.output)
    if context.is_main:
        output.mkdir(parents=True, exist_ok=True)
    last_path, best_path, export_path = output / 'last.pt', output / 'best.pt', output / 'model.pt'
    sources = sources or {}
    rig = config_to_dict(config)
    origin = provenance(context.world_size)
    progress = options.progress and context.is_main

    model = make_network(config, options)
    history: list[dict[str, Any]] = []
    start_epoch, start_step = 0, 0
    epoch_state: EpochProgress | None = None
    best_metric = [-1.0, -math.inf]
    elapsed_before = 0.0
    resume = load_checkpoint(options.resume) if options.resume else None
    if options.init and resume is None:
        model.load_state_dict(load_checkpoint(options.init)['state_dict'])
    counts, weights = network_weights_for(train_frames, config, model)
    if isinstance(model, PeerNet):
        dataset = PeerDataset(train_frames, config, model, options.augmentation, options.seed)
    else:
        dataset = VolumeDataset(train_frames, config, options.augmentation, options.seed)
    steps = steps_per_epoch(len(dataset), options.batch_size)
    if resume is not None:
        extra = resume.get('extra', {})
        if 'optimizer' not in extra:
            raise TrainingError(f'{options.resume} holds no training state to resume '
                                '(use --init to start from its weights)')
        if checkpoint_kind(resume) != options.model:
            raise TrainingError(f'{options.resume} holds a {checkpoint_kind(resume)!r} network,'
                                f' not --model {options.model}')
        if isinstance(model, PeerNet):
            if resume['model_config'] != network_section(model):
                raise TrainingError(f'{options.resume} has the {options.model} config '
                                    f'{resume["model_config"]}, not {network_section(model)}')
        elif tuple(resume['model_config']['widths']) != tuple(options.widths):
            raise TrainingError(f'{options.resume} has widths {resume["model_config"]["widths"]}'
                                f', not {list(options.widths)}')
        saved_steps = int(extra.get('steps_per_epoch', steps))
        if saved_steps != steps:
            raise TrainingError(f'{options.resume} ran {saved_steps} steps per epoch, this run '
                                f'{steps} ({len(dataset)} frames, batch {options.batch_size}): '
                                'not the same data or batch')
        model.load_state_dict(resume['state_dict'])
        history = list(extra.get('history', []))
        done = int(extra.get('step', steps))
        if done < steps:
            start_epoch, start_step = int(extra['epoch']), done
            epoch_state = EpochProgress.from_dict(len(config.class_names),
                                                  extra.get('epoch_progress', {}))
        else:
            start_epoch = int(extra['epoch']) + 1
        best_metric = [float(v) for v in extra.get('best_metric', best_metric)]
        elapsed_before = float(extra.get('elapsed_s', 0.0))
        counts = np.asarray(extra.get('class_cell_counts', counts), np.int64)
        weights = np.asarray(extra.get('class_weights', weights), np.float32)
    device = torch.device(context.device)
    class_weights = torch.from_numpy(np.asarray(weights, np.float32)).to(device)
    model.to(device)
    if context.distributed and context.device != 'cpu':
        model = torch.nn.SyncBatchNorm.convert_sync_batchnorm(model)
    net: torch.nn.Module = model
    optimizer = make_optimizer(model, options)
    scheduler = make_scheduler(optimizer, options, steps * options.epochs)
    if resume is not None:
        optimizer.load_state_dict(resume['extra']['optimizer'])
        if scheduler is not None and resume['extra'].get('scheduler'):
            scheduler.load_state_dict(resume['extra']['scheduler'])
        if resume['extra'].get('rng'):
            set_rng_state(resume['extra']['rng'])
    if context.distributed:
        from torch.nn.parallel import DistributedDataParallel
        model = DistributedDataParallel(
            model, device_ids=[context.local_rank] if context.device != 'cpu' else None)

    sampler = ShardedBatchSampler(len(dataset), options.batch_size, options.seed, 0,
                                  context.rank, context.world_size)
    LOG.info(f'{sampler.describe()}; device {context.device}'
             + ('' if context.device != 'cpu' or not context.distributed else
                ' (BatchNorm statistics per rank: SyncBatchNorm needs CUDA)'))
    LOG.info(f'training on {len(train_frames)} frames ({steps} batches of '
             f'{options.batch_size}), validating on {len(val_frames)}; {options.optimizer} lr '
             f'{options.lr:g}, {options.epochs} epochs, {torch.get_num_threads()} threads; '
             f'labelled cells per class {counts.tolist()}, ENet weights '
             f'{[round(float(w), 2) for w in weights]}')
    if start_step:
        LOG.info(f'resuming epoch {start_epoch} at step {start_step} of {steps}')

    started = time.perf_counter()
    trace: list[dict[str, Any]] | None = [] if options.trace else None

    def state(epoch: int, step: int, epoch_progress: EpochProgress | None) -> dict[str, Any]:
        """Everything ``--resume`` needs after ``step`` steps of ``epoch``."""
        elapsed = elapsed_before + time.perf_counter() - started
        return {'epoch': epoch, 'step': step, 'steps_per_epoch': steps,
                'optimizer': optimizer.state_dict(),
                'scheduler': scheduler.state_dict() if scheduler is not None else {},
                'history': history, 'best_metric': best_metric, 'elapsed_s': elapsed,
                'epoch_progress': epoch_progress.to_dict() if epoch_progress else {},
                'rng': rng_state(), 'class_cell_counts': counts.tolist(),
                'class_weights': [float(w) for w in weights],
                'training': training_summary(options, sources, counts, weights, history,
                                             elapsed, origin)}

    def save_last(extra: dict[str, Any]) -> None:
        """``last.pt`` (rank 0 only; atomic)."""
        if context.is_main:
            save_checkpoint(last_path, net, class_names=config.class_names, rig=rig,
                            extra=extra)

    interrupted = ''
    stopped_at = [0]
    with StopRequest() as stop:
        for epoch in range(start_epoch, options.epochs):
            first = start_step if epoch == start_epoch else 0

            def after_step(done: int, running: EpochProgress, epoch: int = epoch) -> bool:
                """Checkpoint every K steps or at a signal (all ranks agree); True: stop."""
                stopping = context.any_rank(stop.signal is not None)
                every = options.checkpoint_every
                if done < steps and (stopping or (every and (epoch * steps + done) % every == 0)):
                    save_last(state(epoch, done, running))
                stopped_at[0] = done
                return stopping

            loader = make_loader(dataset, options, epoch, context, first)
            if trace is not None:
                trace.append({'epoch': epoch, 'frames': list(loader.batch_sampler)})
            stats, stopped = train_one_epoch(
                model, loader, optimizer, scheduler, class_weights, epoch, config.class_names,
                progress, context, epoch_state if epoch == start_epoch else None, first,
                after_step, trace)
            if stopped:
                interrupted = stop.name or 'signal'
                if stopped_at[0] < steps:
                    LOG.info(f'{interrupted}: stopped in epoch {epoch} after step '
                             f'{stopped_at[0]} of {steps}; state saved in {last_path}, '
                             f'continue with --resume {last_path}')
                    break
            stats['epoch'] = epoch
            if val_frames and context.is_main:
                stats.update(validate(net, val_frames, config))
            context.barrier()
            # Best: the validation IoU over object classes; ties (or no validation) by the loss.
            metric = [stats.get(f'val_miou_{options.select}') or 0.0, -stats['loss']]
            stats['elapsed_s'] = elapsed_before + time.perf_counter() - started
            history.append(stats)
            improved = metric > best_metric
            best_metric = max(best_metric, metric)
            extra = state(epoch, steps, None)
            save_last(extra)
            if improved and context.is_main:
                save_checkpoint(best_path, net, class_names=config.class_names, rig=rig,
                                extra=extra)
                save_checkpoint(export_path, net, class_names=config.class_names, rig=rig,
                                extra={'training': extra['training'], 'epoch': epoch})
            _log_epoch(stats, config.class_names, improved)
            if interrupted:
                LOG.info(f'{interrupted}: stopped after epoch {epoch}; continue with '
                         f'--resume {last_path}')
                break
            if options.stop_after and epoch + 1 - start_epoch >= options.stop_after:
                LOG.info(f'stopping after epoch {epoch} (--stop-after {options.stop_after}); '
                         f'resume with --resume {last_path}')
                break
            over = bool(options.max_minutes and stats['elapsed_s'] > options.max_minutes * 60)
            if context.any_rank(over):
                LOG.info(f'stopping after epoch {epoch}: {stats["elapsed_s"] / 60:.1f} min > '
                         f'--max-minutes {options.max_minutes}')
                break
    if interrupted and history and history[-1]['epoch'] == options.epochs - 1:
        interrupted = ''  # the signal came with the last step: the run is complete
    elapsed = elapsed_before + time.perf_counter() - started
    if trace is not None:
        _write_trace(Path(options.trace), context, trace, net)
    if context.is_main and not export_path.exists():
        save_checkpoint(export_path, net, class_names=config.class_names, rig=rig,
                        extra={'training': training_summary(options, sources, counts, weights,
                                                            history, elapsed, origin)})
    context.barrier()
    if context.is_main:
        from volmap_ros.peers import load_network
        best_model, _ = load_network(export_path)
    else:
        best_model = copy.deepcopy(net).cpu().eval()
    return TrainResult(best_model, history, best_path if best_path.exists() else None,
                       last_path, export_path, elapsed, interrupted)


def _write_trace(folder: Path, context: DistContext, steps: list[dict[str, Any]],
                 model: torch.nn.Module) -> None:
    """Per rank: its frames of every epoch's batches, the gradient checksums, the final
    weights' checksum (``--trace DIR``: for the tests and for debugging a sharding)."""
    folder.mkdir(parents=True, exist_ok=True)
    weights = torch.cat([p.detach().double().reshape(-1).cpu() for p in model.parameters()])
    record = {'rank': context.rank, 'world_size': context.world_size, 'steps': steps,
              'weights': [float(weights.sum()), float((weights * weights).sum())]}
    path = folder / f'rank{context.rank}.json'
    tmp = path.with_name(path.name + '.tmp')
    tmp.write_text(json.dumps(record))
    os.replace(tmp, path)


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


# --------------------------------------------------------------------------- data

SHARD_SEEDS = 50
"""Seeds per cache shard of a ``sim:`` spec (a shard is a few minutes of simulation)."""


def _ids_text(ids: Sequence[int]) -> str:
    """Seeds as a spec writes them: ``A-B`` for a run, else a comma list."""
    ids = list(ids)
    if ids == list(range(ids[0], ids[-1] + 1)):
        return f'{ids[0]}-{ids[-1]}' if len(ids) > 1 else str(ids[0])
    return ','.join(str(i) for i in ids)


def shard_specs(specs: Sequence[str], seeds_per_shard: int = SHARD_SEEDS) -> list[str]:
    """The specs cut into cache shards: a ``sim:`` spec of more than ``seeds_per_shard`` seeds
    into runs of that many (a seed's frames do not depend on the others), any other spec whole.
    The shards' frames, in order, are the specs' frames."""
    from volmap_ros.data.frames import parse_ids
    shards: list[str] = []
    for spec in specs:
        if spec.startswith('sim:'):
            seeds_text, sep, frames = spec[4:].partition(':')
            seeds = parse_ids(seeds_text)
            if len(seeds) > seeds_per_shard:
                shards.extend(f'sim:{_ids_text(seeds[i:i + seeds_per_shard])}{sep}{frames}'
                              for i in range(0, len(seeds), seeds_per_shard))
                continue
        shards.append(spec)
    return shards


def frames_for(specs: Sequence[str], config: VolMapConfig, cache: Path | None,
               options: SourceOptions, preset: str, context: DistContext = DistContext(),
               seeds_per_shard: int = SHARD_SEEDS) -> list[LabelledFrame]:
    """Load the frames of ``specs``, through a ``.npz`` cache keyed by the specs if given.

    With a cache, the ranks of a torchrun job (or runs sharing the folder) load the sources
    once: the first to take the cache's lock builds it, the others wait and read it. Specs
    with more than ``seeds_per_shard`` simulated seeds are cached in shards instead
    (``CACHE`` without ``.npz``, a folder of ``shard-NNNNN.npz``): rank r simulates shards r,
    r + world, ... (its ``workers`` share of this machine's cores), then every rank reads all
    shards, waiting on the lock of any still being built; shards that exist are kept, so an
    interrupted simulation continues where it stopped.
    """
    settings = asdict(options)
    settings.pop('workers')

    def key_of(parts: Sequence[str]) -> str:
        """The cache key of frames from ``parts``: specs, preset and source options."""
        return json.dumps({'specs': list(parts), 'preset': preset, **settings}, sort_keys=True)

    started = time.perf_counter()
    shards = shard_specs(specs, seeds_per_shard)
    if cache is None or shards == list(specs):
        def build() -> list[LabelledFrame]:
            return load_sources(specs, config, options, progress=context.is_main)

        if cache is None:
            frames, cached = build(), False
        else:
            frames, cached = cached_frames(cache, key_of(specs), build)
        if cached:
            LOG.info(f'{len(frames)} frames from the cache {cache}')
        else:
            LOG.info(f'{len(frames)} frames of {", ".join(specs)} in '
                     f'{time.perf_counter() - started:.0f} s')
        return frames
    folder = cache.with_suffix('')
    local = int(os.environ.get('LOCAL_WORLD_SIZE', '1') or 1)
    mine = dataclasses.replace(options, workers=max(1, options.workers // max(local, 1)))
    loaded: dict[int, list[LabelledFrame]] = {}
    built = 0
    order = [i for i in range(len(shards)) if i % context.world_size == context.rank]
    order += [i for i in range(len(shards)) if i not in order]
    for index in order:
        shard = shards[index]
        loaded[index], cached = cached_frames(
            folder / f'shard-{index:05d}.npz', key_of([shard]),
            lambda shard=shard: load_sources([shard], config, mine, progress=context.is_main))
        built += not cached
    frames = [frame for index in range(len(shards)) for frame in loaded[index]]
    LOG.info(f'{len(frames)} frames of {", ".join(specs)} in {len(shards)} shards in {folder} '
             f'({built} simulated here) in {time.perf_counter() - started:.0f} s')
    return frames


def warn_held_out(specs: Sequence[str]) -> None:
    from volmap_ros.data.frames import parse_ids
    for spec in specs:
        if spec.startswith('sim:'):
            seeds = parse_ids(spec[4:].split(':')[0])
            if max(seeds) >= HELD_OUT_SEEDS_FROM:
                LOG.warning(f'{spec} uses seeds >= {HELD_OUT_SEEDS_FROM}, the held-out test '
                            'range; the test figures will not be honest')
