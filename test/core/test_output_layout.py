"""The layout of the labelled output clouds (``/volmap/labels``, ``/volmap/labels_rgb``).

Every field sits at a multiple of its type's size and point_step is a multiple of the largest,
as PCL, RViz and C++ ``PointCloud2Iterator<T>`` readers expect. The clouds are read back by the
package's decoder, by a reader that reads each field as such a C++ iterator would (and fails on
a misaligned one), by ``sensor_msgs_py.point_cloud2`` where ROS 2 from apt provides it, and, for
labelled bags recorded before the change, by field name through the ``labelled:`` source.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from volmap_ros.bagio import make_header, open_writer, typestore
from volmap_ros.config import load_preset
from volmap_ros.data.sources import open_source
from volmap_ros.fusion import Points
from volmap_ros.pipeline import OUTPUT_DTYPE, output_points, SegmentationResult
from volmap_ros.pointcloud import (aligned_dtype, DATATYPE_CODES, encode_points, FLOAT32,
                                   FLOAT64, INT16, rclpy_cloud, read_points, rosbags_cloud,
                                   UINT16, UINT8)

CONFIG = load_preset('cocoon')
SIZES = {datatype: np.dtype(code).itemsize for datatype, code in DATATYPE_CODES.items()}
LABELS_TABLE = [('x', FLOAT32, 0), ('y', FLOAT32, 4), ('z', FLOAT32, 8),
                ('intensity', FLOAT32, 12), ('confidence', FLOAT32, 16), ('label', UINT8, 20),
                ('sensor', UINT8, 21), ('ring', UINT16, 22)]
"""/volmap/labels as documented: (name, PointField datatype, offset), point_step 24."""
RGB_TABLE = [('x', FLOAT32, 0), ('y', FLOAT32, 4), ('z', FLOAT32, 8), ('rgb', FLOAT32, 12),
             ('label', UINT8, 16)]
"""/volmap/labels_rgb as documented, point_step 20."""
OLD_LABELS_DTYPE = np.dtype([('x', '<f4'), ('y', '<f4'), ('z', '<f4'), ('intensity', '<f4'),
                             ('label', 'u1'), ('confidence', '<f4'), ('sensor', 'u1'),
                             ('ring', '<u2')])
"""The packed layout /volmap/labels had before (confidence at byte 17, point_step 24)."""


def aligned_reader(msg: Any) -> dict[str, np.ndarray]:
    """Each field of a PointCloud2 as a C++ ``PointCloud2Iterator<T>`` reads it: a T at byte
    ``i * point_step + offset`` of an 8-byte aligned buffer; asserts that every offset is a
    multiple of ``sizeof(T)`` and point_step a multiple of the largest field type."""
    assert not msg.is_bigendian
    largest = max(SIZES[f.datatype] for f in msg.fields)
    assert msg.point_step % largest == 0, (msg.point_step, largest)
    raw = np.frombuffer(bytes(msg.data), np.uint8)
    buffer = np.zeros(-(-raw.size // 8), np.float64).view(np.uint8)[:raw.size]  # 8-aligned
    buffer[:] = raw
    count = msg.width * msg.height
    columns = {}
    for field in msg.fields:
        size = SIZES[field.datatype]
        assert field.offset % size == 0, f'{field.name} at byte {field.offset}, size {size}'
        assert field.offset + size * field.count <= msg.point_step
        column = np.ndarray((count,), np.dtype('<' + DATATYPE_CODES[field.datatype]), buffer,
                            field.offset, (msg.point_step,))
        assert column.flags.aligned, field.name
        columns[field.name] = column
    return columns


def table(msg: Any) -> list[tuple[str, int, int]]:
    return [(f.name, f.datatype, f.offset) for f in msg.fields]


def random_result(n: int, seed: int = 0) -> SegmentationResult:
    """A segmentation result of random columns (every field distinct, a sensor index > 0)."""
    rng = np.random.default_rng(seed)
    points = Points(rng.normal(0.0, 20.0, (n, 3)).astype(np.float32),
                    rng.random(n).astype(np.float32), rng.integers(0, 64, n).astype(np.uint16),
                    rng.integers(0, 5, n).astype(np.uint8), np.full(n, 64, np.uint16))
    labels = rng.integers(0, 256, n).astype(np.uint8)
    return SegmentationResult(points, labels, rng.random(n).astype(np.float32),
                              np.zeros(n, np.int64), np.zeros(4, np.uint8))


def expected_columns(result: SegmentationResult) -> dict[str, np.ndarray]:
    points = result.points
    return {'x': points.xyz[:, 0], 'y': points.xyz[:, 1], 'z': points.xyz[:, 2],
            'intensity': points.intensity, 'confidence': result.confidence,
            'label': result.labels, 'sensor': points.sensor, 'ring': points.ring}


def kernels_or_numpy(name: str) -> Any:
    if name == 'numpy':
        return None
    pytest.importorskip('numba')
    from volmap_ros.kernels import load

    return load()


@pytest.mark.parametrize('kernels', ['numpy', 'numba'])
def test_labels_cloud_is_the_documented_aligned_layout(kernels: str) -> None:
    """The pipeline's output (numpy or compiled writer) as the node publishes it: the
    documented table, every field aligned, each one's values where a C++ reader looks."""
    from std_msgs.msg import Header

    result = random_result(1000, seed=3)
    result.kernels = kernels_or_numpy(kernels)
    msg = rclpy_cloud(output_points(result), Header(frame_id='base_link'), is_dense=True)
    assert table(msg) == LABELS_TABLE and msg.point_step == 24
    assert msg.row_step == msg.width * msg.point_step == len(msg.data)
    columns = aligned_reader(msg)
    decoded = read_points(msg)
    for name, column in expected_columns(result).items():
        np.testing.assert_array_equal(columns[name], column, err_msg=name)
        np.testing.assert_array_equal(decoded[name], column, err_msg=name)


def test_labels_cloud_round_trips_through_cdr() -> None:
    """rclpy's and rosbags' serialisation keep the layout and the values."""
    from rclpy.serialization import deserialize_message, serialize_message
    from sensor_msgs.msg import PointCloud2
    from std_msgs.msg import Header

    result = random_result(257, seed=5)
    points = output_points(result)
    msg = rclpy_cloud(points, Header(frame_id='base_link'))
    again = deserialize_message(serialize_message(msg), PointCloud2)
    store = typestore()
    bag_msg = rosbags_cloud(points, make_header(7, 'base_link'), store)
    from_bag = store.deserialize_cdr(store.serialize_cdr(bag_msg, bag_msg.__msgtype__),
                                     bag_msg.__msgtype__)
    for decoded in (again, from_bag):
        assert table(decoded) == LABELS_TABLE and decoded.point_step == 24
        columns = aligned_reader(decoded)
        np.testing.assert_array_equal(read_points(decoded), points)
        for name in OUTPUT_DTYPE.names:
            np.testing.assert_array_equal(columns[name], points[name], err_msg=name)


def test_both_clouds_read_with_sensor_msgs_py() -> None:
    """ROS 2's own Python reader gets every field's values of both clouds."""
    point_cloud2 = pytest.importorskip(
        'sensor_msgs_py.point_cloud2',
        reason='sensor_msgs_py comes with ROS 2 from apt (ros-jazzy-sensor-msgs-py); no wheel '
               'of it exists for the venv')
    from std_msgs.msg import Header

    from volmap_ros.ros.segmenter import colorize
    from volmap_ros.viz import packed_rgb

    labelled = output_points(random_result(257, seed=5))
    coloured = colorize(labelled, packed_rgb(CONFIG.class_names))
    for points in (labelled, coloured):
        msg = rclpy_cloud(points, Header(frame_id='base_link'))
        read = point_cloud2.read_points(msg, skip_nans=False)
        for name in points.dtype.names:
            np.testing.assert_array_equal(np.asarray(read[name]).reshape(-1), points[name],
                                          err_msg=name)


def test_rgb_cloud_is_aligned_with_zero_padding() -> None:
    from std_msgs.msg import Header

    from volmap_ros.ros.segmenter import colorize
    from volmap_ros.viz import packed_rgb

    result = random_result(300, seed=7)
    labelled = output_points(result)
    colours = packed_rgb(CONFIG.class_names)
    coloured = colorize(labelled, colours)
    msg = rclpy_cloud(coloured, Header(frame_id='base_link'), is_dense=True)
    assert table(msg) == RGB_TABLE and msg.point_step == 20
    columns = aligned_reader(msg)
    for axis in 'xyz':
        np.testing.assert_array_equal(columns[axis], labelled[axis])
    np.testing.assert_array_equal(columns['label'], labelled['label'])
    np.testing.assert_array_equal(columns['rgb'].view(np.uint32), colours[labelled['label']])
    records = np.frombuffer(bytes(msg.data), np.uint8).reshape(-1, msg.point_step)
    assert not records[:, 17:].any()  # the padding after label
    np.testing.assert_array_equal(read_points(msg), coloured)


def test_aligned_dtype_keeps_its_offsets_and_zeroes_converted_padding() -> None:
    """encode_points keeps an aligned dtype's layout (padding included) and packs any other
    dtype tightly, even one equal to an aligned dtype in everything but the flag."""
    fields = [('label', 'u1'), ('x', '<f8'), ('ring', '<u2'), ('rgb', 'u1', (3,)),
              ('weight', '>f4'), ('flag', '<i2')]
    aligned = aligned_dtype(fields)
    points = np.zeros(5, fields)
    for number, name in enumerate(points.dtype.names):
        points[name] = np.arange(points[name].size).reshape(points[name].shape) + number
    converted = points.astype(aligned)  # big-endian weight: encode converts, padding zero
    layout = encode_points(converted)
    assert [(f.name, f.datatype, f.offset, f.count) for f in layout.fields] == [
        ('label', UINT8, 0, 1), ('x', FLOAT64, 8, 1), ('ring', UINT16, 16, 1),
        ('rgb', UINT8, 18, 3), ('weight', FLOAT32, 24, 1), ('flag', INT16, 28, 1)]
    assert layout.point_step == 32
    records = layout.data.reshape(5, 32)
    padding = np.ones(32, bool)
    for field in layout.fields:
        padding[field.offset:field.offset + SIZES[field.datatype] * field.count] = False
    assert not records[:, padding].any()
    msg = make_msg(layout)
    aligned_reader(msg)
    np.testing.assert_array_equal(read_points(msg, require_xyz=False), points)
    names = list(aligned.names)
    twin = np.dtype({'names': names, 'formats': [aligned.fields[n][0] for n in names],
                     'offsets': [aligned.fields[n][1] for n in names],
                     'itemsize': aligned.itemsize})
    assert twin == aligned and not twin.isalignedstruct
    assert encode_points(np.zeros(5, twin)).point_step == 1 + 8 + 2 + 3 + 4 + 2


def make_msg(layout: Any) -> Any:
    from types import SimpleNamespace

    count = layout.data.size // layout.point_step
    return SimpleNamespace(height=1, width=count, fields=layout.fields, is_bigendian=False,
                           point_step=layout.point_step, row_step=layout.data.size,
                           data=layout.data)


@pytest.mark.parametrize('dtype', [OUTPUT_DTYPE, OLD_LABELS_DTYPE], ids=['aligned', 'old'])
def test_labelled_bags_of_either_layout_are_read_by_name(tmp_path: Path,
                                                         dtype: np.dtype) -> None:
    """A /volmap/labels bag recorded before the aligned layout (confidence at byte 17) is
    training and evaluation data as before: the labelled source reads fields by name."""
    result = random_result(400, seed=11)
    result.labels[:] = np.minimum(result.labels, len(CONFIG.class_names) - 1)
    result.points.ring[:] %= min(s.layers for s in CONFIG.sensors)
    order = np.argsort(result.points.sensor, kind='stable')  # rig order, as the node's
    cloud = np.zeros(400, dtype)
    for name, column in expected_columns(result).items():
        cloud[name] = column[order]
    store = typestore()
    bag = tmp_path / 'labelled'
    with open_writer(bag) as writer:
        writer.add_topic('/volmap/labels', 'sensor_msgs/msg/PointCloud2')
        writer.write('/volmap/labels', 1, rosbags_cloud(cloud, make_header(1, 'base_link'),
                                                        store))
    (frame,) = open_source(f'labelled:{bag}', CONFIG)
    np.testing.assert_array_equal(frame.labels, cloud['label'])
    np.testing.assert_array_equal(frame.points.sensor, cloud['sensor'])
    np.testing.assert_array_equal(frame.points.ring, cloud['ring'])
    np.testing.assert_array_equal(frame.points.xyz, np.stack([cloud[a] for a in 'xyz'], 1))
    np.testing.assert_array_equal(frame.points.intensity, cloud['intensity'])
