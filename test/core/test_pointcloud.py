"""Tests of volmap_ros.pointcloud against hand-built byte layouts and real message classes."""

from __future__ import annotations

import array
import math
import os
import struct
import subprocess
import sys
from types import SimpleNamespace
from typing import Any, Sequence

import numpy as np
import pytest

import volmap_ros
from volmap_ros.pointcloud import (CloudFormatError, encode_points, make_cloud_msg, rclpy_cloud,
                                   read_points, rosbags_cloud)

# datatype -> (struct code, numpy dtype, two extreme values)
DATATYPES = {
    1: ('b', np.int8, (-128, 127)),
    2: ('B', np.uint8, (0, 255)),
    3: ('h', np.int16, (-32768, 32767)),
    4: ('H', np.uint16, (0, 65535)),
    5: ('i', np.int32, (-2**31, 2**31 - 1)),
    6: ('I', np.uint32, (0, 2**32 - 1)),
    7: ('f', np.float32, (-1.5, 3.25e38)),
    8: ('d', np.float64, (-1e300, 2.5)),
}
XYZ = [('x', 0, 7, 1), ('y', 4, 7, 1), ('z', 8, 7, 1)]
LIDAR_DTYPE = np.dtype([('x', '<f4'), ('y', '<f4'), ('z', '<f4'), ('intensity', '<f4'),
                        ('ring', '<u2'), ('time', '<f4')])


def fake_cloud(fields: Sequence[tuple[str, int, int, int]], point_step: int, data: Any,
               width: int, height: int = 1, row_step: int | None = None,
               is_bigendian: bool = False) -> SimpleNamespace:
    """A duck-typed PointCloud2; fields as (name, offset, datatype, count)."""
    return SimpleNamespace(
        height=height, width=width, is_bigendian=is_bigendian, point_step=point_step,
        row_step=width * point_step if row_step is None else row_step, data=data, is_dense=False,
        fields=[SimpleNamespace(name=n, offset=o, datatype=d, count=c) for n, o, d, c in fields])


def xyz_bytes(count: int, tail: str = '', tail_values: Sequence[Sequence[Any]] = (),
              endian: str = '<') -> bytes:
    """``count`` points packed as ``fff`` + ``tail``; point i has x=i, y=2i, z=-i."""
    values = tail_values or [()] * count
    return b''.join(struct.pack(endian + 'fff' + tail, i, 2 * i, -i, *values[i])
                    for i in range(count))


def lidar_points(count: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    points = np.zeros(count, LIDAR_DTYPE)
    for name in ('x', 'y', 'z', 'intensity', 'time'):
        points[name] = rng.normal(size=count).astype(np.float32)
    points['ring'] = rng.integers(0, 128, count)
    return points


def assert_xyz(points: np.ndarray, count: int) -> None:
    index = np.arange(count, dtype=np.float64)
    np.testing.assert_array_equal(points['x'], index)
    np.testing.assert_array_equal(points['y'], 2 * index)
    np.testing.assert_array_equal(points['z'], -index)


def test_packed_xyz_is_a_zero_copy_view():
    buffer = bytearray(xyz_bytes(5))
    points = read_points(fake_cloud(XYZ, 12, buffer, 5))
    assert points.shape == (5,) and points.dtype.itemsize == 12
    assert_xyz(points, 5)
    assert np.shares_memory(points, np.frombuffer(buffer, np.uint8))


def test_padding_gaps_and_fields_in_any_order():
    # x@0 y@4 z@8, 4-byte gap, intensity@16, 12 bytes of tail padding: point_step 32.
    data = xyz_bytes(4, '4xf12x', [(10.0 * i,) for i in range(4)])
    fields = [('intensity', 16, 7, 1), ('z', 8, 7, 1), ('x', 0, 7, 1), ('y', 4, 7, 1)]
    points = read_points(fake_cloud(fields, 32, data, 4))
    assert points.dtype.names == ('intensity', 'z', 'x', 'y')
    assert points.dtype.itemsize == 32
    assert_xyz(points, 4)
    np.testing.assert_array_equal(points['intensity'], [0, 10, 20, 30])
    assert np.shares_memory(points, np.frombuffer(data, np.uint8))
    assert not points.flags.writeable  # a view of immutable bytes


def test_big_endian_is_converted_to_native_order():
    data = xyz_bytes(3, 'Hxxd', [(60000 + i, 1e-3 * i) for i in range(3)], endian='>')
    fields = XYZ + [('ring', 12, 4, 1), ('time', 16, 8, 1)]
    points = read_points(fake_cloud(fields, 24, data, 3, is_bigendian=True))
    assert_xyz(points, 3)
    np.testing.assert_array_equal(points['ring'], [60000, 60001, 60002])
    np.testing.assert_array_equal(points['time'], [0.0, 1e-3, 2e-3])
    for name in points.dtype.names:
        assert points.dtype[name].isnative


def test_float64_coordinates():
    data = b''.join(struct.pack('<dddf', 0.1 * i, 1e10 + i, -i, 7.0) for i in range(4))
    fields = [('x', 0, 8, 1), ('y', 8, 8, 1), ('z', 16, 8, 1), ('intensity', 24, 7, 1)]
    points = read_points(fake_cloud(fields, 28, data, 4))
    assert points['x'].dtype == np.float64
    np.testing.assert_array_equal(points['x'], [0.1 * i for i in range(4)])
    np.testing.assert_array_equal(points['y'], [1e10 + i for i in range(4)])
    np.testing.assert_array_equal(points['intensity'], np.full(4, 7.0, np.float32))


def test_organized_cloud_with_row_padding_is_row_major():
    height, width, row_step = 3, 4, 4 * 16 + 6
    rows = [xyz_bytes(width, 'I', [(10 * r + c,) for c in range(width)]) + bytes([0xEE] * 6)
            for r in range(height)]
    fields = XYZ + [('id', 12, 6, 1)]
    points = read_points(fake_cloud(fields, 16, b''.join(rows), width, height, row_step))
    assert points.shape == (height * width,)
    np.testing.assert_array_equal(points['id'], [10 * r + c for r in range(height)
                                                 for c in range(width)])
    np.testing.assert_array_equal(points['x'], np.tile(np.arange(width), height))


def test_organized_cloud_without_row_padding_is_a_view():
    data = bytearray(xyz_bytes(6))
    points = read_points(fake_cloud(XYZ, 12, data, 3, height=2))
    assert_xyz(points, 6)
    assert np.shares_memory(points, np.frombuffer(data, np.uint8))


def test_single_row_with_row_padding_is_a_view():
    data = bytearray(xyz_bytes(3) + b'\0' * 8)
    points = read_points(fake_cloud(XYZ, 12, data, 3, row_step=44))
    assert_xyz(points, 3)
    assert np.shares_memory(points, np.frombuffer(data, np.uint8))


def test_uint8_intensity():
    data = xyz_bytes(3, 'B', [(0,), (128,), (255,)])
    points = read_points(fake_cloud(XYZ + [('intensity', 12, 2, 1)], 13, data, 3))
    assert points['intensity'].dtype == np.uint8
    np.testing.assert_array_equal(points['intensity'], [0, 128, 255])


def test_count_greater_than_one_is_a_subarray():
    data = xyz_bytes(2, '3Bx2h', [(1, 2, 3, -4, 5), (6, 7, 8, 9, -10)])
    fields = XYZ + [('rgb', 12, 2, 3), ('pair', 16, 3, 2)]
    points = read_points(fake_cloud(fields, 20, data, 2))
    assert points['rgb'].shape == (2, 3)
    np.testing.assert_array_equal(points['rgb'], [[1, 2, 3], [6, 7, 8]])
    np.testing.assert_array_equal(points['pair'], [[-4, 5], [9, -10]])


@pytest.mark.parametrize('endian', ['<', '>'])
@pytest.mark.parametrize('datatype', sorted(DATATYPES))
def test_every_datatype(datatype: int, endian: str):
    code, dtype, extremes = DATATYPES[datatype]
    data = xyz_bytes(2, code, [(value,) for value in extremes], endian=endian)
    size = struct.calcsize('<' + code)
    cloud = fake_cloud(XYZ + [('v', 12, datatype, 1)], 12 + size, data, 2,
                       is_bigendian=endian == '>')
    points = read_points(cloud)
    assert points['v'].dtype == np.dtype(dtype)
    np.testing.assert_array_equal(points['v'], np.array(extremes, dtype))


def test_all_datatypes_in_one_point_round_trip_through_the_encoder():
    codes = ''.join(DATATYPES[d][0] for d in sorted(DATATYPES))
    values = [DATATYPES[d][2][1] for d in sorted(DATATYPES)]
    data = xyz_bytes(1, codes, [values])
    fields, offset = list(XYZ), 12
    for datatype in sorted(DATATYPES):
        fields.append((f'v{datatype}', offset, datatype, 1))
        offset += struct.calcsize('<' + DATATYPES[datatype][0])
    points = read_points(fake_cloud(fields, offset, data, 1))
    layout = encode_points(points)
    assert bytes(layout.data) == data  # the encoder packs exactly like struct '<'
    assert [(f.name, f.offset, f.datatype, f.count) for f in layout.fields] == fields
    assert layout.point_step == offset


def test_encoder_bytes_match_a_hand_built_layout():
    points = np.zeros(2, [('x', '>f4'), ('y', 'f4'), ('z', 'f4'), ('rgb', 'u1', (3,)),
                          ('t', 'f8')])
    points['x'], points['y'], points['z'] = [1, 2], [3, 4], [5, 6]
    points['rgb'] = [[1, 2, 3], [4, 5, 6]]
    points['t'] = [0.5, 0.25]
    layout = encode_points(points)
    expected = (struct.pack('<fff3Bd', 1, 3, 5, 1, 2, 3, 0.5)
                + struct.pack('<fff3Bd', 2, 4, 6, 4, 5, 6, 0.25))
    assert bytes(layout.data) == expected
    assert layout.point_step == 23
    assert layout.fields[3].count == 3 and layout.fields[3].datatype == 2
    assert layout.fields[4].offset == 15


def test_encoder_is_zero_copy_for_packed_little_endian_points():
    points = lidar_points(10)
    assert np.shares_memory(encode_points(points).data, points)
    strided = points[::2]
    layout = encode_points(strided)
    assert not np.shares_memory(layout.data, points)
    fields = [(f.name, f.offset, f.datatype, f.count) for f in layout.fields]
    np.testing.assert_array_equal(read_points(fake_cloud(fields, 22, layout.data, 5)), strided)


def test_make_cloud_msg_with_plain_classes_sets_array_data():
    msg = make_cloud_msg(lidar_points(6), 'hdr', SimpleNamespace, SimpleNamespace, height=3)
    assert isinstance(msg.data, array.array) and msg.data.typecode == 'B'
    assert (msg.header, msg.height, msg.width, msg.point_step, msg.row_step) == (
        'hdr', 3, 2, 22, 44)
    np.testing.assert_array_equal(read_points(msg), lidar_points(6))


def test_data_as_list_and_as_non_contiguous_uint8_array():
    data = xyz_bytes(2)
    assert_xyz(read_points(fake_cloud(XYZ, 12, list(data), 2)), 2)
    spread = np.zeros(2 * len(data), np.uint8)
    spread[::2] = np.frombuffer(data, np.uint8)
    assert_xyz(read_points(fake_cloud(XYZ, 12, spread[::2], 2)), 2)
    assert_xyz(read_points(fake_cloud(XYZ, 12, memoryview(data), 2)), 2)
    assert_xyz(read_points(fake_cloud(XYZ, 12, array.array('B', data), 2)), 2)


@pytest.mark.parametrize('width, height', [(0, 1), (5, 0), (0, 0)])
def test_empty_cloud_has_the_fields_dtype(width: int, height: int):
    cloud = fake_cloud(XYZ + [('ring', 12, 4, 1)], 14, b'', width, height, is_bigendian=True)
    points = read_points(cloud)
    assert points.shape == (0,)
    assert points.dtype.names == ('x', 'y', 'z', 'ring')
    assert points.dtype['ring'].isnative


def test_require_xyz_false_accepts_other_fields():
    cloud = fake_cloud([('range', 0, 7, 1)], 4, struct.pack('<2f', 1, 2), 2)
    np.testing.assert_array_equal(read_points(cloud, require_xyz=False)['range'], [1, 2])
    with pytest.raises(CloudFormatError, match='x, y, z'):
        read_points(cloud)


def _malformed(**changes: Any) -> SimpleNamespace:
    cloud = fake_cloud(XYZ + [('i', 12, 7, 1)], 16, xyz_bytes(3, 'f', [(0,)] * 3), 3)
    for key, value in changes.items():
        setattr(cloud, key, value)
    return cloud


def _field(name: str, offset: int, datatype: int, count: int) -> SimpleNamespace:
    return SimpleNamespace(name=name, offset=offset, datatype=datatype, count=count)


MALFORMED = {
    'data too short': (_malformed(data=b'\0' * 47), 'data has 47 bytes'),
    'data too long': (_malformed(data=b'\0' * 49), 'data has 49 bytes'),
    'data short of row padding': (_malformed(row_step=50), 'expected height 1 \\* row_step 50'),
    'organized size mismatch': (_malformed(height=2), 'expected height 2'),
    'no x': (_malformed(fields=[_field('y', 4, 7, 1), _field('z', 8, 7, 1)]), 'no field x'),
    'no z': (_malformed(fields=[_field('x', 0, 7, 1), _field('y', 4, 7, 1)]), 'no field z'),
    'field past point_step': (_malformed(fields=[*(_field(*f) for f in XYZ),
                                                 _field('t', 12, 8, 1)]), "'t'.*ends at byte 20"),
    'count past point_step': (_malformed(fields=[_field('x', 0, 7, 5)]), "'x'.*past point_step"),
    'unknown datatype 0': (_malformed(fields=[_field('x', 0, 0, 1)]), 'unknown datatype 0'),
    'unknown datatype 9': (_malformed(fields=[_field('x', 0, 9, 1)]), 'unknown datatype 9'),
    'point_step 0': (_malformed(point_step=0, row_step=0, data=b''), 'point_step is 0'),
    'count 0': (_malformed(fields=[_field('x', 0, 7, 0)]), "'x' has count 0"),
    'row_step too small': (_malformed(row_step=40, data=b'\0' * 40), 'row_step 40 < width 3'),
    'duplicate name': (_malformed(fields=[*(_field(*f) for f in XYZ),
                                          _field('y', 12, 7, 1)]), "duplicate field name 'y'"),
    'empty name': (_malformed(fields=[_field('', 0, 7, 1)]), 'invalid name'),
    'negative width': (_malformed(width=-3), 'width must not be negative'),
    'float offset': (_malformed(fields=[_field('x', 0.5, 7, 1)]), 'offset must be an integer'),
    'fields not a list': (_malformed(fields=None), 'fields must be a sequence'),
    'field not a PointField': (_malformed(fields=[object()]), 'not a PointField'),
    'no data attribute': (SimpleNamespace(height=1, width=0), "no 'fields' attribute"),
    'byte value out of range': (_malformed(data=[300] * 48), 'outside 0..255'),
    'data of floats': (_malformed(data=np.zeros(48, np.float32)), 'float32'),
    'data of strings': (_malformed(data=['a'] * 48), 'not a byte sequence'),
}


@pytest.mark.parametrize('name', sorted(MALFORMED))
def test_malformed_cloud_raises_cloud_format_error(name: str):
    cloud, message = MALFORMED[name]
    with pytest.raises(CloudFormatError, match=message):  # any other exception fails the test
        read_points(cloud)


@pytest.mark.parametrize('points', [
    np.zeros(3, [('x', 'f4'), ('y', 'i8')]),
    np.zeros(3, [('x', 'f4'), ('flag', '?')]),
    np.zeros(3, [('x', 'f2')]),
    np.zeros(3, [('x', 'f4', (2, 2))]),
    np.zeros(3, [('x', 'f4'), ('inner', [('a', 'f4')])]),
    np.zeros((2, 3), [('x', 'f4')]),
    np.zeros(3, np.float32),
], ids=['int64', 'bool', 'float16', '2-d subarray', 'nested', '2-d points', 'not structured'])
def test_encoder_rejects_unsupported_arrays(points: np.ndarray):
    with pytest.raises(CloudFormatError):
        encode_points(points)


def test_make_cloud_msg_rejects_rows_that_do_not_fill():
    with pytest.raises(CloudFormatError, match='10 points do not fill height 3'):
        make_cloud_msg(lidar_points(10), None, SimpleNamespace, SimpleNamespace, height=3)


def test_core_module_does_not_import_ros():
    code = ('import sys, volmap_ros.pointcloud; '
            'bad = [m for m in ("rclpy", "sensor_msgs", "rosbags") if m in sys.modules]; '
            'sys.exit(str(bad) if bad else 0)')
    root = os.path.dirname(os.path.dirname(os.path.abspath(volmap_ros.__file__)))
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([root, os.environ.get('PYTHONPATH', '')]))
    subprocess.run([sys.executable, '-c', code], check=True, env=env)


# --- real message classes ---------------------------------------------------------------------


@pytest.fixture(scope='module')
def typestore() -> Any:
    stores = pytest.importorskip('rosbags.typesys')
    return stores.get_typestore(stores.Stores.ROS2_JAZZY)


def _rosbags_header(typestore: Any) -> Any:
    time_cls = typestore.types['builtin_interfaces/msg/Time']
    return typestore.types['std_msgs/msg/Header'](stamp=time_cls(sec=12, nanosec=34),
                                                  frame_id='lidar_front')


def _rclpy_header() -> Any:
    std_msgs = pytest.importorskip('std_msgs.msg')
    pytest.importorskip('sensor_msgs.msg')
    from builtin_interfaces.msg import Time

    return std_msgs.Header(stamp=Time(sec=12, nanosec=34), frame_id='lidar_front')


def _subarray_points() -> np.ndarray:
    points = np.zeros(6, [('x', 'f8'), ('y', 'f8'), ('z', 'f8'), ('rgb', 'u1', (3,)),
                          ('label', 'i2')])
    points['x'] = np.arange(6)
    points['rgb'] = np.arange(18).reshape(6, 3)
    points['label'] = -np.arange(6)
    return points


@pytest.mark.parametrize('points', [lidar_points(100), _subarray_points()],
                         ids=['lidar', 'float64 + subarray'])
def test_rclpy_round_trip_with_serialization(points: np.ndarray):
    header = _rclpy_header()
    serialization = pytest.importorskip('rclpy.serialization')
    from sensor_msgs.msg import PointCloud2

    msg = rclpy_cloud(points, header, height=2)
    assert isinstance(msg, PointCloud2)
    assert (msg.height, msg.width, msg.row_step) == (2, 50 if len(points) == 100 else 3,
                                                     msg.width * msg.point_step)
    assert msg.is_dense and not msg.is_bigendian
    decoded = read_points(msg)
    np.testing.assert_array_equal(decoded, points)
    assert np.shares_memory(decoded, np.frombuffer(msg.data, np.uint8))
    again = serialization.deserialize_message(serialization.serialize_message(msg), PointCloud2)
    assert again.header.frame_id == 'lidar_front' and again.header.stamp.nanosec == 34
    np.testing.assert_array_equal(read_points(again), points)


def test_rclpy_with_field_checks_and_nan_is_not_dense():
    header = _rclpy_header()
    from sensor_msgs.msg import PointCloud2, PointField

    points = lidar_points(8)
    points['z'][3] = np.nan

    def checked_cloud(**kwargs: Any) -> PointCloud2:
        return PointCloud2(check_fields=True, **kwargs)

    msg = make_cloud_msg(points, header, checked_cloud, PointField)
    assert msg.is_dense is False
    np.testing.assert_array_equal(read_points(msg)['ring'], points['ring'])


@pytest.mark.parametrize('points', [lidar_points(100), _subarray_points()],
                         ids=['lidar', 'float64 + subarray'])
def test_rosbags_round_trip_with_cdr(typestore: Any, points: np.ndarray):
    msg = rosbags_cloud(points, _rosbags_header(typestore), typestore, height=2)
    assert msg.__msgtype__ == 'sensor_msgs/msg/PointCloud2'
    assert isinstance(msg.data, np.ndarray) and msg.data.dtype == np.uint8
    assert msg.is_dense
    np.testing.assert_array_equal(read_points(msg), points)
    raw = typestore.serialize_cdr(msg, msg.__msgtype__)
    again = typestore.deserialize_cdr(raw, msg.__msgtype__)
    assert again.header.frame_id == 'lidar_front'
    decoded = read_points(again)
    np.testing.assert_array_equal(decoded, points)
    assert np.shares_memory(decoded, again.data)


def test_rosbags_nan_is_not_dense_and_empty_cloud_round_trips(typestore: Any):
    header = _rosbags_header(typestore)
    points = lidar_points(4)
    points['x'][0] = math.inf
    assert rosbags_cloud(points, header, typestore).is_dense is False
    empty = rosbags_cloud(lidar_points(0), header, typestore)
    raw = typestore.serialize_cdr(empty, empty.__msgtype__)
    decoded = read_points(typestore.deserialize_cdr(raw, empty.__msgtype__))
    assert decoded.shape == (0,) and decoded.dtype.names == LIDAR_DTYPE.names


def test_rosbags_message_decodes_as_rclpy_message(typestore: Any):
    """The same CDR bytes through both stacks give the same points."""
    serialization = pytest.importorskip('rclpy.serialization')
    pytest.importorskip('sensor_msgs.msg')
    from sensor_msgs.msg import PointCloud2

    points = lidar_points(30)
    msg = rosbags_cloud(points, _rosbags_header(typestore), typestore, height=3)
    raw = bytes(typestore.serialize_cdr(msg, msg.__msgtype__))
    np.testing.assert_array_equal(read_points(serialization.deserialize_message(raw, PointCloud2)),
                                  points)


def test_cached_layouts_keep_byte_order_field_order_and_checks_apart():
    """The decoded dtype is remembered per layout: the same fields in another order, with
    padding, or big endian each decode to their own values; non-int attributes still go
    through the checks (and their errors)."""
    data = xyz_bytes(3, '4xf', [(1.5 * i,) for i in range(3)])
    for _ in range(2):  # the second time from the cache
        points = read_points(fake_cloud(XYZ + [('intensity', 16, 7, 1)], 20, data, 3))
        assert_xyz(points, 3)
        np.testing.assert_array_equal(points['intensity'], [0.0, 1.5, 3.0])
        swapped = read_points(fake_cloud([('y', 0, 7, 1), ('x', 4, 7, 1), ('z', 8, 7, 1)], 20,
                                         data, 3))
        np.testing.assert_array_equal(swapped['x'], [0, 2, 4])
        big = xyz_bytes(3, '4xf', [(1.5 * i,) for i in range(3)], endian='>')
        points = read_points(fake_cloud(XYZ + [('intensity', 16, 7, 1)], 20, big, 3,
                                        is_bigendian=True))
        assert_xyz(points, 3)
        np.testing.assert_array_equal(points['intensity'], [0.0, 1.5, 3.0])
    numpy_ints = [(n, np.int64(o), np.uint8(d), 1) for n, o, d, _ in XYZ]
    assert_xyz(read_points(fake_cloud(numpy_ints, 12, xyz_bytes(2), 2)), 2)
    with pytest.raises(CloudFormatError, match='offset must be an integer'):
        read_points(fake_cloud([('x', 0.0, 7, 1), ('y', 4, 7, 1), ('z', 8, 7, 1)], 12,
                               xyz_bytes(2), 2))


def test_cloud_buffer_becomes_the_message_data_without_a_copy():
    """A cloud_buffer array is an array.array('B') underneath: rclpy_cloud hands that array to
    the message as it is; a plain array (or a slice of a buffer) is copied, bytes alike."""
    pytest.importorskip('sensor_msgs.msg')
    from std_msgs.msg import Header

    from volmap_ros.pointcloud import cloud_buffer

    points = cloud_buffer(50, LIDAR_DTYPE)
    points[:] = lidar_points(50)
    msg = rclpy_cloud(points, Header(frame_id='f'), is_dense=True)
    assert msg.data is points.base.obj and isinstance(msg.data, array.array)
    assert bytes(msg.data) == lidar_points(50).tobytes()
    serialization = pytest.importorskip('rclpy.serialization')
    again = serialization.deserialize_message(serialization.serialize_message(msg), type(msg))
    np.testing.assert_array_equal(read_points(again), lidar_points(50))
    for other in (lidar_points(50), points[10:]):
        copied = rclpy_cloud(other, Header(frame_id='f'), is_dense=True)
        assert bytes(copied.data) == other.tobytes()
        assert not np.shares_memory(np.frombuffer(copied.data, np.uint8), points.view(np.uint8))
    assert cloud_buffer(0, LIDAR_DTYPE).shape == (0,)
