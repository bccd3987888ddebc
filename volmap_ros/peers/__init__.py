"""The peer networks of the paper's comparison (SqueezeSeg, PointNet++), one layer above core.

Each peer (:class:`~volmap_ros.peers.base.PeerNet`) brings its own projection of the fused
points, its network and its way back to labels on points; training, evaluation, the benchmark
and ``volmap compare`` run any of them, and VolMapNet, through the same code:
:data:`PEERS` and :func:`make_peer` (the registry), :func:`load_network` and
:func:`load_network_weights` (one checkpoint loader for every kind) and
:class:`~volmap_ros.peers.pipeline.PeerPipeline` (sensor clouds in, labelled points out).
"""

from volmap_ros.peers.base import PeerError, PeerNet, Projected
from volmap_ros.peers.registry import (check_network_fits, config_from_dict, load_network,
                                       load_network_weights, make_peer, MODEL_KINDS,
                                       network_from_checkpoint, network_with_options, PEERS,
                                       resolve_network_weights)

__all__ = ['check_network_fits', 'config_from_dict', 'load_network', 'load_network_weights',
           'make_peer', 'MODEL_KINDS', 'network_from_checkpoint', 'network_with_options',
           'PeerError', 'PeerNet', 'PEERS', 'Projected', 'resolve_network_weights']
