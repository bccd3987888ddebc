"""check-bag and the mcap library's stream reader agree (issue 22): every single-byte
corruption of a small bag that the reader rejects, check-bag flags too; the DataEnd record,
the one structure no CRC covers, included."""

from __future__ import annotations

from pathlib import Path
import struct

import numpy as np
import pytest

from volmap_ros.bagio import bag_files, open_writer, typestore
from volmap_ros.cli import main as volmap
from volmap_ros.learning.faults import data_end_offset, reader_rejects
from volmap_ros.mcap_check import check_crcs, MCAP_MAGIC, Opcode, RECORD_HEAD, scan_mcap

FLIPS = (0x01, 0xFF)
"""Each byte is XORed with these: a length one off, and every bit of it changed."""


@pytest.fixture(scope='module')
def tiny_bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A bag of one short string: every kind of record of a rosbags MCAP in ~2.4 kB."""
    path = tmp_path_factory.mktemp('fuzz') / 'tiny'
    types = typestore().types
    with open_writer(path) as writer:
        writer.add_topic('/t', 'std_msgs/msg/String')
        writer.write('/t', 1000, types['std_msgs/msg/String'](data='m'))
    return path


def structure_bytes(data: bytes) -> np.ndarray:
    """Offsets of every byte of the file but its chunks' records (which the chunk CRC covers):
    the magic, every record's opcode and length, the header, the chunk headers, the message
    indexes, the metadata, DataEnd, the summary and the footer."""
    keep = np.ones(len(data), bool)
    offset = len(MCAP_MAGIC)
    while offset < len(data) - len(MCAP_MAGIC):
        opcode, length = struct.unpack_from('<BQ', data, offset)
        body = offset + RECORD_HEAD
        if opcode == Opcode.CHUNK:
            (name_length,) = struct.unpack_from('<I', data, body + 28)
            keep[body + 40 + name_length:body + length] = False
        if opcode == Opcode.FOOTER:
            break
        offset = body + length
    return np.flatnonzero(keep)


def test_every_corruption_the_reader_rejects_is_flagged(tiny_bag, tmp_path):
    (mcap,) = bag_files(tiny_bag)
    data = np.frombuffer(mcap.read_bytes(), np.uint8)
    assert not reader_rejects(data.tobytes()) and not scan_mcap(mcap).problems
    # One corrupted copy of the file per (structure byte, flip), built at once.
    offsets = structure_bytes(data.tobytes())
    copies = np.tile(data, (len(FLIPS) * offsets.size, 1))
    rows = np.arange(len(copies))
    copies[rows, np.tile(offsets, len(FLIPS))] ^= np.repeat(np.array(FLIPS, np.uint8),
                                                            offsets.size)
    damaged = tmp_path / 'damaged.mcap'
    missed, rejected, flagged = [], 0, 0
    for row, copy in zip(rows, copies):
        raw = copy.tobytes()
        damaged.write_bytes(raw)
        caught = bool(scan_mcap(damaged).problems)
        flagged += caught
        if reader_rejects(raw):
            rejected += 1
            if not caught:
                missed.append(int(offsets[row % offsets.size]))
    assert rejected > offsets.size  # the reader does reject most of them
    assert not missed, f'check-bag misses corruptions at bytes {missed} that the reader rejects'
    # The data and summary CRCs catch more than the reader (it checks no summary CRC).
    assert flagged >= rejected


@pytest.mark.parametrize('length', [0, 3, 5, 260])
def test_a_damaged_data_end_length_fails_check_bag(tiny_bag, tmp_path, capsys, length):
    """The issue's case: the DataEnd record's length field, outside every CRC."""
    bag = tmp_path / 'bag'
    bag.mkdir()
    for file in tiny_bag.iterdir():
        (bag / file.name).write_bytes(file.read_bytes())
    (mcap,) = bag_files(bag)
    data = bytearray(mcap.read_bytes())
    at = data_end_offset(bytes(data))
    assert data[at] == Opcode.DATA_END
    data[at + 1:at + RECORD_HEAD] = struct.pack('<Q', length)
    mcap.write_bytes(bytes(data))
    assert volmap(['check-bag', str(bag)]) == 1
    out = capsys.readouterr().out
    assert 'CRC: bad' in out and 'DAMAGED' in out and 'DataEnd' in out, out
    with pytest.raises(Exception, match='DataEnd'):
        check_crcs(mcap)
