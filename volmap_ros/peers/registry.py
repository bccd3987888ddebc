"""The peer networks by kind, and the one checkpoint loader for every kind (VolMapNet too).

``PEERS`` maps a kind to its class, importing the peer's module on first use (so that a
checkout without one peer still runs the others, and the error names the missing file).
"""

from __future__ import annotations

import dataclasses
import importlib
import os
from pathlib import Path
from typing import Any, Iterator, Mapping, TYPE_CHECKING

from torch import nn

from volmap_ros.model import (check_finite, check_fits, checkpoint_kind, load_checkpoint,
                              model_from_checkpoint, resolve_weights, shipped_weights_path,
                              WeightsError)
from volmap_ros.peers.base import PeerError, PeerNet

if TYPE_CHECKING:
    from volmap_ros.config import VolMapConfig

PEER_MODULES = {
    'squeezeseg': ('volmap_ros.peers.squeezeseg', 'SqueezeSeg'),
    'pointnet2': ('volmap_ros.peers.pointnet2', 'PointNet2'),
}
"""Kind -> (module, class) of the peers shipped with the package."""

MODEL_KINDS = ('volmap',) + tuple(PEER_MODULES)
"""What ``--model`` of train, evaluate, bench and compare take (evaluate adds geometric)."""


class PeerRegistry(Mapping[str, type]):
    """kind -> PeerNet subclass; the shipped peers import lazily, tests may :meth:`register`."""

    def __init__(self) -> None:
        self._registered: dict[str, type] = {}

    def register(self, cls: type) -> type:
        """Add a PeerNet subclass under its KIND (returns it: usable as a decorator)."""
        if not (isinstance(cls, type) and issubclass(cls, PeerNet)) or not cls.KIND:
            raise PeerError(f'register: {cls!r} is not a PeerNet subclass with a KIND')
        if cls.KIND == 'volmap' or cls.KIND in PEER_MODULES:
            raise PeerError(f'register: kind {cls.KIND!r} is taken')
        self._registered[cls.KIND] = cls
        return cls

    def unregister(self, kind: str) -> None:
        self._registered.pop(kind, None)

    def __getitem__(self, kind: str) -> type:
        if kind in self._registered:
            return self._registered[kind]
        if kind not in PEER_MODULES:
            raise PeerError(f'unknown peer kind {kind!r}; known: {", ".join(self)}')
        module_name, class_name = PEER_MODULES[kind]
        try:
            module = importlib.import_module(module_name)
        except ModuleNotFoundError as exc:
            if exc.name != module_name:
                raise
            path = module_name.replace('.', '/') + '.py'
            raise PeerError(f'peer {kind!r} needs {path}, which this checkout does not have'
                            ) from None
        return getattr(module, class_name)

    def __contains__(self, kind: object) -> bool:
        return kind in PEER_MODULES or kind in self._registered

    def __iter__(self) -> Iterator[str]:
        return iter(list(PEER_MODULES) + list(self._registered))

    def __len__(self) -> int:
        return len(PEER_MODULES) + len(self._registered)


PEERS = PeerRegistry()


def _tuples(value: Any) -> Any:
    """Lists (as a checkpoint or YAML may give them) back into the tuples of a frozen config."""
    if isinstance(value, list):
        return tuple(_tuples(v) for v in value)
    return value


def config_from_dict(cls: type, data: Mapping[str, Any]) -> Any:
    """``cls.CONFIG_CLASS(**data)`` without ``'kind'``, lists as tuples; PeerError names an
    unknown or bad field."""
    config_class = cls.CONFIG_CLASS
    names = {f.name for f in dataclasses.fields(config_class)}
    fields = {k: _tuples(v) for k, v in data.items() if k != 'kind'}
    unknown = sorted(set(fields) - names)
    if unknown:
        raise PeerError(f'{cls.KIND}: unknown config field(s) {unknown}; the fields are '
                        f'{sorted(names)}')
    try:
        return config_class(**fields)
    except (TypeError, ValueError) as exc:
        raise PeerError(f'{cls.KIND}: bad config {fields}: {exc}') from None


def make_peer(kind: str, rig_config: 'VolMapConfig', **overrides: Any) -> PeerNet:
    """A fresh peer network of ``kind``: its preset default for the rig
    (``CONFIG_CLASS.for_rig``) with ``overrides`` replaced (PeerError names a bad one)."""
    cls = PEERS[kind]
    base = cls.CONFIG_CLASS.for_rig(rig_config)
    if overrides:
        base = config_from_dict(cls, {**dataclasses.asdict(base), **overrides})
    return cls(base)


def network_from_checkpoint(checkpoint: dict[str, Any], source: str = '<checkpoint>'
                            ) -> nn.Module:
    """The network (VolMapNet or a peer, by ``model_config['kind']``) with its weights, in eval
    mode."""
    kind = checkpoint_kind(checkpoint)
    if kind == 'volmap':
        return model_from_checkpoint(checkpoint, source)
    try:
        cls = PEERS[kind]
    except PeerError as exc:
        raise WeightsError(f'weights {source}: {exc}') from None
    try:
        model = cls(config_from_dict(cls, checkpoint['model_config']))
        model.load_state_dict(checkpoint['state_dict'])
    except (KeyError, RuntimeError, TypeError, ValueError) as exc:
        raise WeightsError(f'weights {source} do not match their {kind} config: {exc}') from None
    check_finite(model, source)
    return model.eval()


def network_with_options(checkpoint: dict[str, Any], options: Mapping[str, Any],
                         source: str = '<checkpoint>') -> nn.Module:
    """A peer's network with fields of its stored config replaced for inference (e.g.
    ``crf: False``, SqueezeSeg without its CRF), in eval mode. The stored weights the changed
    network has no place for (the CRF's compatibilities) are left out; one it needs and the
    file lacks is a WeightsError, as is VolMapNet (its config is its architecture)."""
    kind = checkpoint_kind(checkpoint)
    if kind == 'volmap':
        raise WeightsError(f'weights {source}: options {dict(options)} are for a peer config; '
                           'VolMapNet takes none at inference')
    try:
        cls = PEERS[kind]
        changed = {**checkpoint, 'model_config': {**checkpoint['model_config'], **options}}
        kept = cls(config_from_dict(cls, changed['model_config'])).state_dict().keys()
    except (KeyError, PeerError) as exc:
        raise WeightsError(f'weights {source}: {exc}') from None
    changed['state_dict'] = {k: v for k, v in checkpoint['state_dict'].items() if k in kept}
    return network_from_checkpoint(changed, source)


def load_network(path: str | os.PathLike) -> tuple[nn.Module, dict[str, Any]]:
    """Checkpoint file of any kind -> (network in eval mode, checkpoint dict)."""
    checkpoint = load_checkpoint(path)
    return network_from_checkpoint(checkpoint, str(path)), checkpoint


def resolve_network_weights(config: 'VolMapConfig', kind: str = 'volmap',
                            weights: str | os.PathLike | None = None) -> Path:
    """``weights`` if given; VolMapNet: :func:`volmap_ros.model.resolve_weights`; a peer: the
    weights shipped as ``weights/<kind>_<preset>.pt`` (``model.weights`` is VolMapNet's)."""
    if kind == 'volmap':
        return resolve_weights(config, weights)
    return Path(weights or shipped_weights_path(config.model.preset, kind))


def check_network_fits(model: nn.Module, checkpoint: dict[str, Any], config: 'VolMapConfig',
                       source: str) -> None:
    """:func:`volmap_ros.model.check_fits` for VolMapNet; a peer: its class names."""
    if not isinstance(model, PeerNet):
        check_fits(model, checkpoint, config, source)
        return
    names = tuple(checkpoint.get('class_names', ()))
    if names != tuple(config.class_names):
        raise WeightsError(f'weights {source} were trained for classes {list(names)} but '
                           f'class_names is {list(config.class_names)}')
    if model.num_classes != len(names):
        raise WeightsError(f'weights {source}: num_classes {model.num_classes} for '
                           f'{len(names)} class names')


def load_network_weights(config: 'VolMapConfig', kind: str = 'volmap',
                         weights: str | os.PathLike | None = None
                         ) -> tuple[nn.Module, dict[str, Any], Path]:
    """(network in eval mode, checkpoint, path) of ``kind``, checked to fit the rig; a
    checkpoint of another kind is WeightsError naming both."""
    path = resolve_network_weights(config, kind, weights)
    checkpoint = load_checkpoint(path)
    found = checkpoint_kind(checkpoint)
    if found != kind:
        raise WeightsError(f'weights {path} hold a {found!r} network, not {kind!r} (--model '
                           f'{found})')
    model = network_from_checkpoint(checkpoint, str(path))
    check_network_fits(model, checkpoint, config, str(path))
    return model, checkpoint, path
