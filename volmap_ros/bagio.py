"""rosbag2 (MCAP storage) reading and writing with ``rosbags``, free of rclpy.

Generic helpers only (:func:`open_writer`, :class:`BagWriter`, :func:`iter_messages`,
:func:`bag_topics`, :func:`make_header`), serving every bag tool; the simulator's own bag layout
is :mod:`volmap_ros.sim.bag`.
"""

from __future__ import annotations

from dataclasses import dataclass
import functools
import os
from pathlib import Path
import shutil
from typing import Any, Iterable, Iterator

from rosbags.interfaces import (Qos, QosDurability, QosHistory, QosLiveliness, QosReliability,
                                QosTime)
from rosbags.rosbag2 import Reader, StoragePlugin, Writer
from rosbags.rosbag2.enums import CompressionFormat, CompressionMode
from rosbags.typesys import get_typestore, Stores

from volmap_ros.errors import VolmapError
from volmap_ros.stamps import NS_PER_S

BAG_VERSION = 9
"""rosbag2 metadata version written (ROS 2 Jazzy's)."""
POINTCLOUD2 = 'sensor_msgs/msg/PointCloud2'
_INFINITE = QosTime(9223372036, 854775807)


class BagFormatError(VolmapError, ValueError):
    """A bag lacks what is asked of it, or its ground truth does not match its clouds."""


@functools.cache
def typestore() -> Any:
    """The shared ROS 2 Jazzy typestore (built on first use)."""
    return get_typestore(Stores.ROS2_JAZZY)


def qos(reliable: bool = True, transient_local: bool = False, depth: int = 10) -> Qos:
    """An offered QoS profile to record with a topic."""
    return Qos(QosHistory.KEEP_LAST, depth,
               QosReliability.RELIABLE if reliable else QosReliability.BEST_EFFORT,
               QosDurability.TRANSIENT_LOCAL if transient_local else QosDurability.VOLATILE,
               _INFINITE, _INFINITE, QosLiveliness.AUTOMATIC, _INFINITE, False)


LATCHED_QOS = qos(reliable=True, transient_local=True, depth=1)


def make_header(stamp: int, frame_id: str) -> Any:
    """A rosbags std_msgs/Header at ``stamp`` ns."""
    types = typestore().types
    sec, nanosec = divmod(int(stamp), NS_PER_S)
    return types['std_msgs/msg/Header'](
        stamp=types['builtin_interfaces/msg/Time'](sec=sec, nanosec=nanosec), frame_id=frame_id)


# --------------------------------------------------------------------------- generic writing

class BagWriter:
    """A rosbag2 bag (MCAP storage, version 9) being written; a context manager.

    Topics are added with :meth:`add_topic` and messages (rosbags typestore objects) written with
    :meth:`write`, which serialises them to CDR.
    """

    def __init__(self, path: str | os.PathLike, compress: bool = False) -> None:
        self.path = Path(path)
        if self.path.exists():
            raise FileExistsError(f'{self.path} exists; rosbag2 writes new bags only')
        self._writer = Writer(self.path, version=BAG_VERSION, storage_plugin=StoragePlugin.MCAP)
        if compress:
            self._writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
        self._writer.open()
        self._connections: dict[str, tuple[Any, str]] = {}
        self.counts: dict[str, int] = {}

    def add_topic(self, topic: str, msgtype: str, offered_qos: Qos | None = None) -> None:
        """Declare ``topic`` of ``msgtype`` (``sensor_msgs/msg/PointCloud2``)."""
        if topic in self._connections:
            raise ValueError(f'topic {topic} added twice')
        profile = offered_qos if offered_qos is not None else qos()
        connection = self._writer.add_connection(topic, msgtype, typestore=typestore(),
                                                 offered_qos_profiles=[profile])
        self._connections[topic] = (connection, msgtype)
        self.counts[topic] = 0

    def write(self, topic: str, log_time_ns: int, msg: Any) -> None:
        """Serialise ``msg`` and write it on ``topic`` at log time ``log_time_ns``."""
        try:
            connection, msgtype = self._connections[topic]
        except KeyError:
            raise KeyError(f'topic {topic} was not added; topics: {list(self._connections)}'
                           ) from None
        self._writer.write(connection, int(log_time_ns),
                           typestore().serialize_cdr(msg, msgtype))
        self.counts[topic] += 1

    def close(self) -> None:
        if self._writer is not None:
            self._writer.close()
            self._writer = None

    def __enter__(self) -> 'BagWriter':
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()


def clear_output(path: str | os.PathLike, overwrite: bool) -> Path:
    """Make room for a new bag at ``path``: FileExistsError if it exists and not ``overwrite``."""
    path = Path(path)
    if path.exists():
        if not overwrite:
            raise FileExistsError(f'{path} exists (use --overwrite to replace it)')
        shutil.rmtree(path)
    return path


def open_writer(path: str | os.PathLike, compress: bool = False) -> BagWriter:
    """A new MCAP bag at ``path`` (a folder that must not exist yet)."""
    return BagWriter(path, compress)


# --------------------------------------------------------------------------- generic reading

@dataclass
class BagMessage:
    """One message of a bag: topic, type, log time (ns) and the deserialised message."""

    topic: str
    msgtype: str
    log_time_ns: int
    msg: Any


def bag_topics(path: str | os.PathLike) -> dict[str, tuple[str, int]]:
    """Topic -> (message type, message count) of a bag."""
    with Reader(path) as reader:
        return {name: (info.msgtype or '', info.msgcount) for name, info in reader.topics.items()}


def iter_messages(path: str | os.PathLike, topics: Iterable[str] | None = None
                  ) -> Iterator[BagMessage]:
    """The messages of ``topics`` (all if None) in log-time order, deserialised.

    Raises BagFormatError if a requested topic is not in the bag.
    """
    store = typestore()
    with Reader(path) as reader:
        connections = reader.connections
        if topics is not None:
            wanted = set(topics)
            present = {c.topic for c in connections}
            missing = sorted(wanted - present)
            if missing:
                raise BagFormatError(f'{path}: no topic {missing[0]}; the bag has '
                                     f'{sorted(present)}')
            connections = [c for c in connections if c.topic in wanted]
        for connection, log_time, raw in reader.messages(connections=connections):
            yield BagMessage(connection.topic, connection.msgtype, log_time,
                             store.deserialize_cdr(raw, connection.msgtype))
