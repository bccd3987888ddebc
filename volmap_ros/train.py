"""``volmap train``: train VolMapNet on simulated drives, simulated bags, KITTI or labelled bags.

The paper's recipe is the default: SGD (momentum 0.9), learning rate 1e-4, batch 16, weighted
cross-entropy with ENet class weights computed from the training set's labelled cells, the loss
taken over labelled (occupied) cells only. ``--optimizer adam`` is the faster alternative. Frames
are augmented before encoding (rotation about z, mirror y -> -y, intensity jitter, dropping
sensors), so the ground truth moves with the points.

Each epoch ends with a checkpoint ``last.pt`` (weights, optimizer, schedule, history: what
``--resume`` needs) and, when the validation IoU improves, ``best.pt`` and ``model.pt`` (weights
with config, class names and rig only: what the package ships). Example, the shipped cocoon
model::

    volmap train --preset cocoon --data sim:1000-1399:10 --val sim:5000-5019:5 \\
        --optimizer adam --lr 2e-3 --epochs 24 --output runs/cocoon
"""

from __future__ import annotations

import argparse
from dataclasses import asdict, dataclass, field
import json
import math
import os
from pathlib import Path
import sys
import time
from typing import Any, Sequence

import numpy as np
import torch
from torch.utils.data import DataLoader

from volmap_ros.config import config_to_dict, load_preset, VolMapConfig
from volmap_ros.datasets import (Augmentation, class_cell_counts, LabelledFrame, load_frames,
                                 load_sources, save_frames, VolumeDataset)
from volmap_ros.evaluate import add_data_arguments, evaluate_model, source_options
from volmap_ros.metrics import ConfusionMatrix, enet_class_weights, weighted_cross_entropy
from volmap_ros.model import load_checkpoint, save_checkpoint, VolMapNet, VolMapNetConfig
from volmap_ros.volume import UNLABELLED

DEFAULT_WIDTHS = (12, 24, 48, 96)
HELD_OUT_SEEDS_FROM = 9000
"""Simulation seeds from here on are the held-out test set: never train or select on them."""


class TrainingError(RuntimeError):
    """Training cannot start or go on (no frames, a checkpoint that does not fit)."""


@dataclass
class TrainOptions:
    """Hyperparameters and bookkeeping of one training run."""

    epochs: int = 20
    batch_size: int = 16
    optimizer: str = 'sgd'
    lr: float = 1e-4
    momentum: float = 0.9
    weight_decay: float = 1e-4
    schedule: str = 'cosine'
    widths: tuple[int, ...] = DEFAULT_WIDTHS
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
    select: str = 'objects'

    def to_dict(self) -> dict[str, Any]:
        data = asdict(self)
        data['widths'] = list(self.widths)
        return data


@dataclass
class TrainResult:
    """What a run produced: the model (best on validation, else last) and its history."""

    model: VolMapNet
    history: list[dict[str, Any]]
    best_path: Path | None
    last_path: Path
    export_path: Path
    elapsed_s: float


# --------------------------------------------------------------------------- building blocks

def make_model(config: VolMapConfig, widths: Sequence[int]) -> VolMapNet:
    """A fresh VolMapNet for the rig's channels and classes."""
    net = VolMapNetConfig(in_channels=config.grid.channels, num_classes=len(config.class_names),
                          widths=tuple(int(w) for w in widths))
    return VolMapNet(net).to(memory_format=torch.channels_last)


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


def make_loader(dataset: VolumeDataset, options: TrainOptions, epoch: int) -> DataLoader:
    """Shuffled batches; the order depends on the seed and the epoch only (resumable)."""
    dataset.set_epoch(epoch)
    generator = torch.Generator().manual_seed(options.seed * 100_003 + epoch)
    return DataLoader(dataset, batch_size=options.batch_size, shuffle=True,
                      drop_last=len(dataset) >= 2 * options.batch_size,
                      num_workers=options.loader_workers, generator=generator)


def train_one_epoch(model: VolMapNet, loader: DataLoader, optimizer: torch.optim.Optimizer,
                    scheduler: torch.optim.lr_scheduler.LRScheduler | None,
                    class_weights: torch.Tensor, epoch: int, class_names: Sequence[str],
                    progress: bool = True) -> dict[str, float]:
    """One pass over the loader; returns mean loss, cell-level IoU and the throughput.

    The progress bar shows the running loss and the running IoU on the training cells
    (augmented, before back-projection) of car, truck and the mean over object classes.
    """
    model.train()
    confusion = ConfusionMatrix(len(class_names))
    losses: list[float] = []
    samples = 0
    start = time.perf_counter()
    iterator = loader
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(loader, desc=f'epoch {epoch}', unit='batch', dynamic_ncols=True,
                   file=sys.stderr, leave=False)
        iterator = bar
    car = class_names.index('car') if 'car' in class_names else None
    truck = class_names.index('truck') if 'truck' in class_names else None
    for step, (volume, target) in enumerate(iterator):
        volume = volume.contiguous(memory_format=torch.channels_last)
        logits = model(volume)
        loss = weighted_cross_entropy(logits, target, class_weights)
        optimizer.zero_grad(set_to_none=True)
        loss.backward()
        optimizer.step()
        if scheduler is not None:
            scheduler.step()
        losses.append(float(loss.detach()))
        samples += volume.shape[0]
        labelled = target != UNLABELLED
        with torch.no_grad():
            prediction = logits.argmax(dim=1)
        confusion.update(target[labelled].numpy(), prediction[labelled].numpy())
        if bar is not None and (step % 5 == 0 or step == len(loader) - 1):
            iou = confusion.iou()
            postfix = {'loss': f'{np.mean(losses[-20:]):.3f}',
                       'mIoU': f'{100 * confusion.miou(range(1, len(class_names))):.1f}'}
            if car is not None:
                postfix['car'] = f'{100 * np.nan_to_num(iou[car]):.1f}'
            if truck is not None:
                postfix['truck'] = f'{100 * np.nan_to_num(iou[truck]):.1f}'
            postfix['lr'] = f'{optimizer.param_groups[0]["lr"]:.1e}'
            bar.set_postfix(postfix)
    if bar is not None:
        bar.close()
    elapsed = time.perf_counter() - start
    iou = confusion.iou()
    return {
        'loss': float(np.mean(losses)) if losses else float('nan'),
        'train_cell_iou': {name: _plain(v) for name, v in zip(class_names, iou)},
        'train_cell_miou_objects': _plain(confusion.miou(range(1, len(class_names)))),
        'samples_per_s': samples / elapsed if elapsed > 0 else 0.0,
        'epoch_s': elapsed,
        'lr': optimizer.param_groups[0]['lr'],
    }


def validate(model: VolMapNet, frames: Sequence[LabelledFrame], config: VolMapConfig
             ) -> dict[str, Any]:
    """Point-level IoU on the validation frames through the pipeline (eager engine)."""
    model.eval()
    evaluation = evaluate_model(model, config, frames, backend='eager')[config.sensor_names]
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


def training_summary(options: TrainOptions, sources: dict[str, Any], counts: np.ndarray,
                     weights: np.ndarray, history: list[dict[str, Any]], elapsed: float
                     ) -> dict[str, Any]:
    """What the model card needs, stored in the checkpoint's ``extra['training']``."""
    return {
        'options': options.to_dict(),
        'sources': sources,
        'class_cell_counts': counts.tolist(),
        'class_weights': [float(w) for w in weights],
        'epochs_done': len(history),
        'elapsed_s': elapsed,
        'last': history[-1] if history else {},
        'command': ' '.join(sys.argv) if sys.argv else '',
        'torch': str(torch.__version__),
    }


# --------------------------------------------------------------------------- the loop

def train(config: VolMapConfig, train_frames: Sequence[LabelledFrame],
          val_frames: Sequence[LabelledFrame], options: TrainOptions,
          sources: dict[str, Any] | None = None) -> TrainResult:
    """Train (or resume) and write the checkpoints into ``options.output``."""
    if not train_frames:
        raise TrainingError('no training frames')
    from volmap_ros.inference import set_threads
    set_threads(options.threads)
    torch.manual_seed(options.seed)
    output = Path(options.output)
    output.mkdir(parents=True, exist_ok=True)
    last_path, best_path, export_path = output / 'last.pt', output / 'best.pt', output / 'model.pt'
    sources = sources or {}
    rig = config_to_dict(config)

    model = make_model(config, options.widths)
    history: list[dict[str, Any]] = []
    start_epoch = 0
    best_metric = [-1.0, -math.inf]
    elapsed_before = 0.0
    resume = load_checkpoint(options.resume) if options.resume else None
    if options.init and resume is None:
        model.load_state_dict(load_checkpoint(options.init)['state_dict'])
    counts, weights = class_weights_for(train_frames, config)
    if resume is not None:
        extra = resume.get('extra', {})
        if 'optimizer' not in extra:
            raise TrainingError(f'{options.resume} holds no training state to resume '
                                '(use --init to start from its weights)')
        if tuple(resume['model_config']['widths']) != tuple(options.widths):
            raise TrainingError(f'{options.resume} has widths {resume["model_config"]["widths"]}'
                                f', not {list(options.widths)}')
        model.load_state_dict(resume['state_dict'])
        history = list(extra.get('history', []))
        start_epoch = int(extra['epoch']) + 1
        best_metric = [float(v) for v in extra.get('best_metric', best_metric)]
        elapsed_before = float(extra.get('elapsed_s', 0.0))
        counts = np.asarray(extra.get('class_cell_counts', counts), np.int64)
        weights = np.asarray(extra.get('class_weights', weights), np.float32)
    class_weights = torch.from_numpy(np.asarray(weights, np.float32))

    dataset = VolumeDataset(train_frames, config, options.augmentation, options.seed)
    steps_per_epoch = len(make_loader(dataset, options, 0))
    optimizer = make_optimizer(model, options)
    scheduler = make_scheduler(optimizer, options, steps_per_epoch * options.epochs)
    if resume is not None:
        optimizer.load_state_dict(resume['extra']['optimizer'])
        if scheduler is not None and resume['extra'].get('scheduler'):
            scheduler.load_state_dict(resume['extra']['scheduler'])

    print(f'training on {len(train_frames)} frames ({steps_per_epoch} batches of '
          f'{options.batch_size}), validating on {len(val_frames)}; {options.optimizer} lr '
          f'{options.lr:g}, {options.epochs} epochs, {torch.get_num_threads()} threads; '
          f'labelled cells per class {counts.tolist()}, ENet weights '
          f'{[round(float(w), 2) for w in weights]}', file=sys.stderr)
    started = time.perf_counter()
    for epoch in range(start_epoch, options.epochs):
        stats = train_one_epoch(model, make_loader(dataset, options, epoch), optimizer,
                                scheduler, class_weights, epoch, config.class_names,
                                options.progress)
        stats['epoch'] = epoch
        if val_frames:
            stats.update(validate(model, val_frames, config))
        # Best: the validation IoU over object classes; ties (or no validation) by the loss.
        metric = [stats.get(f'val_miou_{options.select}') or 0.0, -stats['loss']]
        elapsed = elapsed_before + time.perf_counter() - started
        stats['elapsed_s'] = elapsed
        history.append(stats)
        improved = metric > best_metric
        best_metric = max(best_metric, metric)
        summary = training_summary(options, sources, counts, weights, history, elapsed)
        extra = {'epoch': epoch, 'optimizer': optimizer.state_dict(),
                 'scheduler': scheduler.state_dict() if scheduler is not None else {},
                 'history': history, 'best_metric': best_metric, 'elapsed_s': elapsed,
                 'class_cell_counts': counts.tolist(),
                 'class_weights': [float(w) for w in weights], 'training': summary}
        save_checkpoint(last_path, model, class_names=config.class_names, rig=rig, extra=extra)
        if improved:
            save_checkpoint(best_path, model, class_names=config.class_names, rig=rig,
                            extra=extra)
            save_checkpoint(export_path, model, class_names=config.class_names, rig=rig,
                            extra={'training': summary, 'epoch': epoch})
        _log_epoch(stats, config.class_names, improved)
        if options.stop_after and epoch + 1 - start_epoch >= options.stop_after:
            print(f'stopping after epoch {epoch} (--stop-after {options.stop_after}); resume '
                  f'with --resume {last_path}', file=sys.stderr)
            break
        if options.max_minutes and elapsed > options.max_minutes * 60:
            print(f'stopping after epoch {epoch}: {elapsed / 60:.1f} min > --max-minutes '
                  f'{options.max_minutes}', file=sys.stderr)
            break
    elapsed = elapsed_before + time.perf_counter() - started
    if not export_path.exists():
        save_checkpoint(export_path, model, class_names=config.class_names, rig=rig,
                        extra={'training': training_summary(options, sources, counts, weights,
                                                            history, elapsed)})
    from volmap_ros.model import load_model
    best_model, _ = load_model(export_path)
    return TrainResult(best_model, history, best_path if best_path.exists() else None,
                       last_path, export_path, elapsed)


def _log_epoch(stats: dict[str, Any], class_names: Sequence[str], improved: bool) -> None:
    parts = [f'epoch {stats["epoch"]}', f'loss {stats["loss"]:.4f}',
             f'{stats["samples_per_s"]:.1f} samples/s', f'{stats["epoch_s"]:.0f} s']
    iou = stats.get('val_iou')
    if iou:
        shown = ' '.join(f'{n} {100 * v:.1f}' for n, v in iou.items() if v is not None)
        parts.append(f'val IoU % {shown}; objects {100 * (stats["val_miou_objects"] or 0):.1f}')
    if improved:
        parts.append('(best)')
    print('; '.join(parts), file=sys.stderr, flush=True)


# --------------------------------------------------------------------------- data

def frames_for(specs: Sequence[str], config: VolMapConfig, cache: Path | None,
               options: dict[str, Any], preset: str) -> list[LabelledFrame]:
    """Load the frames of ``specs``, through a ``.npz`` cache keyed by the specs if given."""
    key = json.dumps({'specs': list(specs), 'preset': preset,
                      'frames_per_seed': options['frames_per_seed'],
                      'density': options['density'], 'ego_body': options['ego_body'],
                      'label_topic': options['label_topic'],
                      'label_field': options['label_field']}, sort_keys=True)
    if cache is not None:
        key_path = cache.with_suffix('.json')
        if cache.exists() and key_path.exists() and key_path.read_text() == key:
            frames = load_frames(cache)
            print(f'{len(frames)} frames from the cache {cache}', file=sys.stderr)
            return frames
    started = time.perf_counter()
    frames = load_sources(specs, config, progress=True, **options)
    print(f'{len(frames)} frames of {", ".join(specs)} in {time.perf_counter() - started:.0f} s',
          file=sys.stderr)
    if cache is not None:
        save_frames(cache, frames)
        cache.with_suffix('.json').write_text(key)
    return frames


def _warn_held_out(specs: Sequence[str]) -> None:
    from volmap_ros.datasets import parse_ids
    for spec in specs:
        if spec.startswith('sim:'):
            seeds = parse_ids(spec[4:].split(':')[0])
            if max(seeds) >= HELD_OUT_SEEDS_FROM:
                print(f'warning: {spec} uses seeds >= {HELD_OUT_SEEDS_FROM}, the held-out test '
                      'range; the test figures will not be honest', file=sys.stderr)


# --------------------------------------------------------------------------- command line

def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_data_arguments(parser)
    parser.add_argument('--data', action='append', metavar='SPEC', required=True,
                        help='training frames, repeatable: sim:SEEDS[:FRAMES], bag:PATH, '
                             'kitti:DIR[:IDS], kitti-tracking:DIR[:SEQ[:FRAMES]], '
                             'semantickitti:DIR[:IDS], squeezeseg:PATH, '
                             'labelled:PATH (x, y, z, intensity, label[, ring, sensor] in the '
                             'vehicle frame), cache:FILE')
    parser.add_argument('--val', action='append', metavar='SPEC', default=[],
                        help='validation frames (same forms) for choosing the best epoch')
    parser.add_argument('--output', default='runs/train',
                        help='folder for last.pt, best.pt, model.pt, frame caches')
    parser.add_argument('--epochs', type=int, default=20)
    parser.add_argument('--batch-size', type=int, default=16)
    parser.add_argument('--optimizer', choices=('sgd', 'adam'), default='sgd',
                        help='sgd (the paper, momentum 0.9) or adam (AdamW)')
    parser.add_argument('--lr', type=float, default=1e-4, help='learning rate (paper: 1e-4)')
    parser.add_argument('--momentum', type=float, default=0.9)
    parser.add_argument('--weight-decay', type=float, default=1e-4)
    parser.add_argument('--schedule', choices=('cosine', 'step', 'constant'), default='cosine')
    parser.add_argument('--widths', default=','.join(map(str, DEFAULT_WIDTHS)),
                        help='the four U-Net level widths (default 12,24,48,96)')
    parser.add_argument('--seed', type=int, default=0, help='seed of init, shuffling, aug.')
    parser.add_argument('--loader-workers', type=int, default=0,
                        help='DataLoader processes for augmentation + encoding (default 0)')
    parser.add_argument('--resume', default='', help='continue from a last.pt')
    parser.add_argument('--init', default='', help='start from these weights (fine-tuning)')
    parser.add_argument('--max-minutes', type=float, default=0.0,
                        help='stop after the epoch that passes this wall-clock time')
    parser.add_argument('--stop-after', type=int, default=0,
                        help='run only this many epochs now (the schedule still spans '
                             '--epochs); continue later with --resume')
    parser.add_argument('--no-cache', action='store_true',
                        help='do not keep the loaded frames as .npz in the output folder')
    parser.add_argument('--rotate-deg', type=float, default=10.0,
                        help='augmentation: rotation about z within +-this (degrees)')
    parser.add_argument('--mirror-p', type=float, default=0.5,
                        help='augmentation: probability of mirroring y -> -y')
    parser.add_argument('--intensity-jitter', type=float, default=0.1,
                        help='augmentation: frame-wide intensity factor within 1 +- this')
    parser.add_argument('--intensity-noise', type=float, default=0.05,
                        help='augmentation: per-point multiplicative intensity noise (std)')
    parser.add_argument('--drop-sensor-p', type=float, default=0.25,
                        help='augmentation: probability of dropping 1..n-1 sensors')
    parser.add_argument('--intensity-log-jitter', type=float, default=0.0,
                        help='augmentation: a further intensity factor exp(U(-a, a)) (0: off)')
    parser.add_argument('--scale-jitter', type=float, default=0.0,
                        help='augmentation: coordinates scaled by U(1 - s, 1 + s) (0: off)')
    parser.add_argument('--point-dropout', type=float, default=0.0,
                        help='augmentation: drop a share U(0, p) of the points (0: off)')
    parser.add_argument('--ring-dropout', type=float, default=0.0,
                        help="augmentation: drop a share U(0, r) of each sensor's rings (0: off)")
    parser.add_argument('--select', choices=('objects', 'present'), default='objects',
                        help='best epoch by the validation mean IoU over all object classes '
                             '(objects: a class absent from the validation truth counts 0 once '
                             'predicted) or over those present in its truth (present)')
    parser.add_argument('--no-progress', action='store_true', help='no progress bar')


def options_from_args(args: argparse.Namespace) -> TrainOptions:
    try:
        widths = tuple(int(w) for w in args.widths.split(','))
    except ValueError:
        raise TrainingError(f'--widths: expected four integers, got {args.widths!r}') from None
    if len(widths) != 4:
        raise TrainingError(f'--widths: expected four integers, got {args.widths!r}')
    return TrainOptions(
        epochs=args.epochs, batch_size=args.batch_size, optimizer=args.optimizer, lr=args.lr,
        momentum=args.momentum, weight_decay=args.weight_decay, schedule=args.schedule,
        widths=widths, seed=args.seed, loader_workers=args.loader_workers,
        threads=args.threads,
        augmentation=Augmentation(args.rotate_deg, args.mirror_p, args.intensity_jitter,
                                  args.intensity_noise, args.drop_sensor_p,
                                  args.intensity_log_jitter, scale=args.scale_jitter,
                                  point_dropout=args.point_dropout,
                                  ring_dropout=args.ring_dropout),
        output=args.output, resume=args.resume, init=args.init, max_minutes=args.max_minutes,
        stop_after=args.stop_after, progress=not args.no_progress,
        select=getattr(args, 'select', 'objects'))


def run(args: argparse.Namespace) -> int:
    config = load_preset(args.preset)
    options = options_from_args(args)
    _warn_held_out(args.data)
    source_kwargs = source_options(args)
    output = Path(args.output)
    cache = None if args.no_cache else output / 'train_frames.npz'
    val_cache = None if args.no_cache else output / 'val_frames.npz'
    train_frames = frames_for(args.data, config, cache, source_kwargs, args.preset)
    val_frames = (frames_for(args.val, config, val_cache, source_kwargs, args.preset)
                  if args.val else [])
    sources = {'preset': args.preset, 'train': list(args.data), 'val': list(args.val),
               'frames_per_seed': args.frames_per_seed, 'density': args.density,
               'ego_body': not args.no_ego_body,
               'train_frames': len(train_frames),
               'val_frames': len(val_frames)}
    result = train(config, train_frames, val_frames, options, sources)
    print(f'done in {result.elapsed_s / 60:.1f} min; weights {result.export_path} '
          f'({os.path.getsize(result.export_path) / 1e6:.1f} MB)')
    return 0
