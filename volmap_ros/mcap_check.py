"""MCAP integrity, byte by byte: CRC-32s written into a finished file, and a record-by-record scan.

rosbags writes MCAP files without CRCs and reads them without looking; this module adds and
checks them, free of rosbags, so that a flipped byte is an error, not a silently changed message:

* :func:`add_crcs` writes the CRC of each chunk's records, of the data section and of the
  summary into a complete file, in place.
* :func:`check_crcs` checks the summary and the data-section CRC in one sequential read (~1
  GB/s): what every reader does before it reads a bag.
* :func:`scan_mcap` reads every record and checks every CRC it carries; it counts the messages
  of the sound chunks and hands them out, and says where the damage is (``volmap check-bag``,
  and the salvage of a damaged bag).

Record layout (the MCAP spec): an opcode byte, a little-endian u64 body length, the body.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import enum
import os
from pathlib import Path
import struct
from typing import Any, BinaryIO
import zlib

from volmap_ros.errors import VolmapError

MCAP_MAGIC = b'\x89MCAP0\r\n'


class Opcode(enum.IntEnum):
    """The MCAP record opcodes."""

    HEADER = 0x01
    FOOTER = 0x02
    SCHEMA = 0x03
    CHANNEL = 0x04
    MESSAGE = 0x05
    CHUNK = 0x06
    MESSAGE_INDEX = 0x07
    CHUNK_INDEX = 0x08
    ATTACHMENT = 0x09
    ATTACHMENT_INDEX = 0x0A
    STATISTICS = 0x0B
    METADATA = 0x0C
    METADATA_INDEX = 0x0D
    SUMMARY_OFFSET = 0x0E
    DATA_END = 0x0F


RECORD_HEAD = 1 + 8
"""Bytes before a record's body: opcode, body length."""
FOOTER_SIZE = RECORD_HEAD + 8 + 8 + 4
"""Bytes of the footer record (opcode, length, summary_start, summary_offset_start, crc)."""
DATA_END_SIZE = RECORD_HEAD + 4
"""Bytes of the DataEnd record (opcode, length, data section crc)."""
CHUNK_CRC_AT = 8 + 8 + 8
"""Offset of the CRC in a chunk's body (after message start and end time, uncompressed size)."""
MESSAGE_DATA_AT = 2 + 4 + 8 + 8
"""Offset of the data in a message's body (after channel, sequence, log and publish time)."""

FIELDS = {
    Opcode.HEADER: 'ss', Opcode.FOOTER: 'QQI', Opcode.SCHEMA: 'Hsss', Opcode.CHANNEL: 'HHsss',
    Opcode.MESSAGE: 'HIQQ', Opcode.CHUNK: 'QQQIsS', Opcode.MESSAGE_INDEX: 'Hs',
    Opcode.CHUNK_INDEX: 'QQQQsQsQQ', Opcode.ATTACHMENT: 'QQssSI',
    Opcode.ATTACHMENT_INDEX: 'QQQQQss', Opcode.STATISTICS: 'QHIIIIQQs', Opcode.METADATA: 'ss',
    Opcode.METADATA_INDEX: 'QQs', Opcode.SUMMARY_OFFSET: 'BQQ', Opcode.DATA_END: 'I'}
"""The fields of each record's body (the MCAP spec): B, H, I, Q little-endian integers; s a
string, map or array after its u32 byte length; S bytes after their u64 length. A message's data
is the rest of its body."""
_SIZES = {'B': 1, 'H': 2, 'I': 4, 'Q': 8}
SUMMARY_OPCODES = frozenset({Opcode.SCHEMA, Opcode.CHANNEL, Opcode.CHUNK_INDEX,
                             Opcode.ATTACHMENT_INDEX, Opcode.METADATA_INDEX, Opcode.STATISTICS,
                             Opcode.SUMMARY_OFFSET})
"""The records the summary section may hold (before the footer)."""


class BagFormatError(VolmapError, ValueError):
    """A bag is unreadable or corrupt, lacks what is asked of it, or its ground truth does not
    match its clouds; names the file (and offset) and what was wrong."""


class DamagedBagError(BagFormatError):
    """A bag that a salvaging read can read around (a truncation, a CRC mismatch, a record that
    does not parse). The message names the damage; the ``volmap`` commands that take
    ``--salvage`` add :data:`SALVAGE_HINT` to it, the others (``train``) do not."""


SALVAGE_HINT = '--salvage reads what is left'


def _decompress(data: bytes, compression: str, size: int, where: str) -> bytes:
    try:
        if compression == 'zstd':
            import zstandard

            return zstandard.ZstdDecompressor().decompress(data, max_output_size=size)
        if compression == 'lz4':
            import lz4.frame

            return lz4.frame.decompress(data)
    except Exception as error:  # noqa: BLE001 - each codec raises its own types
        raise BagFormatError(f'{where}: chunk does not decompress ({error})') from None
    if compression:
        raise BagFormatError(f'{where}: unknown chunk compression {compression[:40]!r}')
    return data


def _chunk_records(body: bytes, where: str) -> tuple[int, bytes]:
    """(stored CRC, uncompressed records) of a chunk record's body."""
    try:
        _start, _end, size, crc, name_length = struct.unpack_from('<QQQII', body, 0)
        compression = body[32:32 + name_length].decode()
        (compressed_size,) = struct.unpack_from('<Q', body, 32 + name_length)
    except (struct.error, UnicodeDecodeError) as error:
        raise BagFormatError(f'{where}: malformed chunk header ({error})') from None
    start = 40 + name_length
    data = body[start:start + compressed_size]
    if len(data) != compressed_size:
        raise BagFormatError(f'{where}: chunk holds {len(data)} of {compressed_size} bytes')
    raw = _decompress(data, compression, size, where)
    if len(raw) != size:
        raise BagFormatError(f'{where}: chunk has {len(raw)} bytes, expected {size}')
    return crc, raw


def check_fields(opcode: int, body: bytes, where: str) -> None:
    """BagFormatError unless the fields of a record (:data:`FIELDS`; an unknown opcode has none
    to check) fit in its ``body``: a damaged length field is found here, where the record's
    own CRC (if any) does not reach. A body may be longer (fields a later MCAP version adds)."""
    layout = FIELDS.get(opcode)
    if layout is None:
        return
    position = 0
    for kind in layout:
        if kind in _SIZES:
            position += _SIZES[kind]
        else:
            prefix = 4 if kind == 's' else 8
            if position + prefix > len(body):
                position += prefix
                break
            position += prefix + int.from_bytes(body[position:position + prefix], 'little')
    if position > len(body):
        name = ''.join(word.capitalize() for word in Opcode(opcode).name.split('_'))
        raise BagFormatError(f'{where}: {name} record of {len(body)} bytes, its fields need '
                             f'{position} (a damaged length)')


def _read_record(stream: BinaryIO, offset: int, path: Path) -> tuple[int, bytes]:
    head = stream.read(RECORD_HEAD)
    if len(head) < RECORD_HEAD:
        raise BagFormatError(f'{path}: truncated at byte {offset} (no footer: the file ends '
                             'inside its data)')
    opcode, length = struct.unpack('<BQ', head)
    body = stream.read(length) if length < 1 << 34 else b''
    if len(body) != length:
        raise BagFormatError(f'{path}: truncated at byte {offset}: record 0x{opcode:02x} of '
                             f'{length} bytes, {len(body)} left in the file')
    return opcode, body


def add_crcs(path: str | os.PathLike) -> None:
    """Write the chunk, data-section and summary CRC-32s into an MCAP file that lacks them.

    Rewrites 4 bytes per chunk, the DataEnd record and the footer in place (one sequential
    read of the file). Raises BagFormatError if the file is not a complete MCAP.
    """
    path = Path(path)
    with open(path, 'r+b') as stream:
        if stream.read(8) != MCAP_MAGIC:
            raise BagFormatError(f'{path}: not an MCAP file (bad magic)')
        data_crc = zlib.crc32(MCAP_MAGIC)
        offset = 8
        while True:
            opcode, body = _read_record(stream, offset, path)
            end = offset + RECORD_HEAD + len(body)
            if opcode == Opcode.DATA_END:
                stream.seek(offset + RECORD_HEAD)
                stream.write(struct.pack('<I', data_crc))
                break
            if opcode == Opcode.CHUNK:
                _stored, raw = _chunk_records(body, f'{path} chunk at byte {offset}')
                crc = struct.pack('<I', zlib.crc32(raw))
                stream.seek(offset + RECORD_HEAD + CHUNK_CRC_AT)
                stream.write(crc)
                stream.seek(end)
                body = body[:CHUNK_CRC_AT] + crc + body[CHUNK_CRC_AT + 4:]
            data_crc = zlib.crc32(body, zlib.crc32(struct.pack('<BQ', opcode, len(body)),
                                                   data_crc))
            offset = end
        size = stream.seek(0, os.SEEK_END)
        footer_at = size - len(MCAP_MAGIC) - FOOTER_SIZE
        stream.seek(footer_at)
        footer = stream.read(FOOTER_SIZE)
        if footer[0] != Opcode.FOOTER:
            raise BagFormatError(f'{path}: no footer at byte {footer_at}')
        (summary_start,) = struct.unpack_from('<Q', footer, RECORD_HEAD)
        if summary_start:
            stream.seek(summary_start)
            crc = zlib.crc32(footer[:-4], zlib.crc32(stream.read(footer_at - summary_start)))
            stream.seek(size - len(MCAP_MAGIC) - 4)
            stream.write(struct.pack('<I', crc))


@dataclass
class IntegrityReport:
    """What a full read of a bag's MCAP files found.

    Attributes:
        counts: topic -> messages readable (in chunks whose CRC holds).
        start_ns, end_ns: log-time range of those messages (None if none).
        chunks: chunks read; ``crc_chunks``: of which carried a CRC (checked).
        problems: one line per damage found (file, offset, what); empty for a sound bag.
        crc: ``ok`` (every CRC present and right), ``absent`` (no CRCs to check) or ``bad``.
    """

    counts: dict[str, int] = field(default_factory=dict)
    types: dict[str, str] = field(default_factory=dict)
    start_ns: int | None = None
    end_ns: int | None = None
    chunks: int = 0
    crc_chunks: int = 0
    problems: list[str] = field(default_factory=list)
    crc: str = 'ok'


def scan_mcap(path: str | os.PathLike, report: IntegrityReport | None = None,
              on_message: Any = None) -> IntegrityReport:
    """Read an MCAP file record by record, checking every CRC it carries.

    Messages of chunks whose CRC fails are skipped and the damage noted; reading stops at the
    first record that cannot be parsed (truncation). ``on_message(topic, msgtype, log_time_ns,
    raw)`` is called for each sound message in file order.
    """
    path = Path(path)
    report = report if report is not None else IntegrityReport()
    topic_of: dict[int, tuple[str, str]] = {}
    schemas: dict[int, str] = {}

    def records(raw: bytes, where: str) -> None:
        position = 0
        while position + RECORD_HEAD <= len(raw):
            opcode, length = struct.unpack_from('<BQ', raw, position)
            body = raw[position + RECORD_HEAD:position + RECORD_HEAD + length]
            position += RECORD_HEAD + length
            check_fields(opcode, body, where)
            if opcode == Opcode.SCHEMA:   # id, name
                (ident, name_length) = struct.unpack_from('<HI', body, 0)
                schemas[ident] = body[6:6 + name_length].decode(errors='replace')
            elif opcode == Opcode.CHANNEL:   # id, schema id, topic
                ident, schema, topic_length = struct.unpack_from('<HHI', body, 0)
                topic_of[ident] = (body[8:8 + topic_length].decode(errors='replace'),
                                   schemas.get(schema, ''))
                report.types.setdefault(*topic_of[ident])
                report.counts.setdefault(topic_of[ident][0], 0)
            elif opcode == Opcode.MESSAGE:   # channel, sequence, log time, publish time, data
                channel, _sequence, log_time = struct.unpack_from('<HIQ', body, 0)
                if channel in topic_of:
                    message(channel, log_time, body[MESSAGE_DATA_AT:])
                else:  # its channel record was in a damaged chunk: the summary may have it
                    orphans.append((channel, log_time,
                                    body[MESSAGE_DATA_AT:] if on_message else b''))
        if position != len(raw):
            raise BagFormatError(f'{where}: records overrun the chunk')

    def message(channel: int, log_time: int, data: bytes) -> None:
        topic, msgtype = topic_of.get(channel, (f'<channel {channel}>', ''))
        report.counts[topic] = report.counts.get(topic, 0) + 1
        report.start_ns = log_time if report.start_ns is None else min(report.start_ns, log_time)
        report.end_ns = log_time if report.end_ns is None else max(report.end_ns, log_time)
        if on_message is not None:
            on_message(topic, msgtype, log_time, data)

    orphans: list[tuple[int, int, bytes]] = []

    try:
        stream = open(path, 'rb')
    except OSError as error:
        report.problems.append(f'{path}: cannot be read ({error.strerror or error})')
        report.crc = 'bad'
        return report
    with stream:
        data_crc = zlib.crc32(MCAP_MAGIC)
        structure = ''
        try:
            if stream.read(8) != MCAP_MAGIC:
                raise BagFormatError(f'{path}: not an MCAP file (bad magic at byte 0)')
            offset = 8
            while True:
                opcode, body = _read_record(stream, offset, path)
                where = f'{path} record 0x{opcode:02x} at byte {offset}'
                if opcode == Opcode.DATA_END:
                    check_fields(opcode, body, where)
                    (stored,) = struct.unpack_from('<I', body, 0)
                    if stored and stored != data_crc:
                        report.problems.append(f'{where}: data section CRC mismatch (stored '
                                               f'{stored:08x}, computed {data_crc:08x})')
                    elif not stored:
                        report.crc = 'absent' if report.crc == 'ok' else report.crc
                    try:
                        _check_summary_records(stream, offset + RECORD_HEAD + len(body),
                                               records, path)
                    except (BagFormatError, struct.error) as error:
                        structure = str(error) or f'{path}: malformed summary'
                    break
                try:
                    check_fields(opcode, body, where)
                except BagFormatError as error:
                    report.problems.append(str(error))
                data_crc = zlib.crc32(body, zlib.crc32(struct.pack('<BQ', opcode, len(body)),
                                                       data_crc))
                offset += RECORD_HEAD + len(body)
                if opcode == Opcode.CHUNK:
                    report.chunks += 1
                    try:
                        stored, raw = _chunk_records(body, where)
                        if stored:
                            report.crc_chunks += 1
                            if zlib.crc32(raw) != stored:
                                raise BagFormatError(f'{where}: chunk CRC mismatch (stored '
                                                     f'{stored:08x}, computed '
                                                     f'{zlib.crc32(raw):08x}); its messages '
                                                     'are skipped')
                        records(raw, where)
                    except (BagFormatError, struct.error, UnicodeDecodeError) as error:
                        report.problems.append(str(error))
                elif opcode in (Opcode.SCHEMA, Opcode.CHANNEL, Opcode.MESSAGE):
                    records(struct.pack('<BQ', opcode, len(body)) + body, where)
            # A summary CRC mismatch says more than the structure it breaks.
            summary = check_summary(stream, path) or structure
            if summary:
                report.problems.append(summary)
        except (BagFormatError, struct.error) as error:
            report.problems.append(str(error))
    for channel, log_time, data in orphans:
        message(channel, log_time, data)
    if report.problems:
        report.crc = 'bad'
    elif report.chunks and report.crc_chunks < report.chunks:
        report.crc = 'absent'
    return report


def _footer(stream: BinaryIO, path: Path) -> tuple[int, int, int, int, bytes]:
    """(footer offset, summary start, summary offset start, summary CRC, footer record) of an
    MCAP file; BagFormatError when it has no footer where one must be."""
    size = stream.seek(0, os.SEEK_END)
    footer_at = size - len(MCAP_MAGIC) - FOOTER_SIZE
    if footer_at < 8:
        raise BagFormatError(f'{path}: too short for an MCAP file ({size} bytes)')
    stream.seek(footer_at)
    footer = stream.read(FOOTER_SIZE + len(MCAP_MAGIC))
    if (footer[FOOTER_SIZE:] != MCAP_MAGIC or footer[0] != Opcode.FOOTER
            or footer[1:RECORD_HEAD] != struct.pack('<Q', FOOTER_SIZE - RECORD_HEAD)):
        raise BagFormatError(f'{path}: no footer at byte {footer_at} (truncated or '
                             'overwritten)')
    summary_start, offsets_start, crc = struct.unpack_from('<QQI', footer, RECORD_HEAD)
    return footer_at, summary_start, offsets_start, crc, footer[:FOOTER_SIZE]


def _check_summary_records(stream: BinaryIO, offset: int, records: Any, path: Path) -> None:
    """Check the records between the DataEnd record (ending at ``offset``) and the footer: the
    footer's summary start is where DataEnd ends, every record is one the summary holds and its
    fields fit, the summary offsets point into the summary and the last record ends at the
    footer; feeds the schema and channel records to ``records``. BagFormatError says what is
    wrong (the DataEnd record is the one structure that no CRC covers)."""
    footer_at, summary_start, offsets_start, _crc, _record = _footer(stream, path)
    if summary_start not in (0, offset) or offset > footer_at:
        raise BagFormatError(f'{path}: the DataEnd record ends at byte {offset}, the footer puts'
                             f' the summary at byte {summary_start} (a damaged DataEnd length)')
    if offsets_start and not summary_start <= offsets_start < footer_at:
        raise BagFormatError(f'{path}: the footer puts the summary offsets at byte '
                             f'{offsets_start}, outside the summary')
    if not summary_start:
        if offset != footer_at:
            raise BagFormatError(f'{path}: {footer_at - offset} bytes between the DataEnd '
                                 'record and the footer, which lists no summary')
        return
    stream.seek(offset)
    while offset < footer_at:
        head = stream.read(RECORD_HEAD)
        opcode, length = struct.unpack('<BQ', head)
        where = f'{path} summary record 0x{opcode:02x} at byte {offset}'
        if opcode not in SUMMARY_OPCODES:
            raise BagFormatError(f'{where}: not a summary record')
        if offset + RECORD_HEAD + length > footer_at:
            raise BagFormatError(f'{where}: {length} bytes overrun the footer at byte '
                                 f'{footer_at}')
        body = stream.read(length)
        check_fields(opcode, body, where)
        if opcode in (Opcode.SCHEMA, Opcode.CHANNEL):
            records(head + body, where)
        offset += RECORD_HEAD + length


def check_summary(stream: BinaryIO, path: Path) -> str:
    """'' if the footer's summary CRC holds (or is absent), else what is wrong."""
    try:
        footer_at, summary_start, _offsets, stored, footer = _footer(stream, path)
    except BagFormatError as error:
        return str(error)
    if not stored:
        return ''
    if not 8 <= summary_start <= footer_at:
        return f'{path}: footer at byte {footer_at} points to summary byte {summary_start}'
    stream.seek(summary_start)
    crc = zlib.crc32(footer[:FOOTER_SIZE - 4],
                     zlib.crc32(stream.read(footer_at - summary_start)))
    if crc != stored:
        return (f'{path}: summary CRC mismatch at byte {summary_start} (stored {stored:08x}, '
                f'computed {crc:08x})')
    return ''


def check_crcs(mcap: Path) -> None:
    """BagFormatError unless the MCAP file passes its summary and data-section CRC (when it has
    them): a cheap check of every byte before a file is read (~1 GB/s)."""
    try:
        with open(mcap, 'rb') as stream:
            problem = check_summary(stream, mcap)
            if problem:
                raise BagFormatError(problem)
            size = stream.seek(0, os.SEEK_END)
            stream.seek(size - len(MCAP_MAGIC) - FOOTER_SIZE + RECORD_HEAD)
            (summary_start,) = struct.unpack('<Q', stream.read(8))
            if not summary_start:
                return
            data_end = summary_start - DATA_END_SIZE
            stream.seek(data_end)
            record = stream.read(DATA_END_SIZE)
            if len(record) != DATA_END_SIZE or record[0] != Opcode.DATA_END:
                return  # another writer's layout: the chunk CRCs still protect it
            if record[1:RECORD_HEAD] != struct.pack('<Q', DATA_END_SIZE - RECORD_HEAD):
                raise BagFormatError(f'{mcap}: the DataEnd record at byte {data_end} has a '
                                     'damaged length; volmap check-bag says more')
            (stored,) = struct.unpack_from('<I', record, RECORD_HEAD)
            if not stored:
                return
            stream.seek(0)
            crc, left = 0, data_end
            while left:
                block = stream.read(min(left, 1 << 22))
                if not block:
                    break
                crc = zlib.crc32(block, crc)
                left -= len(block)
            if crc != stored:
                raise BagFormatError(f'{mcap}: data section CRC mismatch (stored '
                                     f'{stored:08x}, computed {crc:08x}): the file is '
                                     'corrupt; volmap check-bag says where')
    except OSError as error:
        raise BagFormatError(f'{mcap}: cannot be read ({error.strerror or error})'
                             ) from None
