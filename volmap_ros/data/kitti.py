"""KITTI readers: the 3D object benchmark (velodyne + label_2 + calib), SemanticKITTI scans and
SqueezeSeg's spherical KITTI frames.

Per-point labels for the object benchmark come from its 3D boxes, as the VolMap paper does: a
point inside an object's box takes the object's class, any other point in the front camera's
field of view is background, and points outside that view are unlabelled (KITTI annotates only
what the camera sees, so they are unknown, not background). ``DontCare`` regions (2D boxes in
the image) are ignored: a point projecting into one is unlabelled unless it lies in a 3D box.
Types outside the paper's five classes (``Tram``, ``Misc``) are ignored too.

All coordinates returned here are in the Velodyne frame (x forward, y left, z up); the
``kitti`` preset's extrinsic (z = 1.73 m) moves them to base_link.
"""

from __future__ import annotations

from dataclasses import dataclass
import os
from pathlib import Path
from typing import Iterator, Mapping, Sequence

import numpy as np

from volmap_ros.config import DEFAULT_CLASS_NAMES, VolMapConfig
from volmap_ros.data.frames import frame_from_clouds, LabelledFrame
from volmap_ros.errors import VolmapError
from volmap_ros.volume import UNLABELLED

KITTI_IMAGE_SIZE = (1242, 375)
"""(width, height) of KITTI's colour images, used when ``image_2`` is not there to read."""

KITTI_TYPE_TO_CLASS: Mapping[str, str | None] = {
    'Car': 'car',
    'Van': 'van',
    'Truck': 'truck',
    'Pedestrian': 'pedestrian',
    'Person_sitting': 'pedestrian',
    'Cyclist': 'cyclist',
    'Tram': None,
    'Misc': None,
    'DontCare': None,
}
"""KITTI object type -> class name; None: an ignore region (its points are unlabelled)."""


POINT_DTYPE = np.dtype([('x', '<f4'), ('y', '<f4'), ('z', '<f4'), ('intensity', '<f4')])
"""Structured dtype of a KITTI scan as given to :class:`volmap_ros.fusion.SensorFrontend`."""


CALIB_KEYS = {
    'P2': ('P2',),
    'R0_rect': ('R0_rect', 'R_rect'),
    'Tr_velo_to_cam': ('Tr_velo_to_cam', 'Tr_velo_cam'),
}
"""Matrix -> the names it goes by in object (first) and tracking calibration files."""

CALIB_SHAPES = {'P2': (3, 4), 'R0_rect': (3, 3), 'Tr_velo_to_cam': (3, 4)}
"""The matrices read from a calibration file, and their shapes."""


class KittiFormatError(VolmapError, ValueError):
    """A KITTI file is missing or malformed; the message names the file and the problem."""


@dataclass(frozen=True)
class KittiCalib:
    """The matrices of one ``calib/NNNNNN.txt`` needed to label points.

    Attributes:
        p2: (3, 4) projection of rectified camera-0 coordinates to the left colour image.
        r0_rect: (3, 3) rectifying rotation of camera 0.
        tr_velo_to_cam: (3, 4) Velodyne -> camera-0 transform.
    """

    p2: np.ndarray
    r0_rect: np.ndarray
    tr_velo_to_cam: np.ndarray

    def velo_to_rect(self, xyz: np.ndarray) -> np.ndarray:
        """Velodyne-frame points (N, 3) -> rectified camera-0 coordinates (N, 3) float64."""
        cam = xyz.astype(np.float64) @ self.tr_velo_to_cam[:, :3].T + self.tr_velo_to_cam[:, 3]
        return cam @ self.r0_rect.T

    def rect_to_velo(self, xyz_rect: np.ndarray) -> np.ndarray:
        """Rectified camera-0 coordinates (N, 3) -> Velodyne frame (N, 3) float64."""
        cam = np.asarray(xyz_rect, np.float64) @ self.r0_rect  # inverse of a rotation
        rotation = self.tr_velo_to_cam[:, :3]
        return np.linalg.solve(rotation, (cam - self.tr_velo_to_cam[:, 3]).T).T

    def project(self, xyz_rect: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Rectified points (N, 3) -> image pixels (N, 2) float64 and depth (N,) float64."""
        homogeneous = np.concatenate([xyz_rect, np.ones((xyz_rect.shape[0], 1))], axis=1)
        uvw = homogeneous @ self.p2.T
        depth = uvw[:, 2]
        with np.errstate(divide='ignore', invalid='ignore'):
            pixels = uvw[:, :2] / depth[:, None]
        return pixels, depth


@dataclass(frozen=True)
class KittiObjects:
    """The objects of one ``label_2/NNNNNN.txt``, one row per object (M of them).

    Attributes:
        types: (M,) str KITTI type (Car, Van, ..., DontCare).
        bbox: (M, 4) float64 2D box in the image: left, top, right, bottom (pixels).
        dimensions: (M, 3) float64 height, width, length (metres).
        location: (M, 3) float64 centre of the box's bottom face, rectified camera-0 frame.
        rotation_y: (M,) float64 yaw about the camera's y axis (radians).
    """

    types: np.ndarray
    bbox: np.ndarray
    dimensions: np.ndarray
    location: np.ndarray
    rotation_y: np.ndarray

    def __len__(self) -> int:
        return int(self.types.shape[0])


@dataclass
class KittiFrame:
    """One labelled KITTI scan, in the Velodyne frame.

    Attributes:
        frame_id: the file stem (``000001``).
        cloud: (N,) POINT_DTYPE structured scan (x, y, z, intensity).
        labels: (N,) uint8 class index into ``class_names``, UNLABELLED where unknown.
        instances: (N,) int32 index of the object (row of ``objects``) whose 3D box holds the
            point, -1 for none.
        in_view: (N,) bool, True for points in the camera's field of view.
        objects: the frame's annotations.
        boxes_velo: (M, 8, 3) float64 corners of each object's box in the Velodyne frame
            (NaN for DontCare rows, which have no 3D box).
    """

    frame_id: str
    cloud: np.ndarray
    labels: np.ndarray
    instances: np.ndarray
    in_view: np.ndarray
    objects: KittiObjects
    boxes_velo: np.ndarray


def read_velodyne(path: str | os.PathLike) -> np.ndarray:
    """A KITTI ``.bin`` scan (float32 x, y, z, reflectance) -> (N,) POINT_DTYPE."""
    path = Path(path)
    try:
        raw = np.fromfile(path, dtype='<f4')
    except FileNotFoundError:
        raise KittiFormatError(f'scan not found: {path}') from None
    if raw.size % 4:
        raise KittiFormatError(f'{path}: size {raw.size * 4} bytes is not a whole number of '
                               f'16-byte points')
    return raw.view(POINT_DTYPE).reshape(-1).copy()


def read_calib(path: str | os.PathLike) -> KittiCalib:
    """A KITTI object or tracking ``calib`` file -> :class:`KittiCalib`; either key spelling
    (:data:`CALIB_KEYS`), with or without colons."""
    path = Path(path)
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise KittiFormatError(f'calibration not found: {path}') from None
    values: dict[str, list[str]] = {}
    for line in text.splitlines():
        fields = line.replace(':', ' ', 1).split()
        if fields:
            values[fields[0]] = fields[1:]
    matrices: dict[str, np.ndarray] = {}
    for name, spellings in CALIB_KEYS.items():
        key = next((k for k in spellings if k in values), None)
        if key is None:
            raise KittiFormatError(f'{path}: no {" or ".join(spellings)}')
        try:
            numbers = np.array([float(v) for v in values[key]], np.float64)
        except ValueError:
            raise KittiFormatError(f'{path}: {key} has a non-numeric value') from None
        shape = CALIB_SHAPES[name]
        if numbers.size != shape[0] * shape[1]:
            raise KittiFormatError(f'{path}: {key} has {numbers.size} values, expected '
                                   f'{shape[0] * shape[1]}')
        matrices[name] = numbers.reshape(shape)
    return KittiCalib(matrices['P2'], matrices['R0_rect'], matrices['Tr_velo_to_cam'])


def read_label_rows(path: str | os.PathLike, leading: int = 0, layout: str = ''
                    ) -> tuple[list[list[str]], KittiObjects]:
    """The rows of a KITTI label file and their boxes: ``leading`` columns before the object
    type (0 in ``label_2``, 2 in tracking's ``label_02``: frame, track id), then the 15 of
    ``label_2``. -> (the rows' fields, :class:`KittiObjects`); ``layout`` names the columns in
    the error of a short row."""
    path = Path(path)
    try:
        lines = [line.split() for line in path.read_text().splitlines() if line.strip()]
    except FileNotFoundError:
        raise KittiFormatError(f'labels not found: {path}') from None
    columns = leading + 15
    for number, fields in enumerate(lines, start=1):
        if len(fields) < columns:
            raise KittiFormatError(f'{path}:{number}: expected {columns} columns{layout}, got '
                                   f'{len(fields)}')
        if fields[leading] not in KITTI_TYPE_TO_CLASS:
            raise KittiFormatError(f'{path}:{number}: unknown object type {fields[leading]!r}')
    try:
        numbers = np.array([[float(v) for v in fields[leading + 1:columns]] for fields in lines],
                           np.float64).reshape(-1, 14)
    except ValueError:
        raise KittiFormatError(f'{path}: a numeric column is not a number') from None
    objects = KittiObjects(types=np.array([fields[leading] for fields in lines], dtype=object),
                           bbox=numbers[:, 3:7], dimensions=numbers[:, 7:10],
                           location=numbers[:, 10:13], rotation_y=numbers[:, 13])
    return lines, objects


def read_objects(path: str | os.PathLike) -> KittiObjects:
    """A KITTI ``label_2/NNNNNN.txt`` -> :class:`KittiObjects` (15 columns per line)."""
    return read_label_rows(path)[1]


def box_corners_rect(objects: KittiObjects) -> np.ndarray:
    """Corners of each 3D box in rectified camera coordinates; (M, 8, 3) float64.

    Corner order: the bottom face (y = 0 in the box frame) then the top (y = -h), each
    counter-clockwise seen from above.
    """
    h, w, length = (objects.dimensions[:, i, None] for i in range(3))
    sign_x = np.array([1, 1, -1, -1, 1, 1, -1, -1], np.float64)
    sign_z = np.array([1, -1, -1, 1, 1, -1, -1, 1], np.float64)
    top = np.array([0, 0, 0, 0, 1, 1, 1, 1], np.float64)
    local = np.stack([sign_x * length / 2, -top * h, sign_z * w / 2], axis=-1)  # (M, 8, 3)
    cos, sin = np.cos(objects.rotation_y), np.sin(objects.rotation_y)
    zero, one = np.zeros_like(cos), np.ones_like(cos)
    rotation = np.stack([np.stack([cos, zero, sin], -1), np.stack([zero, one, zero], -1),
                         np.stack([-sin, zero, cos], -1)], axis=-2)  # (M, 3, 3) Ry
    return local @ np.swapaxes(rotation, -1, -2) + objects.location[:, None, :]


def points_in_boxes(xyz_rect: np.ndarray, objects: KittiObjects) -> np.ndarray:
    """Which box holds each point; (N, 3) rectified, M boxes -> (N, M) bool.

    A box is x in +-l/2, z in +-w/2 and y in [-h, 0] in its own frame (y down, origin at the
    centre of the bottom face). DontCare rows (no 3D box) hold nothing.
    """
    if len(objects) == 0:
        return np.zeros((xyz_rect.shape[0], 0), bool)
    offset = xyz_rect[:, None, :] - objects.location[None, :, :]  # (N, M, 3)
    cos, sin = np.cos(objects.rotation_y), np.sin(objects.rotation_y)
    # Box frame = Ry^T (p - location): x' = cos x - sin z, z' = sin x + cos z.
    local_x = cos * offset[..., 0] - sin * offset[..., 2]
    local_z = sin * offset[..., 0] + cos * offset[..., 2]
    local_y = offset[..., 1]
    h, w, length = (objects.dimensions[:, i] for i in range(3))
    has_box = (objects.types != 'DontCare') & (h > 0) & (w > 0) & (length > 0)
    return (has_box & (np.abs(local_x) <= length / 2) & (np.abs(local_z) <= w / 2)
            & (local_y <= 0) & (local_y >= -h))


def camera_view(calib: KittiCalib, xyz: np.ndarray,
                image_size: tuple[int, int] = KITTI_IMAGE_SIZE) -> tuple[np.ndarray, np.ndarray]:
    """Points (N, 3) Velodyne -> in the colour camera's view (N,) bool, pixels (N, 2)."""
    pixels, depth = calib.project(calib.velo_to_rect(xyz))
    width, height = image_size
    with np.errstate(invalid='ignore'):
        in_view = ((depth > 0.1) & (pixels[:, 0] >= 0) & (pixels[:, 0] < width)
                   & (pixels[:, 1] >= 0) & (pixels[:, 1] < height))
    return in_view, pixels


def label_points(cloud: np.ndarray, objects: KittiObjects, calib: KittiCalib,
                 class_names: Sequence[str] = DEFAULT_CLASS_NAMES,
                 image_size: tuple[int, int] = KITTI_IMAGE_SIZE
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per-point labels of a scan from its 3D boxes.

    Args:
        cloud: (N,) structured scan with x, y, z (Velodyne frame).
        objects: the frame's annotations.
        calib: its calibration.
        class_names: the model's classes; index 0 is background.
        image_size: (width, height) of the camera image defining the field of view.

    Returns:
        labels (N,) uint8 (UNLABELLED outside the view, in ignore regions and for ignored
        types), instances (N,) int32 (-1 for none) and in_view (N,) bool.
    """
    xyz = np.stack([cloud['x'], cloud['y'], cloud['z']], axis=1).astype(np.float64)
    n = xyz.shape[0]
    in_view, pixels = camera_view(calib, xyz, image_size)
    labels = np.full(n, UNLABELLED, np.uint8)
    labels[in_view] = 0
    instances = np.full(n, -1, np.int32)
    view_index = np.flatnonzero(in_view)
    if len(objects) == 0:
        return labels, instances, in_view
    class_of_object = np.array([_class_index(t, class_names) for t in objects.types], np.int64)
    dont_care = objects.types == 'DontCare'
    if dont_care.any():
        left, top, right, bottom = (objects.bbox[dont_care, i] for i in range(4))
        u, v = pixels[view_index, 0, None], pixels[view_index, 1, None]
        in_region = ((u >= left) & (u <= right) & (v >= top) & (v <= bottom)).any(axis=1)
        labels[view_index[in_region]] = UNLABELLED
    # Only the camera's view counts: a box reaching out of it labels only its points inside.
    inside = points_in_boxes(calib.velo_to_rect(xyz), objects)  # (N, M)
    held = inside.any(axis=1) & in_view
    first = np.argmax(inside, axis=1)
    instances[held] = first[held]
    object_class = class_of_object[first[held]]
    labels[held] = np.where(object_class >= 0, object_class, UNLABELLED).astype(np.uint8)
    return labels, instances, in_view


def _class_index(kitti_type: str, class_names: Sequence[str]) -> int:
    """Index of a KITTI type's class in ``class_names``; -1 for an ignored type."""
    name = KITTI_TYPE_TO_CLASS.get(kitti_type)
    if name is None or name not in class_names:
        return -1
    return list(class_names).index(name)


def rings_from_scan_order(xyz: np.ndarray, layers: int = 64) -> np.ndarray:
    """True ring of each point of a KITTI/Velodyne scan from the point order; (N, 3) -> (N,).

    KITTI stores a sweep laser by laser, top laser first; each laser's points run with rising
    azimuth from 0 (straight ahead) round to the next 0, wrapping once at +-180 degrees (or, for
    a forward crop, jumping back from the right edge to the left one). A new laser therefore
    starts where the azimuth passes from negative to non-negative after a wrap. Points whose
    count of such starts is out of [0, layers) (a scan that does not follow the pattern) get -1.
    Ring 0 is the lowest laser (the sensor model's order), so the k-th laser from the top is
    ring ``layers - 1 - k``.
    """
    n = xyz.shape[0]
    if n == 0:
        return np.zeros(0, np.int64)
    azimuth = np.arctan2(xyz[:, 1], xyz[:, 0]).astype(np.float64)
    # A wrap: +180 -> -180, or a crop's right edge -> its left one (not a stray point).
    wrap = (azimuth[:-1] > 0.3) & (azimuth[1:] < -0.3)
    after_wrap = np.concatenate([[0], np.cumsum(wrap)])
    # A laser starts where the azimuth steps up across 0 (by < 1 rad) after a wrap.
    start = np.zeros(n, bool)
    start[1:] = ((azimuth[:-1] < 0) & (azimuth[1:] >= 0) & (np.diff(azimuth) < 1.0)
                 & (after_wrap[1:] > 0))
    # One start per wrap at most: keep the first non-negative crossing after each wrap.
    start_index = np.flatnonzero(start)
    if start_index.size:
        wrap_of_start = after_wrap[start_index]
        first = np.concatenate([[True], wrap_of_start[1:] != wrap_of_start[:-1]])
        start[:] = False
        start[start_index[first]] = True
    laser = np.cumsum(start)
    ring = layers - 1 - laser
    ring[(ring < 0) | (ring >= layers)] = -1
    return ring.astype(np.int64)


def with_scan_order_rings(cloud: np.ndarray, layers: int) -> np.ndarray:
    """A KITTI scan (N,) with x, y, z, intensity -> the same points with a ``ring`` field: the
    laser from the scan order, or where the order does not give every point a laser (a
    shuffled cloud), from KITTI's measured lasers and offsets for a 64-layer sensor; the cloud
    unchanged otherwise (the encoder then derives rings from the nominal elevations)."""
    from volmap_ros.fusion import rings_from_elevation_and_offsets
    from volmap_ros.sim.lidar import KITTI_VERTICAL_ANGLES_DEG, KITTI_VERTICAL_OFFSETS_M
    xyz = np.stack([cloud['x'], cloud['y'], cloud['z']], axis=1)
    ring = rings_from_scan_order(xyz, layers)
    if ring.size and ring.min() < 0:
        if layers != len(KITTI_VERTICAL_ANGLES_DEG):
            return cloud
        ring = rings_from_elevation_and_offsets(xyz, KITTI_VERTICAL_ANGLES_DEG,
                                                KITTI_VERTICAL_OFFSETS_M)
    out = np.empty(cloud.shape[0], [(n, cloud.dtype[n]) for n in cloud.dtype.names]
                   + [('ring', '<u2')])
    for name in cloud.dtype.names:
        out[name] = cloud[name]
    out['ring'] = ring
    return out


class KittiObjectDataset:
    """A KITTI object benchmark split folder (``training/``) with velodyne, label_2 and calib.

    Frames are indexed by the stems of ``velodyne/*.bin`` that have a label and a calibration.
    """

    def __init__(self, root: str | os.PathLike, class_names: Sequence[str] = DEFAULT_CLASS_NAMES,
                 frame_ids: Sequence[str] | None = None) -> None:
        root = Path(root)
        if (root / 'training' / 'velodyne').is_dir() and not (root / 'velodyne').is_dir():
            root = root / 'training'
        for sub in ('velodyne', 'label_2', 'calib'):
            if not (root / sub).is_dir():
                raise KittiFormatError(f'{root} is not a KITTI object folder: no {sub}/')
        self.root = root
        self.class_names = tuple(class_names)
        available = sorted(p.stem for p in (root / 'velodyne').glob('*.bin')
                           if (root / 'label_2' / f'{p.stem}.txt').is_file()
                           and (root / 'calib' / f'{p.stem}.txt').is_file())
        if frame_ids is not None:
            missing = sorted(set(frame_ids) - set(available))
            if missing:
                raise KittiFormatError(f'{root}: frame {missing[0]} has no scan, label or calib')
            available = list(frame_ids)
        self.frame_ids = available

    def __len__(self) -> int:
        return len(self.frame_ids)

    def image_size(self, frame_id: str) -> tuple[int, int]:
        """(width, height) of the frame's image_2 picture if present, else KITTI_IMAGE_SIZE."""
        image = self.root / 'image_2' / f'{frame_id}.png'
        if image.is_file():
            from PIL import Image
            with Image.open(image) as picture:
                return picture.size
        return KITTI_IMAGE_SIZE

    def __getitem__(self, index: int) -> KittiFrame:
        frame_id = self.frame_ids[index]
        cloud = read_velodyne(self.root / 'velodyne' / f'{frame_id}.bin')
        objects = read_objects(self.root / 'label_2' / f'{frame_id}.txt')
        calib = read_calib(self.root / 'calib' / f'{frame_id}.txt')
        labels, instances, in_view = label_points(cloud, objects, calib, self.class_names,
                                                  self.image_size(frame_id))
        corners = box_corners_rect(objects)
        boxes = calib.rect_to_velo(corners.reshape(-1, 3)).reshape(-1, 8, 3)
        boxes[objects.types == 'DontCare'] = np.nan
        return KittiFrame(frame_id, cloud, labels, instances, in_view, objects, boxes)


class KittiFrames:
    """A KITTI object folder through the rig's single sensor (the ``kitti`` preset)."""

    def __init__(self, config: VolMapConfig, root: str | os.PathLike,
                 frame_ids: Sequence[str] | None = None, scan_order_rings: bool = False) -> None:
        self.config = config
        self.dataset = KittiObjectDataset(root, config.class_names, frame_ids)
        self.scan_order_rings = scan_order_rings

    def __len__(self) -> int:
        return len(self.dataset)

    def __iter__(self) -> Iterator[LabelledFrame]:
        sensor = self.config.sensors[0].name
        for index in range(len(self.dataset)):
            frame = self.dataset[index]
            cloud = (with_scan_order_rings(frame.cloud, self.config.sensors[0].layers)
                     if self.scan_order_rings else frame.cloud)
            yield frame_from_clouds(self.config, {sensor: cloud}, {sensor: frame.labels},
                                    f'kitti:{frame.frame_id}')
