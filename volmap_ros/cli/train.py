"""``volmap train``: train VolMapNet (or a peer: ``--model squeezeseg|pointnet2``) on simulated
drives, bags, KITTI or labelled bags.

One process, or several under torchrun (DistributedDataParallel; rank 0 writes)::

    torchrun --standalone --nproc_per_node 2 -m volmap_ros.cli train --data toy:1:24 ...

Every default comes from :class:`volmap_ros.learning.training.TrainOptions` (and its
:class:`volmap_ros.data.augment.Augmentation`); see :mod:`volmap_ros.learning.training`
for the recipe.
"""

from __future__ import annotations

import argparse
import dataclasses
import logging
import os
from pathlib import Path
import signal
from typing import Any, Sequence

from volmap_ros.cli.common import (add_data_arguments, ArgumentError, check_arguments,
                                   check_output_rule, check_readable_file, data_help, DATA_RULES,
                                   file_inputs, peer_options, resolve_preset, source_options,
                                   spec_inputs)
from volmap_ros.config import DEFAULT_CLASS_NAMES, load_preset, VolMapConfig
from volmap_ros.data.augment import Augmentation
from volmap_ros.data.paste import make_paste, parse_paste_counts, PasteOptions
from volmap_ros.data.run_frames import frames_for, warn_held_out
from volmap_ros.learning.distributed import DEVICES, DistContext, setup, teardown
from volmap_ros.learning.losses import CLASS_WEIGHTINGS, LOSSES
from volmap_ros.learning.training import (checkpoint_paths, POINT_HEAD_MODES, train,
                                          TrainingError, TrainOptions)
from volmap_ros.peers import PEERS
from volmap_ros.progress import print_summary, quiet

DEFAULTS = TrainOptions()
AUGMENTATION = Augmentation()
LOG = logging.getLogger(__name__)


AUGMENTATION_FLAGS = {
    'rotate_deg': ('--rotate-deg', 'rotation about z within +-this (degrees)'),
    'mirror_p': ('--mirror-p', 'probability of mirroring y -> -y'),
    'intensity_scale': ('--intensity-jitter', 'frame-wide intensity factor within 1 +- this'),
    'intensity_noise': ('--intensity-noise', 'per-point multiplicative intensity noise (std)'),
    'drop_sensor_p': ('--drop-sensor-p', 'probability of dropping 1..n-1 sensors'),
    'intensity_log_scale': ('--intensity-log-jitter',
                            'a further intensity factor exp(U(-a, a)) (0: off)'),
    'scale': ('--scale-jitter', 'coordinates scaled by U(1 - s, 1 + s) (0: off)'),
    'point_dropout': ('--point-dropout', 'drop a share U(0, p) of the points (0: off)'),
    'ring_dropout': ('--ring-dropout', "drop a share U(0, r) of each sensor's rings (0: off)"),
}
"""Augmentation field -> its flag and help: the one place where flags (``--intensity-jitter``,
``--intensity-log-jitter``, ``--scale-jitter``, documented and in scripts) and fields differ."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_data_arguments(parser)
    parser.add_argument('--data', action='append', metavar='SPEC', required=True,
                        help=data_help('training frames'))
    parser.add_argument('--val', action='append', metavar='SPEC', default=[],
                        help='validation frames (same forms) for choosing the best epoch')
    parser.add_argument('--output', default=DEFAULTS.output,
                        help='folder for last.pt, best.pt, model.pt, frame caches')
    parser.add_argument('--epochs', type=int, default=DEFAULTS.epochs)
    parser.add_argument('--batch-size', type=int, default=DEFAULTS.batch_size,
                        help='global batch (default %(default)s)')
    parser.add_argument('--optimizer', choices=('sgd', 'adam'), default=DEFAULTS.optimizer,
                        help='sgd (the paper, momentum 0.9) or adam (AdamW)')
    parser.add_argument('--lr', type=float, default=DEFAULTS.lr,
                        help='learning rate (default and paper: %(default)s)')
    parser.add_argument('--momentum', type=float, default=DEFAULTS.momentum)
    parser.add_argument('--weight-decay', type=float, default=DEFAULTS.weight_decay)
    parser.add_argument('--schedule', choices=('cosine', 'step', 'constant'),
                        default=DEFAULTS.schedule)
    parser.add_argument('--model', choices=('volmap', *PEERS), default=DEFAULTS.model,
                        help='the network: VolMapNet (default) or a peer of the paper (its '
                             'own projection, volmap_ros.peers)')
    parser.add_argument('--peer-option', action='append', default=[], metavar='KEY=VALUE',
                        help="a field of the peer's config (e.g. crf=false, rows=32), over "
                             'its preset default; repeat for several')
    parser.add_argument('--widths', default=','.join(map(str, DEFAULTS.widths)),
                        help='the four U-Net level widths (default %(default)s)')
    parser.add_argument('--net-option', action='append', default=[], metavar='KEY=VALUE',
                        help='a variant field of VolMapNet (conv=separable, groups=2, '
                             'stem_stride=2, level_convs=[1,2,2,2], reduce_first=true), kept '
                             "in the checkpoint's model_config; repeat for several")
    parser.add_argument('--point-head', choices=POINT_HEAD_MODES, default=None,
                        help='add a point head (labels per point): joint (train all) or frozen '
                             '(train the head alone on the --init weights, BatchNorm fixed)')
    parser.add_argument('--point-loss-weight', type=float, default=DEFAULTS.point_loss_weight,
                        help='the point loss over the cell loss (default %(default)s)')
    parser.add_argument('--point-hidden', type=int, default=DEFAULTS.point_hidden,
                        help="the point head's hidden width (default %(default)s; the compiled "
                             'point stage is built for 16)')
    parser.add_argument('--distill', default=DEFAULTS.distill, metavar='TEACHER.pt',
                        help='also learn the class distributions of this VolMapNet checkpoint '
                             '(knowledge distillation: a cheaper variant from the shipped '
                             'weights)')
    parser.add_argument('--distill-weight', type=float, default=DEFAULTS.distill_weight,
                        help="the distillation term's weight (default %(default)s)")
    parser.add_argument('--distill-temperature', type=float,
                        default=DEFAULTS.distill_temperature,
                        help='the softmax temperature of distillation (default %(default)s)')
    parser.add_argument('--seed', type=int, default=DEFAULTS.seed,
                        help='seed of init, shuffling, aug.')
    parser.add_argument('--loader-workers', type=int, default=DEFAULTS.loader_workers,
                        help='DataLoader processes for augmentation + encoding')
    parser.add_argument('--resume', default=DEFAULTS.resume,
                        help='continue from a last.pt (mid-epoch ones too: same step, same RNG)')
    parser.add_argument('--checkpoint-every', type=int, default=DEFAULTS.checkpoint_every,
                        metavar='K', help='also write last.pt every K optimiser steps (0: at '
                        'epoch ends only; SIGTERM/SIGINT always write one)')
    parser.add_argument('--checkpoint-minutes', type=float,
                        default=DEFAULTS.checkpoint_minutes, metavar='M',
                        help='also write last.pt at the first step after M minutes since the '
                        'last one (0: off; for slow networks such as PointNet++)')
    parser.add_argument('--device', choices=DEVICES, default=DEFAULTS.device,
                        help='cpu (gloo under torchrun) or cuda (nccl, one GPU per rank)')
    parser.add_argument('--trace', default=DEFAULTS.trace, metavar='DIR',
                        help="write each rank's frames and gradient checksums to DIR "
                             '(debugging a sharding; the tests)')
    parser.add_argument('--init', default=DEFAULTS.init,
                        help='start from these weights (fine-tuning)')
    parser.add_argument('--max-minutes', type=float, default=DEFAULTS.max_minutes,
                        help='stop after the epoch that passes this wall-clock time')
    parser.add_argument('--stop-after', type=int, default=DEFAULTS.stop_after,
                        help='run only this many epochs now (the schedule still spans '
                             '--epochs); continue later with --resume')
    parser.add_argument('--no-cache', action='store_true',
                        help='do not keep the loaded frames as .npz in the output folder')
    for field, (flag, text) in AUGMENTATION_FLAGS.items():
        parser.add_argument(flag, type=float, default=getattr(AUGMENTATION, field),
                            help=f'augmentation: {text}')
    parser.add_argument('--paste-bank', default=DEFAULTS.paste.bank, metavar='FILE',
                        help='paste augmentation: the object bank (volmap bank --output)')
    parser.add_argument('--paste', default='', metavar='CLASS=N[,CLASS=N...]',
                        help='paste augmentation: at most N bank instances of CLASS per scan, '
                             'e.g. pedestrian=6,cyclist=4,car=2 (default: off)')
    parser.add_argument('--paste-p', type=float, default=DEFAULTS.paste.probability,
                        help='paste augmentation: the probability that a scan gets pastes')
    parser.add_argument('--select', choices=('objects', 'present'), default=DEFAULTS.select,
                        help='best epoch by the validation mean IoU over all object classes '
                             '(objects: a class absent from the validation truth counts 0 once '
                             'predicted) or over those present in its truth (present)')
    add_rare_class_arguments(parser)
    parser.add_argument('--no-progress', action='store_true',
                        help='deprecated (use --quiet, which also hides the info logs): no '
                             'progress bars')


def add_rare_class_arguments(parser: argparse.ArgumentParser) -> None:
    """The loss and sampling options for rare classes (volmap_ros.learning.losses, .balance);
    their defaults train as before."""
    parser.add_argument('--loss', choices=LOSSES, default=DEFAULTS.loss,
                        help='ce: weighted cross-entropy (default); focal: ce x (1 - p_t)^gamma; '
                             'lovasz: Lovasz-softmax (a mean-IoU surrogate); ce+lovasz: the sum')
    parser.add_argument('--focal-gamma', type=float, default=DEFAULTS.focal_gamma,
                        help="focal loss's exponent (default %(default)s; 0: ce)")
    parser.add_argument('--class-weights', choices=CLASS_WEIGHTINGS,
                        default=DEFAULTS.class_weights,
                        help='class weights of the cross-entropy: enet 1/ln(1.02 + p) (default),'
                             ' sqrt-inverse 1/sqrt(p) (mean 1 over the cells), none')
    parser.add_argument('--class-weight-cap', type=float, default=DEFAULTS.class_weight_cap,
                        metavar='C', help='cap the class weights at C (default 0: no cap)')
    parser.add_argument('--balance-frames', type=float, default=DEFAULTS.balance_frames,
                        metavar='T', help='repeat-factor sampling: a frame holding a class '
                        'found in a share f < T of the frames is seen sqrt(T / f) times per '
                        'epoch on average (default 0: off; e.g. 0.3)')


TRAIN_RULES = {
    **DATA_RULES, 'epochs': 'count', 'batch_size': 'count', 'lr': 'positive',
    'momentum': 'fraction', 'weight_decay': 'non_negative', 'loader_workers': 'natural',
    'max_minutes': 'non_negative', 'stop_after': 'natural', 'rotate_deg': 'non_negative',
    'mirror_p': 'probability', 'intensity_jitter': 'fraction',
    'intensity_noise': 'non_negative', 'drop_sensor_p': 'probability',
    'intensity_log_jitter': 'non_negative', 'scale_jitter': 'fraction',
    'point_dropout': 'fraction', 'ring_dropout': 'fraction', 'checkpoint_every': 'natural',
    'checkpoint_minutes': 'non_negative',
    'paste_p': 'probability', 'focal_gamma': 'non_negative', 'class_weight_cap': 'non_negative',
    'balance_frames': 'probability', 'point_loss_weight': 'non_negative', 'point_hidden': 'count',
    'distill_weight': 'positive', 'distill_temperature': 'positive'}
"""Option -> the check of :func:`volmap_ros.cli.common.check_arguments`."""


def check_train_arguments(args: argparse.Namespace) -> None:
    """ArgumentError naming the first impossible option; nothing is read or written."""
    check_arguments(args, TRAIN_RULES)
    check_readable_file('--resume', args.resume)
    check_readable_file('--init', args.init)
    check_readable_file('--distill', args.distill)
    check_readable_file('--paste-bank', args.paste_bank)
    if bool(args.paste) != bool(args.paste_bank):
        raise ArgumentError('--paste and --paste-bank go together: the counts per class and '
                            'the object bank they are drawn from')
    output = Path(args.output)
    if output.exists() and not output.is_dir():
        raise ArgumentError(f'--output {args.output}: exists and is not a folder')
    parent = output
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir() or not os.access(parent, os.W_OK | os.X_OK):
        raise ArgumentError(f'--output {args.output}: cannot be written ({parent} is not a '
                            'writable folder)')
    check_output_rule({'--output': written_paths(args), '--trace': args.trace},
                      spec_inputs('--data', args.data) + spec_inputs('--val', args.val)
                      + file_inputs(init=args.init, preset=args.preset, resume=resumed_from(args),
                                    paste_bank=args.paste_bank, distill=args.distill))


def written_paths(args: argparse.Namespace) -> list[str]:
    """What train writes into ``--output``: the checkpoints and (unless ``--no-cache``) the
    frame caches with their keys and shard folders."""
    output = Path(args.output)
    caches = [] if args.no_cache else [
        output / f'{name}{suffix}' for name in ('train_frames', 'val_frames')
        for suffix in ('.npz', '.json', '')]
    return [str(path) for path in (*checkpoint_paths(output), *caches)]


def resumed_from(args: argparse.Namespace) -> str:
    """``--resume`` as an input of the output rule: not when it is the run's own ``last.pt``
    in ``--output``, which resuming continues and replaces by design."""
    last = checkpoint_paths(args.output)[0]
    if args.resume and Path(args.resume).resolve() == last.resolve():
        return ''
    return args.resume


def net_options(entries: list[str]) -> dict[str, Any]:
    """``--net-option KEY=VALUE`` entries -> VolMapNet's variant fields, checked
    (:func:`volmap_ros.model.variant_fields`; its error names a bad one)."""
    from volmap_ros.model import variant_fields

    return variant_fields(peer_options(entries, '--net-option'))


def augmentation_from_args(args: argparse.Namespace) -> Augmentation:
    """The :class:`Augmentation` of the flags of :data:`AUGMENTATION_FLAGS`."""
    return Augmentation(**{field: getattr(args, flag[2:].replace('-', '_'))
                           for field, (flag, _) in AUGMENTATION_FLAGS.items()})


def paste_from_args(args: argparse.Namespace, class_names: Sequence[str]) -> PasteOptions:
    """The :class:`PasteOptions` of ``--paste``, ``--paste-bank`` and ``--paste-p`` (off
    without ``--paste``); PasteError names a malformed entry or a class not in
    ``class_names``."""
    if not args.paste:
        return PasteOptions()
    return PasteOptions(bank=args.paste_bank,
                        counts=parse_paste_counts(args.paste, class_names),
                        probability=args.paste_p)


def options_from_args(args: argparse.Namespace, config: VolMapConfig | None = None
                      ) -> TrainOptions:
    try:
        widths = tuple(int(w) for w in args.widths.split(','))
    except ValueError:
        raise TrainingError(f'--widths: expected four integers, got {args.widths!r}') from None
    if len(widths) != 4 or min(widths) < 1:
        raise TrainingError(f'--widths: expected four integers >= 1, got {args.widths!r}')
    return TrainOptions(
        epochs=args.epochs, batch_size=args.batch_size, optimizer=args.optimizer, lr=args.lr,
        momentum=args.momentum, weight_decay=args.weight_decay, schedule=args.schedule,
        widths=widths, seed=args.seed, loader_workers=args.loader_workers,
        threads=args.threads,
        augmentation=augmentation_from_args(args),
        paste=paste_from_args(args, config.class_names if config else DEFAULT_CLASS_NAMES),
        output=args.output, resume=args.resume, init=args.init, max_minutes=args.max_minutes,
        stop_after=args.stop_after, device=args.device, checkpoint_every=args.checkpoint_every,
        checkpoint_minutes=args.checkpoint_minutes,
        trace=args.trace, select=args.select, model=args.model,
        peer=peer_options(args.peer_option), net=net_options(args.net_option),
        loss=args.loss, focal_gamma=args.focal_gamma,
        class_weights=args.class_weights, class_weight_cap=args.class_weight_cap,
        balance_frames=args.balance_frames, point_head=args.point_head or '',
        point_loss_weight=args.point_loss_weight, point_hidden=args.point_hidden,
        distill=args.distill, distill_weight=args.distill_weight,
        distill_temperature=args.distill_temperature)


NO_PROGRESS_DEPRECATED = ('--no-progress is deprecated; use --quiet (no progress bars, no info '
                          'logs) or VOLMAP_PROGRESS=0 (no bars)')
"""The warning of the flag that scripts from before ``--quiet`` still pass."""


def run(args: argparse.Namespace) -> int:
    """``volmap train``; the deprecated ``--no-progress`` still hides the bars, with a warning."""
    if args.no_progress:
        LOG.warning(NO_PROGRESS_DEPRECATED)
    with quiet(args.no_progress):
        return _train(args)


def _train(args: argparse.Namespace) -> int:
    """Join the process group (under torchrun), train, leave it."""
    check_train_arguments(args)
    config = load_preset(resolve_preset(args, list(args.data) + list(args.val)))
    options = options_from_args(args, config)
    if options.peer and options.model == 'volmap':
        raise TrainingError('--peer-option is for a peer network (--model squeezeseg or '
                            'pointnet2); VolMapNet takes --widths')
    if options.net and options.model != 'volmap':
        raise TrainingError('--net-option is for VolMapNet; a peer network takes '
                            '--peer-option')
    if options.paste.enabled:
        make_paste(options.paste, config)  # a class the bank lacks fails now, not after loading
    if options.checkpoint_every < 0:
        raise TrainingError(f'--checkpoint-every must be >= 0, got {options.checkpoint_every}')
    context = setup(options.device)
    try:
        return _run(args, config, options, context)
    finally:
        teardown()


def _run(args: argparse.Namespace, config: VolMapConfig, options: TrainOptions,
         context: DistContext) -> int:
    """Load the frames (through the shared cache) and train; rank 0 prints the result."""
    if not context.is_main:
        logging.getLogger().setLevel(logging.WARNING)
        options = dataclasses.replace(options, progress=False)
    warn_held_out(args.data)
    source_kwargs = source_options(args)
    output = Path(args.output)
    cache = None if args.no_cache else output / 'train_frames.npz'
    val_cache = None if args.no_cache else output / 'val_frames.npz'
    # Rank 0 validates: the other ranks need no validation frames.
    train_frames = frames_for(args.data, config, cache, source_kwargs, args.preset,
                              context.rank, context.world_size)
    val_frames = (frames_for(args.val, config, val_cache, source_kwargs, args.preset)
                  if args.val and context.is_main else [])
    sources = {'preset': args.preset, 'train': list(args.data), 'val': list(args.val),
               'frames_per_seed': args.frames_per_seed, 'density': args.density,
               'ego_body': not args.no_ego_body,
               'train_frames': len(train_frames),
               'val_frames': len(val_frames)}
    result = train(config, train_frames, val_frames, options, sources, context)
    if result.interrupted:
        if context.is_main:
            print(f'stopped by {result.interrupted}: state in {result.last_path}; continue '
                  f'with --resume {result.last_path}')
        signum = getattr(signal, result.interrupted, None)
        return 128 + int(signum) if signum is not None else 1
    if context.is_main:
        print(f'weights {result.export_path} '
              f'({os.path.getsize(result.export_path) / 1e6:.1f} MB)')
        # The epochs' own counts: the last short batch is dropped, a resumed run has more.
        samples = sum(int(epoch.get('samples', len(train_frames))) for epoch in result.history)
        print_summary('train', samples, 'samples', result.elapsed_s,
                      f'{len(train_frames)} frames, {len(result.history)} epochs')
    return 0
