"""PointCloud2 <-> numpy structured arrays, free of ROS.

Decoding is duck-typed: :func:`read_points` takes anything with the attributes of a
``sensor_msgs/msg/PointCloud2`` (``height, width, fields, is_bigendian, point_step, row_step,
data``), such as an rclpy message (``data`` an ``array.array('B')``), a rosbags message (``data``
a numpy uint8 array) or a ``types.SimpleNamespace``. Every malformed cloud raises
:class:`CloudFormatError`, never an ``IndexError`` or a numpy error.

Encoding builds a little-endian layout (:func:`encode_points`), tightly packed, or, for a dtype
of :func:`aligned_dtype`, naturally aligned (every field at a multiple of its type's size, the
point_step a multiple of the largest, as PCL, RViz and C++ ``PointCloud2Iterator`` readers
expect), and from it a message of the caller's classes (:func:`make_cloud_msg`), rclpy's or a
rosbags typestore's; rclpy is only imported inside :func:`rclpy_cloud`.
"""

from __future__ import annotations

import array
from dataclasses import dataclass, is_dataclass
import operator
from typing import Any

import numpy as np

from volmap_ros.errors import VolmapError

INT8 = 1
UINT8 = 2
INT16 = 3
UINT16 = 4
INT32 = 5
UINT32 = 6
FLOAT32 = 7
FLOAT64 = 8

# PointField datatype -> numpy type code without byte order.
DATATYPE_CODES: dict[int, str] = {
    INT8: 'i1', UINT8: 'u1', INT16: 'i2', UINT16: 'u2',
    INT32: 'i4', UINT32: 'u4', FLOAT32: 'f4', FLOAT64: 'f8',
}
_DATATYPE_OF_CODE = {code: datatype for datatype, code in DATATYPE_CODES.items()}
_MESSAGE_ATTRIBUTES = ('height', 'width', 'fields', 'is_bigendian', 'point_step', 'row_step',
                       'data')


class CloudFormatError(VolmapError, ValueError):
    """A PointCloud2 (or an array to encode as one) is malformed; the message names the problem."""


@dataclass(frozen=True)
class FieldSpec:
    """One ``sensor_msgs/msg/PointField``: ``count`` values of ``datatype`` at byte ``offset``."""

    name: str
    offset: int
    datatype: int
    count: int


@dataclass(frozen=True)
class CloudLayout:
    """An encoded cloud of N points, little endian.

    Attributes:
        fields: the point fields, in the order of the array's dtype.
        point_step: bytes per point.
        data: (N * point_step,) uint8 numpy array (bytes-like); it may be a view of the encoded
            points when their dtype already was the packed little-endian layout.
    """

    fields: list[FieldSpec]
    point_step: int
    data: np.ndarray


def _as_uint(value: Any, name: str) -> int:
    try:
        number = operator.index(value)
    except TypeError:
        raise CloudFormatError(f'{name} must be an integer, got {value!r}') from None
    if number < 0:
        raise CloudFormatError(f'{name} must not be negative, got {number}')
    return number


def _field_dtype(fields: Any, point_step: int, byteorder: str) -> np.dtype:
    """Structured dtype of the PointFields (message order) with itemsize ``point_step``."""
    try:
        fields = list(fields)
    except TypeError:
        raise CloudFormatError(f'fields must be a sequence, got {fields!r}') from None
    names: list[str] = []
    formats: list[np.dtype] = []
    offsets: list[int] = []
    for index, field in enumerate(fields):
        try:
            name, offset, datatype, count = (field.name, field.offset, field.datatype, field.count)
        except AttributeError as error:
            raise CloudFormatError(f'fields[{index}] is not a PointField: {error}') from None
        if not isinstance(name, str) or not name:
            raise CloudFormatError(f'fields[{index}] has an invalid name {name!r}')
        if name in names:
            raise CloudFormatError(f'duplicate field name {name!r}')
        offset = _as_uint(offset, f'field {name!r} offset')
        datatype = _as_uint(datatype, f'field {name!r} datatype')
        count = _as_uint(count, f'field {name!r} count')
        if datatype not in DATATYPE_CODES:
            raise CloudFormatError(f'field {name!r} has unknown datatype {datatype} '
                                   f'(expected 1..8)')
        if count == 0:
            raise CloudFormatError(f'field {name!r} has count 0')
        base = np.dtype(byteorder + DATATYPE_CODES[datatype])
        end = offset + base.itemsize * count
        if end > point_step:
            raise CloudFormatError(f'field {name!r} (offset {offset}, datatype {datatype}, '
                                   f'count {count}) ends at byte {end}, past point_step '
                                   f'{point_step}')
        names.append(name)
        try:
            formats.append(base if count == 1 else np.dtype((base, (count,))))
        except (ValueError, TypeError, OverflowError) as error:
            raise CloudFormatError(f'field {name!r} count {count} cannot be represented: '
                                   f'{error}') from None
        offsets.append(offset)
    try:
        return np.dtype({'names': names, 'formats': formats, 'offsets': offsets,
                         'itemsize': point_step})
    except (TypeError, ValueError) as error:  # defensive: the checks above should cover it
        raise CloudFormatError(f'fields do not form a valid layout: {error}') from None


_DTYPE_CACHE: dict[tuple[Any, ...], np.dtype] = {}
_DTYPE_CACHE_SIZE = 64


def _cached_field_dtype(fields: Any, point_step: int, byteorder: str) -> np.dtype:
    """:func:`_field_dtype`, remembered for layouts of plain ``str``/``int`` attributes (what
    rclpy and rosbags give): a cloud of a known layout costs a tuple and a dict lookup."""
    try:
        fields = list(fields)  # once: it may be a one-shot iterable
        key = (point_step, byteorder) + tuple(
            (f.name, f.offset, f.datatype, f.count) for f in fields)
        plain = all(type(name) is str and type(offset) is int and type(datatype) is int
                    and type(count) is int for name, offset, datatype, count in key[2:])
    except (AttributeError, TypeError):
        plain = False
    if not plain:
        return _field_dtype(fields, point_step, byteorder)
    dtype = _DTYPE_CACHE.get(key)
    if dtype is None:
        dtype = _field_dtype(fields, point_step, byteorder)
        if len(_DTYPE_CACHE) >= _DTYPE_CACHE_SIZE:
            _DTYPE_CACHE.clear()
        _DTYPE_CACHE[key] = dtype
    return dtype


def _byte_view(data: Any) -> np.ndarray:
    """The message's ``data`` as a (L,) uint8 array, a view where the buffer allows."""
    if isinstance(data, np.ndarray):
        if data.dtype == np.uint8:
            return np.ascontiguousarray(data.reshape(-1))
        if data.dtype.kind not in 'iu':
            raise CloudFormatError(f'data must hold bytes, got a {data.dtype} array')
        values = data.reshape(-1)
    else:
        try:
            return np.frombuffer(data, dtype=np.uint8)
        except (TypeError, ValueError, BufferError):
            pass
        try:
            values = np.asarray(data)
        except (TypeError, ValueError, OverflowError) as error:
            raise CloudFormatError(f'data is not a byte sequence: {error}') from None
        if values.size == 0:
            return np.zeros(0, np.uint8)
        if values.ndim != 1 or values.dtype.kind not in 'iu':
            raise CloudFormatError(f'data is not a byte sequence (dtype {values.dtype}, '
                                   f'shape {values.shape})')
    if values.size and (values.min() < 0 or values.max() > 255):
        raise CloudFormatError('data holds values outside 0..255')
    return values.astype(np.uint8)


def read_points(msg: Any, require_xyz: bool = True) -> np.ndarray:
    """Decode a PointCloud2 into a structured array; see :func:`_read_points`.

    Every failure is a CloudFormatError: numpy's own errors for a layout past what it can
    represent (a field count of 2**31, a size that overflows) are mapped to it as well.
    """
    try:
        return _read_points(msg, require_xyz)
    except CloudFormatError:
        raise
    except (ValueError, TypeError, OverflowError, MemoryError, IndexError) as error:
        raise CloudFormatError(f'cloud cannot be decoded: {type(error).__name__}: '
                               f'{str(error)[:200]}') from None


def _read_points(msg: Any, require_xyz: bool = True) -> np.ndarray:
    """Decode a PointCloud2 into a structured array.

    Args:
        msg: a ``sensor_msgs/msg/PointCloud2`` of rclpy or rosbags, or any object with its
            attributes (``data`` bytes-like, an ``array.array('B')``, a uint8 array or a sequence
            of ints; ``fields`` items with ``name, offset, datatype, count``).
        require_xyz: raise unless the cloud has fields x, y and z.

    Returns:
        (height * width,) structured array, organized clouds flattened in row-major order (index
        ``row * width + column``). Fields keep the message's order and offsets (a field with
        ``count > 1`` is a subarray of shape (count,)); the itemsize is ``point_step``, so gaps
        and padding stay (``numpy.lib.recfunctions.repack_fields`` compacts). Without row padding
        and in native byte order the result is a zero-copy view of ``msg.data`` (read-only when the
        buffer is); row padding, a big-endian cloud or a non-buffer ``data`` give a copy.
        Big-endian clouds are converted to native byte order. An empty cloud (width or height 0)
        gives a (0,) array of the fields' dtype.

    Raises:
        CloudFormatError: a missing attribute; point_step 0; a negative or non-integer size; an
            unknown datatype, count 0, a field past point_step, a duplicate or empty field name;
            row_step < width * point_step; len(data) != height * row_step; no x/y/z field when
            ``require_xyz``.
    """
    values: dict[str, Any] = {}
    for attribute in _MESSAGE_ATTRIBUTES:
        try:
            values[attribute] = getattr(msg, attribute)
        except AttributeError:
            raise CloudFormatError(f'message has no {attribute!r} attribute') from None
    height = _as_uint(values['height'], 'height')
    width = _as_uint(values['width'], 'width')
    point_step = _as_uint(values['point_step'], 'point_step')
    row_step = _as_uint(values['row_step'], 'row_step')
    if point_step == 0:
        raise CloudFormatError('point_step is 0')
    bigendian = bool(values['is_bigendian'])
    dtype = _cached_field_dtype(values['fields'], point_step, '>' if bigendian else '<')
    if require_xyz:
        missing = [axis for axis in ('x', 'y', 'z') if axis not in dtype.names]
        if missing:
            raise CloudFormatError(f'cloud has no field {", ".join(missing)} '
                                   f'(fields: {list(dtype.names)})')
    packed_row = width * point_step
    if row_step < packed_row:
        raise CloudFormatError(f'row_step {row_step} < width {width} * point_step {point_step}')
    data = _byte_view(values['data'])
    if data.size != height * row_step:
        raise CloudFormatError(f'data has {data.size} bytes, expected height {height} * row_step '
                               f'{row_step} = {height * row_step}')
    native = dtype.newbyteorder('=') if bigendian else dtype
    if width == 0 or height == 0:
        return np.zeros(0, native)
    if row_step == packed_row or height == 1:
        points = data[:packed_row * height].view(dtype) if height == 1 else data.view(dtype)
    else:
        rows = data.reshape(height, row_step)[:, :packed_row]
        points = np.ascontiguousarray(rows).view(dtype).reshape(-1)
    return points.astype(native) if bigendian else points


def _field_spec(name: str, field_dtype: np.dtype, offset: int) -> FieldSpec:
    base, shape = (field_dtype.subdtype if field_dtype.subdtype is not None
                   else (field_dtype, ()))
    if len(shape) > 1:
        raise CloudFormatError(f'field {name!r} has subarray shape {shape}; only (count,) is '
                               f'supported')
    count = shape[0] if shape else 1
    datatype = _DATATYPE_OF_CODE.get(f'{base.kind}{base.itemsize}')
    if datatype is None or base.fields is not None or count == 0:
        raise CloudFormatError(f'field {name!r} has dtype {field_dtype}, which no PointField '
                               f'datatype holds (int8/16/32, uint8/16/32, float32/64, count >= 1)')
    return FieldSpec(name, offset, datatype, count)


def aligned_dtype(fields: list[tuple[Any, ...]]) -> np.dtype:
    """The structured dtype of ``fields`` (numpy's ``[(name, type), ...]`` form) laid out as a C
    struct: each field at the next multiple of its type's size, the itemsize a multiple of the
    largest field type's size (tail padding). :func:`encode_points` keeps this layout as the
    cloud's offsets and point_step, where any other dtype is packed tightly."""
    return np.dtype(fields, align=True)


def _packed_layout(dtype: np.dtype) -> tuple[list[FieldSpec], np.dtype, int]:
    """(PointFields, little-endian dtype, point_step) of a structured dtype: the dtype's own
    offsets and itemsize for an aligned one (:func:`aligned_dtype`), else tightly packed."""
    key = (dtype, dtype.isalignedstruct)  # equal dtypes may differ in alignment alone
    cached = _LAYOUT_CACHE.get(key)
    if cached is not None:
        return cached
    specs: list[FieldSpec] = []
    formats: list[np.dtype] = []
    offset = 0
    for name in dtype.names:
        field_dtype, field_offset = dtype.fields[name][:2]
        spec = _field_spec(name, field_dtype, field_offset if dtype.isalignedstruct else offset)
        base = np.dtype(DATATYPE_CODES[spec.datatype]).newbyteorder('<')
        formats.append(base if spec.count == 1 else np.dtype((base, (spec.count,))))
        specs.append(spec)
        offset += base.itemsize * spec.count
    point_step = dtype.itemsize if dtype.isalignedstruct else offset
    packed = np.dtype({'names': list(dtype.names), 'formats': formats,
                       'offsets': [spec.offset for spec in specs], 'itemsize': point_step})
    if len(_LAYOUT_CACHE) >= _DTYPE_CACHE_SIZE:
        _LAYOUT_CACHE.clear()
    _LAYOUT_CACHE[key] = (specs, packed, point_step)
    return specs, packed, point_step


_LAYOUT_CACHE: dict[tuple[np.dtype, bool], tuple[list[FieldSpec], np.dtype, int]] = {}


def encode_points(points: np.ndarray) -> CloudLayout:
    """A (N,) structured array -> its little-endian PointCloud2 layout.

    Fields follow the dtype's order, each at the sum of the sizes before it (tightly packed),
    or, for a dtype of :func:`aligned_dtype`, at the dtype's own aligned offsets with its
    itemsize as point_step (padding bytes zero where the points are converted); a (count,)
    subarray field becomes a PointField with that count. Raises CloudFormatError for a
    non-structured or non-1-D array and for fields of any other type than the eight PointField
    datatypes.
    """
    if not isinstance(points, np.ndarray) or points.dtype.names is None:
        raise CloudFormatError('points must be a numpy structured array')
    if points.ndim != 1:
        raise CloudFormatError(f'points must be 1-D, got shape {points.shape}')
    if not points.dtype.names:
        raise CloudFormatError('points have no fields')
    specs, packed, point_step = _packed_layout(points.dtype)
    padded = point_step > sum(packed.fields[spec.name][0].itemsize for spec in specs)
    if padded and points.dtype != packed:
        encoded = np.zeros(points.shape, packed)  # no stray bytes in the padding
        encoded[...] = points
    else:
        encoded = np.ascontiguousarray(points.astype(packed, copy=False))
    return CloudLayout(list(specs), point_step, encoded.view(np.uint8).reshape(-1))


def cloud_buffer(count: int, dtype: np.dtype) -> np.ndarray:
    """A (count,) array of ``dtype``, zero-filled, whose memory is an ``array.array('B')``.

    Such an array, filled and passed to :func:`make_cloud_msg` (``rclpy_cloud``) with a packed
    little-endian dtype, becomes the message's ``data`` as it is: the output cloud is written
    once, in place, and never copied (rclpy's message keeps an ``array.array('B')``).
    """
    data = array.array('B', b'\0') * (count * dtype.itemsize)
    return np.frombuffer(data, dtype) if count else np.zeros(0, dtype)


def _owning_bytes(points: np.ndarray, layout: CloudLayout) -> array.array | None:
    """The ``array.array('B')`` that ``points`` is the whole of (see :func:`cloud_buffer`), if
    its layout is the packed one; else None."""
    data = points.base
    data = data.obj if isinstance(data, memoryview) else data  # np.frombuffer's base
    if (isinstance(data, array.array) and data.typecode == 'B'
            and len(data) == layout.data.size and layout.data.size
            and data.buffer_info()[0] == layout.data.__array_interface__['data'][0]):
        return data
    return None


def _is_dense(points: np.ndarray) -> bool:
    for axis in ('x', 'y', 'z'):
        if axis in points.dtype.names:
            column = points[axis]
            if column.dtype.kind == 'f' and not np.isfinite(column).all():
                return False
    return True


def make_cloud_msg(points: np.ndarray, header: Any, cloud_cls: type, field_cls: type,
                   height: int = 1, is_dense: bool | None = None) -> Any:
    """A PointCloud2 of ``cloud_cls`` (rclpy's or a rosbags typestore's) from (N,) points.

    The points fill ``height`` rows of ``N / height`` in row-major order (no row padding);
    ``is_dense`` None means True only when every float x, y and z is finite (a caller that knows,
    such as the segmenter with its filtered points, saves that check). A rosbags message (a
    dataclass) gets ``data`` as a (N * point_step,) uint8 array, possibly sharing memory with
    ``points``; any other class is built from keywords and then given ``data`` as an
    ``array.array('B')``: one copy (none more under rclpy's field checks), or none where
    ``points`` came from :func:`cloud_buffer` (then the message shares its memory).
    """
    layout = encode_points(points)
    height = _as_uint(height, 'height')
    count = points.shape[0]
    if height == 0 or count % height:
        raise CloudFormatError(f'{count} points do not fill height {height} rows')
    width = count // height
    fields = [field_cls(name=spec.name, offset=spec.offset, datatype=spec.datatype,
                        count=spec.count) for spec in layout.fields]
    kwargs = {'header': header, 'height': height, 'width': width, 'fields': fields,
              'is_bigendian': False, 'point_step': layout.point_step,
              'row_step': width * layout.point_step,
              'is_dense': _is_dense(points) if is_dense is None else bool(is_dense)}
    if is_dataclass(cloud_cls):
        return cloud_cls(data=layout.data, **kwargs)
    if '_check_fields' in getattr(cloud_cls, '__slots__', ()):
        # rclpy (Jazzy): with field checks off (its default) the data setter copies the array
        # once more; with them on it keeps the array as it is.
        kwargs['check_fields'] = True
    msg = cloud_cls(**kwargs)
    data = _owning_bytes(points, layout)
    if data is None:
        data = array.array('B')
        data.frombytes(layout.data)
    msg.data = data
    return msg


def rclpy_cloud(points: np.ndarray, header: Any, height: int = 1,
                is_dense: bool | None = None) -> Any:
    """An rclpy ``sensor_msgs.msg.PointCloud2`` of (N,) points; see :func:`make_cloud_msg`."""
    from sensor_msgs.msg import PointCloud2, PointField

    return make_cloud_msg(points, header, PointCloud2, PointField, height, is_dense)


def rosbags_cloud(points: np.ndarray, header: Any, typestore: Any, height: int = 1) -> Any:
    """A rosbags ``sensor_msgs__msg__PointCloud2`` of ``typestore`` (header of the same store)."""
    return make_cloud_msg(points, header, typestore.types['sensor_msgs/msg/PointCloud2'],
                          typestore.types['sensor_msgs/msg/PointField'], height)
