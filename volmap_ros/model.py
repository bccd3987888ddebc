"""VolMapNet: the lightweight U-Net of VolMap, and checkpoints that carry their config.

Three downsampling levels (max-pool 2 x 2), upsampling (nearest) followed by a 3 x 3 convolution
instead of a transposed convolution, skip connections by concatenation, a 1 x 1 classifier.
Works on any H x W: pooling rounds up and each upsampling targets its skip's exact size.

Cheaper variants (issue #25's sweep) are fields of :class:`VolMapNetConfig` whose defaults are
the network above, so that every checkpoint without them loads as before: depthwise-separable
or grouped 3 x 3 convolutions, a strided first level, fewer convolutions per level, the
decoder's reducing convolution before the upsampling.
"""

from __future__ import annotations

import dataclasses
from dataclasses import asdict, dataclass
import os
from pathlib import Path
from typing import Any, TYPE_CHECKING

import torch
from torch import nn
import torch.nn.functional as F  # noqa: N812

from volmap_ros.atomic import replacing
from volmap_ros.errors import VolmapError

if TYPE_CHECKING:
    from volmap_ros.config import VolMapConfig

CHECKPOINT_FORMAT = 'volmap_ros/checkpoint/1'


class WeightsError(VolmapError, RuntimeError):
    """A weights file is missing, unreadable or does not fit the configuration."""


class NetworkConfigError(VolmapError, ValueError):
    """A VolMapNetConfig field out of its range; the message names it."""


CONV_KINDS = ('full', 'separable')
"""``VolMapNetConfig.conv``: dense 3 x 3 convolutions (grouped by ``groups``), or depthwise
3 x 3 + pointwise 1 x 1 (one BatchNorm and ReLU after the pair)."""

VARIANT_FIELDS = ('conv', 'groups', 'stem_stride', 'level_convs', 'reduce_first')
"""The fields of the cheaper variants: a checkpoint's ``model_config`` names them only where
they differ from today's network."""


@dataclass(frozen=True)
class VolMapNetConfig:
    """Shape of the network: C input channels, K classes, the four level widths, and the
    variant fields (their defaults: the network of the shipped weights).

    The default widths are those of the shipped weights; training and the benchmark take them
    from here.
    """

    in_channels: int = 4
    num_classes: int = 6
    widths: tuple[int, ...] = (12, 24, 48, 96)
    point_hidden: int = 0
    """Hidden width of the point head (:class:`PointHead`); 0: no head, cells only."""
    point_features: int = 0
    """Its per-point inputs (len(POINT_FEATURES) with a head, 0 without)."""
    conv: str = 'full'
    """The 3 x 3 convolutions: one of :data:`CONV_KINDS`."""
    groups: int = 1
    """Groups of the dense 3 x 3 convolutions whose input and output widths it divides (the
    first, over the volume's C channels, stays dense where it does not divide C)."""
    stem_stride: int = 1
    """2: a strided 3 x 3 convolution halves the volume before the first level, and the
    decoder's last feature map is upsampled (bilinear) back to H x W, where the classifier and
    the point head read it; 1: every level as today."""
    level_convs: tuple[int, ...] = (2, 2, 2, 2)
    """3 x 3 convolutions of each level's block (encoder and decoder alike), finest first."""
    reduce_first: bool = False
    """The decoder's reducing 3 x 3 convolution before the upsampling (at the coarser level:
    a quarter of the cost) instead of after it."""

    def __post_init__(self) -> None:
        def fail(name: str, expected: str) -> None:
            raise NetworkConfigError(f'model config {name}: expected {expected}, got '
                                     f'{getattr(self, name)!r}')

        if len(self.widths) != 4 or min(self.widths) < 1:
            fail('widths', '4 level widths >= 1')
        if self.conv not in CONV_KINDS:
            fail('conv', f'one of {", ".join(CONV_KINDS)}')
        if self.groups < 1 or (self.groups > 1 and self.conv != 'full'):
            fail('groups', 'an integer >= 1 (> 1 with conv full only)')
        if any(w % self.groups for w in self.widths):
            fail('groups', f'a divisor of every width {tuple(self.widths)}')
        if self.stem_stride not in (1, 2):
            fail('stem_stride', '1 or 2')
        if len(self.level_convs) != 4 or min(self.level_convs) < 1:
            fail('level_convs', '4 counts >= 1, finest level first')

    @property
    def has_point_head(self) -> bool:
        return self.point_hidden > 0

    @classmethod
    def from_section(cls, section: dict[str, Any]) -> 'VolMapNetConfig':
        """The config of a checkpoint's ``model_config`` (:func:`network_section`): the fields
        it names, the defaults for those it does not (older checkpoints, today's network)."""
        defaults = cls()
        fields = {f.name: section.get(f.name, getattr(defaults, f.name))
                  for f in dataclasses.fields(cls)}
        return cls(in_channels=int(section['in_channels']),
                   num_classes=int(section['num_classes']),
                   widths=tuple(int(w) for w in section['widths']),
                   point_hidden=int(fields['point_hidden']),
                   point_features=int(fields['point_features']),
                   conv=str(fields['conv']), groups=int(fields['groups']),
                   stem_stride=int(fields['stem_stride']),
                   level_convs=tuple(int(n) for n in fields['level_convs']),
                   reduce_first=bool(fields['reduce_first']))


def variant_fields(options: dict[str, Any], names: tuple[str, ...] = VARIANT_FIELDS
                   ) -> dict[str, Any]:
    """``{field: value}`` of ``names`` (``volmap train --net-option``: :data:`VARIANT_FIELDS`),
    lists as tuples, checked by building a config of them; NetworkConfigError names an
    unknown field or a bad value."""
    unknown = sorted(set(options) - set(names))
    if unknown:
        raise NetworkConfigError(f'model config: unknown variant field(s) {unknown}; the '
                                 f'fields are {list(names)}')
    fields = {k: tuple(v) if isinstance(v, list) else v for k, v in options.items()}
    try:
        VolMapNetConfig(**fields)
    except TypeError as exc:
        raise NetworkConfigError(f'model config: {exc}') from None
    return fields


def _conv_bn_relu(cin: int, cout: int, conv: str = 'full', groups: int = 1,
                  stride: int = 1) -> nn.Sequential:
    """A 3 x 3 convolution (dense with ``groups``, or depthwise + pointwise), BN, ReLU; the
    convolution next to the BatchNorm, which the engines fold into it."""
    if conv == 'separable':
        return nn.Sequential(nn.Conv2d(cin, cin, 3, stride, padding=1, groups=cin, bias=False),
                             nn.Conv2d(cin, cout, 1, bias=False), nn.BatchNorm2d(cout),
                             nn.ReLU(inplace=True))
    groups = groups if cin % groups == 0 and cout % groups == 0 else 1
    return nn.Sequential(nn.Conv2d(cin, cout, 3, stride, padding=1, groups=groups, bias=False),
                         nn.BatchNorm2d(cout), nn.ReLU(inplace=True))


class DoubleConv(nn.Sequential):
    """Two 3 x 3 conv + BN + ReLU (``count`` of them in a variant, of its ``conv`` kind)."""

    def __init__(self, cin: int, cout: int, count: int = 2, conv: str = 'full',
                 groups: int = 1) -> None:
        super().__init__(*(_conv_bn_relu(cin if i == 0 else cout, cout, conv, groups)
                           for i in range(count)))


class Up(nn.Module):
    """Nearest upsampling to the skip's size, a 3 x 3 conv, concat with the skip, DoubleConv
    (``reduce_first``: the 3 x 3 conv before the upsampling, at the coarser level)."""

    def __init__(self, cin: int, cskip: int, cout: int, count: int = 2, conv: str = 'full',
                 groups: int = 1, reduce_first: bool = False) -> None:
        super().__init__()
        self.reduce = _conv_bn_relu(cin, cskip, conv, groups)
        self.fuse = DoubleConv(2 * cskip, cout, count, conv, groups)
        self.reduce_first = reduce_first

    def forward(self, x: torch.Tensor, skip: torch.Tensor) -> torch.Tensor:
        if self.reduce_first:
            x = F.interpolate(self.reduce(x), size=skip.shape[-2:], mode='nearest')
        else:
            x = self.reduce(F.interpolate(x, size=skip.shape[-2:], mode='nearest'))
        return self.fuse(torch.cat([x, skip], dim=1))


class PointHead(nn.Module):
    """Labels per point: each ROI point's own features joined with the decoder's last feature
    map at its cell, through one hidden layer: (M, P) + (B, F, H, W) -> (M, K) logits.

    The first layer over the concatenation [point features, cell features] is split in its
    two parts: ``cell`` (a 1 x 1 convolution over the whole map, run once per frame inside the
    network's graph: the *cell term*) and ``point`` (per point); their sum is what a linear
    layer over the concatenation gives. The per-point rest runs in the compiled point stage at
    inference (:mod:`volmap_ros.point_head`).
    """

    def __init__(self, point_features: int, cell_features: int, hidden: int,
                 num_classes: int) -> None:
        super().__init__()
        self.cell = nn.Conv2d(cell_features, hidden, 1)
        self.point = nn.Linear(point_features, hidden, bias=False)
        self.out = nn.Linear(hidden, num_classes)

    def start_as_cells(self, classifier: nn.Conv2d) -> bool:
        """Set the weights so that the head's logits are exactly the network's cell logits
        (``classifier``: its 1 x 1 classifier over the same features), so that training starts
        from the painting and refines it: 2 K hidden units carry z and -z (ReLU(z) - ReLU(-z)
        = z), their point weights 0, the rest start silent (output weights 0). False (left
        as initialised) where the head has fewer than 2 K hidden units."""
        classes, hidden = classifier.out_channels, self.out.in_features
        if hidden < 2 * classes:
            return False
        with torch.no_grad():
            weight, bias = classifier.weight[:, :, 0, 0], classifier.bias
            self.cell.weight[:2 * classes] = torch.cat([weight, -weight])[:, :, None, None]
            self.cell.bias[:2 * classes] = torch.cat([bias, -bias])
            self.point.weight[:2 * classes] = 0.0
            eye = torch.eye(classes)
            self.out.weight.zero_()
            self.out.weight[:, :2 * classes] = torch.cat([eye, -eye], dim=1)
            self.out.bias.zero_()
        return True

    def cell_term(self, features: torch.Tensor) -> torch.Tensor:
        """(B, F, H, W) decoder features -> (B, hidden, H, W) first-layer part of each cell."""
        return self.cell(features)

    def forward(self, cell_term: torch.Tensor, point_features: torch.Tensor) -> torch.Tensor:
        """(M, hidden) cell term at each point's cell, (M, P) point features -> (M, K)."""
        return self.out(F.relu(cell_term + self.point(point_features)))

    def point_logits(self, features: torch.Tensor, batch_index: torch.Tensor,
                     cell: torch.Tensor, point_features: torch.Tensor) -> torch.Tensor:
        """(B, F, H, W) decoder features, (M,) sample and (M,) flat cell of each point, (M, P)
        -> (M, K) logits (training, the eager reference)."""
        term = self.cell_term(features)
        term = term.flatten(2).permute(0, 2, 1)  # (B, H * W, hidden)
        return self(term[batch_index, cell], point_features)


class VolMapNet(nn.Module):
    """U-Net over the VolMap volume: (B, C, H, W) float -> (B, K, H, W) logits; with a point
    head (``config.point_hidden``) also the per-point logits (:class:`PointHead`)."""

    def __init__(self, config: VolMapNetConfig = VolMapNetConfig()) -> None:
        super().__init__()
        self.config = config
        w0, w1, w2, w3 = config.widths
        n0, n1, n2, n3 = config.level_convs
        kind = {'conv': config.conv, 'groups': config.groups}
        # The strided stem takes the volume to w0 channels at half resolution.
        self.stem = (_conv_bn_relu(config.in_channels, w0, stride=2, **kind)
                     if config.stem_stride == 2 else None)
        self.enc0 = DoubleConv(w0 if self.stem is not None else config.in_channels, w0, n0,
                               **kind)
        self.enc1 = DoubleConv(w0, w1, n1, **kind)
        self.enc2 = DoubleConv(w1, w2, n2, **kind)
        self.enc3 = DoubleConv(w2, w3, n3, **kind)
        self.up2 = Up(w3, w2, w2, n2, reduce_first=config.reduce_first, **kind)
        self.up1 = Up(w2, w1, w1, n1, reduce_first=config.reduce_first, **kind)
        self.up0 = Up(w1, w0, w0, n0, reduce_first=config.reduce_first, **kind)
        self.head = nn.Conv2d(w0, config.num_classes, 1)
        self.point_head = (PointHead(config.point_features, w0, config.point_hidden,
                                     config.num_classes) if config.has_point_head else None)

    @staticmethod
    def _down(x: torch.Tensor) -> torch.Tensor:
        return F.max_pool2d(x, 2, ceil_mode=True)

    def forward(self, x: torch.Tensor, return_features: bool = False,
                point_features: torch.Tensor | None = None,
                point_batch: torch.Tensor | None = None, point_cell: torch.Tensor | None = None
                ) -> torch.Tensor | tuple[torch.Tensor, torch.Tensor]:
        """(B, C, H, W) -> (B, K, H, W) logits; with ``return_features`` also the decoder's
        last feature map (B, widths[0], H, W), what the point head reads; with the points
        (``point_features`` (M, P), their frame ``point_batch`` (M,) and flat cell
        ``point_cell`` (M,): training) the point head's (M, K) logits instead."""
        size = x.shape[-2:]
        s0 = self.enc0(x if self.stem is None else self.stem(x))
        s1 = self.enc1(self._down(s0))
        s2 = self.enc2(self._down(s1))
        bottom = self.enc3(self._down(s2))
        x = self.up2(bottom, s2)
        x = self.up1(x, s1)
        features = self.up0(x, s0)
        if self.stem is not None:  # the classifier and the point head read every cell
            features = F.interpolate(features, size=size, mode='bilinear', align_corners=False)
        logits = self.head(features)
        if point_features is not None:
            return logits, self.point_head.point_logits(features, point_batch, point_cell,
                                                        point_features)
        return (logits, features) if return_features else logits

    def train(self, mode: bool = True) -> 'VolMapNet':
        """As nn.Module's, except that a frozen backbone (:meth:`freeze_backbone`) stays in
        eval mode: its BatchNorm statistics do not move while the head trains."""
        super().train(mode)
        if mode and getattr(self, 'frozen_backbone', False):
            for name, child in self.named_children():
                if name != 'point_head':
                    child.eval()
        return self

    def freeze_backbone(self) -> None:
        """Train the point head alone: every other weight fixed, BatchNorm in eval mode."""
        if self.point_head is None:
            raise ValueError('freeze_backbone: the network has no point head')
        self.frozen_backbone = True
        for name, parameter in self.named_parameters():
            parameter.requires_grad_(name.startswith('point_head.'))
        self.train(self.training)

    def head_inputs(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """(B, C, H, W) -> (cell logits (B, K, H, W), the point head's cell term
        (B, H, W, hidden), channels last: one contiguous row per cell for the point stage)."""
        logits, features = self(x, return_features=True)
        return logits, self.point_head.cell_term(features).permute(0, 2, 3, 1)

    def gflop(self, height: int, width: int) -> float:
        """Multiply-adds x 2 of one forward pass at H x W, in GFLOP (convolutions only)."""
        flop = 0

        def hook(module: nn.Module, _inputs: Any, output: torch.Tensor) -> None:
            nonlocal flop
            kernel = module.kernel_size[0] * module.kernel_size[1]
            flop += 2 * output.numel() * module.in_channels * kernel // module.groups

        handles = [m.register_forward_hook(hook) for m in self.modules()
                   if isinstance(m, nn.Conv2d)]
        was_training = self.training
        try:
            with torch.no_grad():
                self.eval()(torch.zeros(1, self.config.in_channels, height, width))
        finally:
            self.train(was_training)
            for handle in handles:
                handle.remove()
        return flop / 1e9


def network_section(model: nn.Module) -> dict[str, Any]:
    """A checkpoint's ``model_config``: ``asdict(model.config)``, led by ``'kind'`` for a peer
    network (its ``KIND``); a VolMapNet's has no ``'kind'`` (absent means ``'volmap'``)."""
    kind = getattr(model, 'KIND', '')
    section = asdict(model.config)
    if not kind and not section.get('point_hidden'):  # head-less: as before the head
        section.pop('point_hidden', None)
        section.pop('point_features', None)
    if not kind:  # today's network: its section as before the variants
        defaults = asdict(VolMapNetConfig())
        for name in VARIANT_FIELDS:
            if section[name] == defaults[name]:
                section.pop(name)
    return {'kind': kind, **section} if kind else section


def with_point_head(model: VolMapNet, hidden: int = 16, seed: int = 0) -> VolMapNet:
    """A copy of ``model`` with a point head: its own where it has one, else a fresh one of
    ``hidden`` units (seeded; for timing the head before one is trained)."""
    from volmap_ros.point_head import POINT_FEATURES

    if model.point_head is not None:
        return model
    generator_state = torch.get_rng_state()
    torch.manual_seed(seed)
    try:
        headed = VolMapNet(dataclasses.replace(model.config, point_hidden=hidden,
                                               point_features=len(POINT_FEATURES)))
    finally:
        torch.set_rng_state(generator_state)
    missing, unexpected = headed.load_state_dict(model.state_dict(), strict=False)
    assert not unexpected and all(k.startswith('point_head.') for k in missing)
    return headed.train(model.training)


def without_point_head(model: VolMapNet) -> VolMapNet:
    """A copy of ``model`` without its point head (the cells' classes painted on the points,
    as before the head: ``volmap bench --point-head both``)."""
    import copy

    bare = copy.deepcopy(model)
    bare.config = dataclasses.replace(model.config, point_hidden=0, point_features=0)
    bare.point_head = None
    return bare


def checkpoint_kind(checkpoint: dict[str, Any]) -> str:
    """The network kind a checkpoint holds: its ``model_config['kind']``, else ``'volmap'``."""
    section = checkpoint.get('model_config')
    return str(section.get('kind', 'volmap')) if isinstance(section, dict) else 'volmap'


def save_checkpoint(path: str | os.PathLike, model: nn.Module, *, class_names: tuple[str, ...],
                    rig: dict[str, Any], extra: dict[str, Any] | None = None) -> None:
    """Write weights with the network config, class names and the rig/grid they were trained on.

    ``model`` is a VolMapNet or a peer network (:mod:`volmap_ros.peers`; see
    :func:`network_section`). ``rig`` is :func:`volmap_ros.config.config_to_dict` of the
    training config; ``extra`` holds training state (optimizer, epoch, metrics) for resuming
    and the model card.
    """
    checkpoint = {
        'format': CHECKPOINT_FORMAT,
        'model_config': network_section(model),
        'class_names': list(class_names),
        'rig': rig,
        'state_dict': model.state_dict(),
        'extra': extra or {},
    }
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with replacing(path, path.with_suffix(path.suffix + '.tmp')) as tmp:
        torch.save(checkpoint, tmp)


def load_checkpoint(path: str | os.PathLike) -> dict[str, Any]:
    """Read a checkpoint written by :func:`save_checkpoint`; WeightsError if it is not one."""
    path = Path(path)
    if not path.is_file():
        raise WeightsError(f'weights file not found: {path}')
    try:
        checkpoint = torch.load(path, map_location='cpu', weights_only=True)
    except Exception as exc:  # noqa: BLE001 - torch raises many types for a corrupt file
        detail = ' '.join(str(exc).split())[:200] or type(exc).__name__
        raise WeightsError(f'weights file {path} is not a readable checkpoint ('
                           f'{type(exc).__name__}: {detail})') from None
    if not isinstance(checkpoint, dict) or checkpoint.get('format') != CHECKPOINT_FORMAT:
        raise WeightsError(f'weights file {path} is not a volmap_ros checkpoint '
                           f'(expected format {CHECKPOINT_FORMAT!r})')
    return checkpoint


def model_from_checkpoint(checkpoint: dict[str, Any], source: str = '<checkpoint>') -> VolMapNet:
    """Build the VolMapNet a checkpoint describes and load its weights (eval mode); a peer's
    checkpoint is WeightsError here (:func:`volmap_ros.peers.network_from_checkpoint` loads
    any kind)."""
    kind = checkpoint_kind(checkpoint)
    if kind != 'volmap':
        raise WeightsError(f'weights {source} hold a {kind!r} network, not VolMapNet (use '
                           f'--model {kind})')
    try:
        model = VolMapNet(VolMapNetConfig.from_section(checkpoint['model_config']))
        model.load_state_dict(checkpoint['state_dict'])
    except (KeyError, RuntimeError, TypeError, ValueError) as exc:
        raise WeightsError(f'weights {source} do not match their model config: {exc}') from None
    check_finite(model, source)
    return model.eval()


def check_finite(model: nn.Module, source: str) -> None:
    """WeightsError naming the first weight tensor with NaN or Inf values."""
    for name, tensor in model.state_dict().items():
        if tensor.is_floating_point() and not bool(torch.isfinite(tensor).all()):
            bad = int((~torch.isfinite(tensor)).sum())
            raise WeightsError(f'weights {source}: {name} holds {bad} NaN/Inf values of '
                               f'{tensor.numel()}; refusing them (a diverged training?)')


def load_model(path: str | os.PathLike) -> tuple[VolMapNet, dict[str, Any]]:
    """Checkpoint file -> (model in eval mode, checkpoint dict)."""
    checkpoint = load_checkpoint(path)
    return model_from_checkpoint(checkpoint, str(path)), checkpoint


def shipped_weights_path(preset: str, kind: str = 'volmap') -> Path:
    """The weights installed inside the package for a preset (cocoon, kitti): ``<preset>.pt``
    for VolMapNet, ``<kind>_<preset>.pt`` for a peer network."""
    name = f'{preset}.pt' if kind == 'volmap' else f'{kind}_{preset}.pt'
    return Path(__file__).resolve().parent / 'weights' / name


RIG_CHECKED = ('x_min', 'x_max', 'y_min', 'y_max', 'cell_size', 'channels', 'azimuth_fov_deg',
               'intensity_max')
"""The grid fields a checkpoint must share with the running configuration."""


def resolve_weights(config: 'VolMapConfig', weights: str | os.PathLike | None = None) -> Path:
    """The one weights rule: ``weights`` if given, else ``model.weights``, else the weights
    shipped in the package for ``model.preset``."""
    return Path(weights or config.model.weights or shipped_weights_path(config.model.preset))


def check_fits(model: VolMapNet, checkpoint: dict[str, Any], config: 'VolMapConfig',
               source: str) -> None:
    """WeightsError unless the checkpoint was trained for this configuration's volume.

    Checks the network's input channels and the class names, and (unless ``model.check_rig``
    is false) the grid the checkpoint records: the same weights on another cell size or ROI
    would run without complaint and label nonsense.
    """
    if model.config.in_channels != config.grid.channels:
        raise WeightsError(f'weights {source} take {model.config.in_channels} channels but '
                           f'grid.channels is {config.grid.channels}')
    names = tuple(checkpoint.get('class_names', ()))
    if names != tuple(config.class_names):
        raise WeightsError(f'weights {source} were trained for classes {list(names)} but '
                           f'class_names is {list(config.class_names)}')
    check_point_head(model, config, source)
    trained = (checkpoint.get('rig') or {}).get('grid') or {}
    if not config.model.check_rig or not trained:
        return
    for name in RIG_CHECKED:
        if name in trained and float(trained[name]) != float(getattr(config.grid, name)):
            raise WeightsError(f'weights {source} were trained with grid.{name} = {trained[name]}'
                               f' but the configuration has {getattr(config.grid, name)} (set '
                               'model.check_rig to false to run them anyway)')


def check_point_head(model: VolMapNet, config: 'VolMapConfig', source: str) -> None:
    """WeightsError where ``model.point_head`` is true but the weights have no point head, or
    where their head takes other point features than this code computes. Weights with a head
    run it whatever ``model.point_head`` says (it asks for one; the weights decide)."""
    from volmap_ros.point_head import POINT_FEATURES

    net = model.config
    if config.model.point_head and not net.has_point_head:
        raise WeightsError(f'model.point_head is true but the weights {source} have no point '
                           'head (train one: volmap train --point-head frozen --init '
                           f'{source}; or set model.point_head to false)')
    if net.has_point_head and net.point_features != len(POINT_FEATURES):
        raise WeightsError(f'weights {source}: the point head takes {net.point_features} point '
                           f'features, this version computes {len(POINT_FEATURES)}')


def load_weights(config: 'VolMapConfig', weights: str | os.PathLike | None = None
                 ) -> tuple[VolMapNet, dict[str, Any], Path]:
    """(model in eval mode, checkpoint, path) by :func:`resolve_weights`, checked to fit."""
    path = resolve_weights(config, weights)
    model, checkpoint = load_model(path)
    check_fits(model, checkpoint, config, str(path))
    return model, checkpoint, path
