"""rosbag2 (MCAP storage) reading and writing with ``rosbags``, free of rclpy.

Generic helpers only (:func:`open_writer`, :class:`BagWriter`, :func:`iter_messages`,
:func:`bag_topics`, :func:`make_header`), serving every bag tool; the simulator's own bag layout
is :mod:`volmap_ros.sim.bag`.

Nothing lost, nothing silent:

* A bag is written into a hidden staging folder beside its destination and moved into place only
  when complete (:class:`BagWriter`): a crash, a full disk or Ctrl-C leaves the old bag (or
  nothing), never half a bag; an existing destination is replaced only then, with ``overwrite``.
* Every bag written carries CRC-32s (rosbags writes none): of each chunk's records, of the data
  section and of the summary (:func:`volmap_ros.mcap_check.add_crcs`). Readers check them
  (:func:`verify_integrity` before reading; rosbags checks the chunk CRCs as it decompresses), so
  a flipped byte is an error, not a silently changed message. The byte-level checks are
  :mod:`volmap_ros.mcap_check`.
* Every failure to read a bag (missing or malformed ``metadata.yaml``, a truncated or corrupt
  MCAP) is a :class:`volmap_ros.mcap_check.BagFormatError` naming the file, the offset where
  known and what was wrong.
  With ``salvage`` the readers instead yield the messages that can still be read (every chunk
  whose CRC holds, up to the first unreadable record) and report what was lost.
"""

from __future__ import annotations

from contextlib import contextmanager
from dataclasses import dataclass
import functools
import logging
import os
from pathlib import Path
import re
import shutil
import tempfile
from typing import Any, Iterable, Iterator

from rosbags.interfaces import (Qos, QosDurability, QosHistory, QosLiveliness, QosReliability,
                                QosTime)
from rosbags.rosbag2 import Reader, StoragePlugin, Writer
from rosbags.rosbag2.enums import CompressionFormat, CompressionMode
from rosbags.typesys import get_typestore, Stores

from volmap_ros.errors import OutputError
from volmap_ros.mcap_check import (add_crcs, BagFormatError, check_crcs, DamagedBagError,
                                   IntegrityReport, scan_mcap)
from volmap_ros.stamps import ns_to_sec_nanosec

BAG_VERSION = 9
"""rosbag2 metadata version written (ROS 2 Jazzy's)."""
POINTCLOUD2 = 'sensor_msgs/msg/PointCloud2'
_INFINITE = QosTime(9223372036, 854775807)
STAGING_PREFIX = '.volmap-partial-'
"""Prefix of the hidden folder a bag is written into before it is moved into place: its full
name is ``PREFIX<bag name>-<pid of the writer>-<8 random characters>``."""
LOG = logging.getLogger(__name__)


class BagPathError(BagFormatError, FileNotFoundError):
    """A path names no bag (:func:`check_bag_path`); names what is missing there."""


class OutputExistsError(OutputError, FileExistsError):
    """The output exists and replacing it was not asked for."""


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
    sec, nanosec = ns_to_sec_nanosec(stamp)
    return types['std_msgs/msg/Header'](
        stamp=types['builtin_interfaces/msg/Time'](sec=sec, nanosec=nanosec), frame_id=frame_id)


# --------------------------------------------------------------------------- generic writing

class BagWriter:
    """A rosbag2 bag (MCAP storage, version 9) being written; a context manager.

    Topics are added with :meth:`add_topic` and messages (rosbags typestore objects) written with
    :meth:`write`, which serialises them to CDR.
    """

    def __init__(self, path: str | os.PathLike, compress: bool = False,
                 overwrite: bool = False) -> None:
        self.path = Path(path)
        self.overwrite = overwrite
        check_output(self.path, overwrite)
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            remove_leftover_staging(self.path)
            self._staging = Path(tempfile.mkdtemp(
                prefix=f'{STAGING_PREFIX}{self.path.name}-{os.getpid()}-', dir=self.path.parent))
        except OSError as error:
            raise OutputError(f'{self.path}: cannot write here: {error.strerror or error}'
                              ) from None
        self._writer: Any = None
        try:
            self._writer = Writer(self._staging / self.path.name, version=BAG_VERSION,
                                  storage_plugin=StoragePlugin.MCAP)
            if compress:
                self._writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
            self._writer.open()
        except BaseException:
            self.abort()
            raise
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
        try:
            self._writer.write(connection, int(log_time_ns),
                               typestore().serialize_cdr(msg, msgtype))
        except OSError as error:  # a full disk: nothing is left at path (see __exit__)
            raise OutputError(f'{self.path}: could not be written ({error.strerror or error}); '
                              'it is left as it was') from None
        self.counts[topic] += 1

    def close(self) -> None:
        """Finish the bag: write its summary and CRCs, then move it into place.

        Raises OutputError (the staging folder is removed, an older bag at ``path`` is kept)
        when the bag cannot be completed, for example on a full disk.
        """
        if self._writer is None:
            return
        writer, self._writer = self._writer, None
        staged = self._staging / self.path.name
        try:
            writer.close()
            for mcap in sorted(staged.glob('*.mcap')):
                add_crcs(mcap)
            check_output(self.path, self.overwrite)
            if self.path.exists():
                old = self._staging / (self.path.name + '.old')
                os.replace(self.path, old)
            os.replace(staged, self.path)
        except OSError as error:
            raise OutputError(f'{self.path}: could not be written '
                              f'({error.strerror or error}); it is left as it was') from None
        finally:
            self.abort()

    def abort(self) -> None:
        """Drop the bag being written (the staging folder); ``path`` stays as it was."""
        self._writer = None
        shutil.rmtree(self._staging, ignore_errors=True)

    def __enter__(self) -> 'BagWriter':
        return self

    def __exit__(self, exc_type: Any, *exc: Any) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abort()


PathOption = tuple[str, 'str | os.PathLike[str]']
"""A path a command reads or writes and what names it there (``--json``, ``IN``, ``--data
bag:e2``; '' for none): the words of :func:`check_paths`' message."""


def check_paths(outputs: Iterable[PathOption], inputs: Iterable[PathOption]) -> None:
    """The one output rule of every command that writes, checked before any work.

    An output may never be, contain or lie inside any input of the same command (all paths
    resolved through symlinks), lie inside a bag folder (one with ``metadata.yaml``) or be a
    bare bag file (``.mcap``), and no two outputs may be the same path. Changes nothing.

    Raises:
        OutputError: naming the first output that breaks the rule, and the input or bag it
            would overwrite.
    """
    sources = [(label, Path(path), Path(path).resolve()) for label, path in inputs]
    seen: dict[Path, str] = {}
    for label, path in outputs:
        where = f'{label} {path}' if label else str(path)
        target = Path(path).resolve()
        for source_label, source, resolved in sources:
            relation = ('is that path' if target == resolved
                        else 'lies inside it' if resolved in target.parents
                        else 'contains it' if target in resolved.parents else '')
            if relation:
                named = f'{source_label} {source}' if source_label else str(source)
                raise OutputError(f'{where}: would overwrite the input {named}: the output '
                                  f'{relation}; nothing was written, choose another path')
        bag = next((folder for folder in target.parents
                    if (folder / 'metadata.yaml').is_file()), None)
        if bag is not None:
            raise OutputError(f'{where}: lies inside the bag {bag}; nothing was written, '
                              'choose a path outside it')
        if target.suffix == BAG_FILE_SUFFIX and target.is_file():
            raise OutputError(f'{where}: is a bag file; nothing was written, choose another '
                              'path')
        if target in seen:
            raise OutputError(f'{where}: is also the output {seen[target]}; choose two paths')
        seen[target] = where


def _process_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process
        return True
    return True


def remove_leftover_staging(path: str | os.PathLike) -> list[Path]:
    """Remove the staging folders of bag ``path`` whose writer's process is gone (a run killed
    before its bag was complete: SIGKILL, SIGTERM, a power cut), saying so in one log line each;
    those of live processes (another run writing the same bag now) are kept. -> the removed."""
    path = Path(path)
    pattern = re.compile(rf'{re.escape(STAGING_PREFIX + path.name)}-(\d+)-[a-z0-9_]{{8}}')
    removed = []
    for folder in sorted(path.parent.glob(f'{STAGING_PREFIX}*')):
        match = pattern.fullmatch(folder.name)
        if match is None or not folder.is_dir() or _process_alive(int(match.group(1))):
            continue
        shutil.rmtree(folder, ignore_errors=True)
        removed.append(folder)
        LOG.warning(f'{path}: removed {folder.name}, the unfinished bag of an earlier run that '
                    f'ended before completing it (process {match.group(1)} is gone)')
    return removed


def check_output(path: str | os.PathLike, overwrite: bool,
                 inputs: Iterable[str | os.PathLike] = ()) -> Path:
    """Check that a new bag can go to ``path``, changing nothing; returns ``path``.

    Raises:
        OutputExistsError: ``path`` exists and not ``overwrite``.
        OutputError: ``path`` breaks the output rule (:func:`check_paths`) against ``inputs``,
            exists and is not a bag folder (a file), or its nearest existing parent is not a
            writable folder.
    """
    path = Path(path)
    check_paths([('', path)], [('', source) for source in inputs])
    if path.exists() or path.is_symlink():
        if not overwrite:
            raise OutputExistsError(f'{path} exists (use --overwrite to replace it)')
        if not path.is_dir():
            raise OutputError(f'{path} exists and is not a folder; not replaced')
    parent = path.resolve().parent
    while not parent.exists() and parent != parent.parent:
        parent = parent.parent  # missing folders are created
    if not parent.is_dir():
        raise OutputError(f'{path}: cannot write here: {parent} is not a folder')
    if not os.access(parent, os.W_OK | os.X_OK):
        raise OutputError(f'{path}: cannot write here: {parent} is not writable')
    return path


def open_writer(path: str | os.PathLike, compress: bool = False,
                overwrite: bool = False) -> BagWriter:
    """A new MCAP bag at ``path``; an existing bag there is replaced (with ``overwrite``) only
    when the new one is complete."""
    return BagWriter(path, compress, overwrite)


# ---------------------------------------------------------------- bag paths and integrity

BAG_FILE_SUFFIX = '.mcap'
"""A bag may also be one bare file of this kind: an MCAP file carries its topics and types."""


def check_bag_path(path: str | os.PathLike) -> Path:
    """The one rule for what a bag path may be, for every bag tool and ``replay``: a rosbag2 bag
    folder with its ``metadata.yaml``, or a bare MCAP file (``.mcap``: rosbags reads its topics
    and types from the file itself). Checks the path alone (nothing is read) and returns it.

    Raises:
        BagPathError: nothing at ``path``; a folder without ``metadata.yaml`` (named); a file
            that is not ``.mcap``.
    """
    path = Path(path)
    if not path.exists():
        raise BagPathError(f'{path}: no such bag')
    if not path.is_dir():
        if path.suffix != BAG_FILE_SUFFIX:
            raise BagPathError(f'{path}: not a bag (a bag is a rosbag2 folder with '
                               f'metadata.yaml or a bare {BAG_FILE_SUFFIX} file)')
        return path
    metadata = path / 'metadata.yaml'
    if not metadata.is_file():
        raise BagPathError(f'{path}: no metadata.yaml: {metadata} is missing (not a rosbag2 '
                           f'bag, or an unfinished one; a bare {BAG_FILE_SUFFIX} file needs '
                           'none)')
    return path


def bag_files(path: str | os.PathLike) -> list[Path]:
    """The storage files of a bag: those its ``metadata.yaml`` lists, or the bare MCAP file.

    Reads the metadata alone (not the files), so it works on a bag whose MCAP is damaged.
    Raises BagFormatError for a path that is not a bag (:func:`check_bag_path`) and for a
    malformed ``metadata.yaml``.
    """
    import yaml

    path = check_bag_path(path)
    if not path.is_dir():
        return [path]
    try:
        document = yaml.safe_load((path / 'metadata.yaml').read_text())
        names = document['rosbag2_bagfile_information']['relative_file_paths']
        files = [path / str(name) for name in names]
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as error:
        raise BagFormatError(f'{path / "metadata.yaml"}: unreadable: {_one_line(error)}'
                             ) from None
    except (KeyError, TypeError):
        raise BagFormatError(f'{path / "metadata.yaml"}: not rosbag2 metadata (no '
                             'rosbag2_bagfile_information.relative_file_paths)') from None
    if not files:
        raise BagFormatError(f'{path / "metadata.yaml"}: lists no storage files')
    for file in files:
        if not file.is_file():
            raise BagFormatError(f'{path}: storage file {file.name} listed in metadata.yaml is '
                                 'missing')
    return files


def verify_integrity(path: str | os.PathLike) -> None:
    """BagFormatError unless every MCAP file of the bag passes its summary and data-section
    CRC (when it has them): a cheap check of every byte before a bag is read (~1 GB/s)."""
    for mcap in bag_files(path):
        check_crcs(mcap)


# --------------------------------------------------------------------------- generic reading

@dataclass
class BagMessage:
    """One message of a bag: topic, type, log time (ns) and the deserialised message."""

    topic: str
    msgtype: str
    log_time_ns: int
    msg: Any


def _one_line(error: BaseException) -> str:
    text = ' '.join(str(error).split()) or type(error).__name__
    return text if len(text) <= 300 else text[:300] + '...'


def _damage(path: Path, error: BaseException) -> str:
    """What is wrong with a bag rosbags cannot open: the first damage a scan finds (file and
    offset), else rosbags' own message."""
    try:
        report = IntegrityReport()
        for mcap in bag_files(path):
            scan_mcap(mcap, report)
    except BagFormatError as problem:
        return str(problem)
    return report.problems[0] if report.problems else _one_line(error)


@contextmanager
def open_reader(path: str | os.PathLike) -> Iterator[Reader]:
    """A rosbags Reader of bag ``path``; every failure to open it is a BagFormatError."""
    path = Path(path)
    bag_files(path)  # not a bag, a malformed metadata.yaml: say so plainly
    try:
        reader = Reader(path)
        reader.open()
    except Exception as error:  # noqa: BLE001 - rosbags raises many types for a bad bag
        raise DamagedBagError(f'{path}: cannot be opened: {_damage(path, error)}') from None
    try:
        yield reader
    finally:
        reader.close()


def bag_topics(path: str | os.PathLike, salvage: bool = False) -> dict[str, tuple[str, int]]:
    """Topic -> (message type, message count) of a bag (from its summary).

    With ``salvage``, a bag that cannot be opened is scanned instead: the counts are then those
    of the messages that can still be read.
    """
    try:
        with open_reader(path) as reader:
            return {name: (info.msgtype or '', info.msgcount)
                    for name, info in reader.topics.items()}
    except BagFormatError:
        if not salvage:
            raise
    report = IntegrityReport()
    for mcap in bag_files(path):
        scan_mcap(mcap, report)
    return {topic: (report.types.get(topic, ''), count) for topic, count in report.counts.items()}


def offered_qos(path: str | os.PathLike, salvage: bool = False) -> dict[str, Any]:
    """Topic -> the first offered QoS profile recorded with it (None when none was; {} for a
    bag that cannot be opened, with ``salvage``)."""
    try:
        with open_reader(path) as reader:
            return {c.topic: (c.ext.offered_qos_profiles[0]
                              if getattr(c.ext, 'offered_qos_profiles', None) else None)
                    for c in reader.connections}
    except BagFormatError:
        if not salvage:
            raise
        return {}


@dataclass
class ReadStatus:
    """How a read of a bag went: ``damage`` is None for a sound bag, else what was lost."""

    messages: int = 0
    damage: str | None = None
    salvaged: bool = False


def iter_messages(path: str | os.PathLike, topics: Iterable[str] | None = None,
                  salvage: bool = False, status: ReadStatus | None = None
                  ) -> Iterator[BagMessage]:
    """The messages of ``topics`` (all if None) in log-time order, deserialised.

    The bag's CRCs are checked first (:func:`verify_integrity`). Raises BagFormatError if a
    requested topic is not in the bag, or (unless ``salvage``) if the bag is damaged. With
    ``salvage`` a damaged bag yields the messages that can be read (sound chunks up to the first
    unreadable record, sorted by log time) and ``status.damage`` says what was lost.
    """
    path = Path(path)
    status = status if status is not None else ReadStatus()
    store = typestore()
    files = bag_files(path)
    try:
        present = set(bag_topics(path))
        verify_integrity(path)
    except BagFormatError as error:
        if not salvage:
            raise DamagedBagError(str(error)) from None
        yield from _salvage(path, files, set(topics) if topics is not None else None, status,
                            store)
        return
    wanted = set(present if topics is None else topics)
    missing = sorted(wanted - present)
    if missing:
        raise BagFormatError(f'{path}: no topic {missing[0]}; the bag has {sorted(present)}')
    emitted = 0
    log_time = None
    try:
        with open_reader(path) as reader:
            connections = [c for c in reader.connections if c.topic in wanted]
            for connection, log_time, raw in reader.messages(connections=connections):
                message = BagMessage(connection.topic, connection.msgtype, log_time,
                                     store.deserialize_cdr(raw, connection.msgtype))
                emitted += 1
                status.messages = emitted
                yield message
    except BagFormatError:
        raise
    except Exception as error:  # noqa: BLE001 - rosbags raises many types on corrupt data
        where = (f'after {emitted} messages (log time {log_time})' if emitted
                 else 'at the first message')
        problem = f'{path}: unreadable {where}: {_one_line(error)}'
        if not salvage or emitted:
            # A partial read was already handed out; say so rather than repeat it.
            raise (BagFormatError if salvage else DamagedBagError)(problem) from None
        yield from _salvage(path, files, wanted, status, store)


def _salvage(path: Path, files: list[Path], wanted: set[str] | None, status: ReadStatus,
             store: Any) -> Iterator[BagMessage]:
    """The sound messages of a damaged bag, in log-time order; notes the damage in status."""
    found: list[tuple[int, int, str, str, bytes]] = []
    report = IntegrityReport()

    def keep(topic: str, msgtype: str, log_time: int, raw: bytes) -> None:
        if wanted is None or topic in wanted:
            found.append((log_time, len(found), topic, msgtype, raw))

    for mcap in files:
        scan_mcap(mcap, report, keep)
    found.sort()
    status.salvaged = True
    status.damage = '; '.join(report.problems) or f'{path}: damaged'
    LOG.warning(f'{path}: damaged ({status.damage}); salvaging {len(found)} readable messages')
    for number, (log_time, _index, topic, msgtype, raw) in enumerate(found):
        try:
            msg = store.deserialize_cdr(raw, msgtype)
        except Exception as error:  # noqa: BLE001 - a corrupt message in a bag without CRCs
            status.damage += f'; {topic} at {log_time}: undecodable ({_one_line(error)})'
            continue
        status.messages = number + 1
        yield BagMessage(topic, msgtype, log_time, msg)
