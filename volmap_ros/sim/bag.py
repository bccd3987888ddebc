"""The simulator's bag layout: writing simulated drives and reading them back as frames.

Layout of a simulated bag (all stamps in ns; the log time of every message is its header stamp):

* ``<sensor topic>`` (``/lidar/s1/points`` ...): ``sensor_msgs/msg/PointCloud2`` in the sensor's
  frame (``lidar_s1``), stamped frame stamp + the sensor's ``stamp_offset``; height 1, fields
  x, y, z, intensity (float32), ring (uint16), time (float32, seconds after the stamp), packed
  (point_step 22), little endian, dense.
* ``/volmap/ground_truth/<sensor name>``: ``sensor_msgs/msg/PointCloud2`` with fields label
  (uint8, class index into ``class_names``) and instance (uint16, 0 = none), point_step 3, with
  the same header (stamp and frame_id), height and width as the sensor's cloud: point i of the
  ground truth belongs to point i of the cloud.
* ``/volmap/ground_truth/boxes``: ``visualization_msgs/msg/MarkerArray`` in base_link at the frame
  stamp: a DELETEALL marker, then one CUBE per object (ns = class name, id = instance id, pose =
  box centre and yaw, scale = length, width, height).
* ``/tf_static``: ``tf2_msgs/msg/TFMessage`` with base_link -> every sensor frame, written once,
  recorded with a transient-local, reliable, keep-last-1 offered QoS so ``ros2 bag play`` latches
  it; ``/tf``: odom -> base_link (the simulated ego pose) at every frame stamp.

Reading groups the sensor clouds into cycles with the node's own rule
(:class:`volmap_ros.sync.StreamGrouper` on the bag's log time), so training and evaluation see the
cycles that the segmenter and ``volmap segment-bag`` see.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
import os
from typing import Any, Iterable, Iterator, Sequence

import numpy as np

from volmap_ros.bagio import (bag_topics, iter_messages, LATCHED_QOS, make_header, open_writer,
                              POINTCLOUD2, qos, ReadStatus, typestore)
from volmap_ros.config import VolMapConfig
from volmap_ros.fusion import quaternion_from_rpy
from volmap_ros.mcap_check import BagFormatError
from volmap_ros.pointcloud import CloudFormatError, read_points, rosbags_cloud
from volmap_ros.sim.frames import BOX_DTYPE, GT_DTYPE, SensorScan, SimFrame
from volmap_ros.stamps import seconds_to_ns, stamp_to_ns
from volmap_ros.sync import CloudGrouper, Group, StreamGrouper
from volmap_ros.viz import class_rgb_float

GROUND_TRUTH_PREFIX = '/volmap/ground_truth/'
BOXES_TOPIC = GROUND_TRUTH_PREFIX + 'boxes'
TF_TOPIC = '/tf'
TF_STATIC_TOPIC = '/tf_static'
WORLD_FRAME = 'odom'
MARKER_ARRAY = 'visualization_msgs/msg/MarkerArray'
TF_MESSAGE = 'tf2_msgs/msg/TFMessage'


def ground_truth_topic(sensor_name: str) -> str:
    """The per-point ground-truth topic of a sensor."""
    return GROUND_TRUTH_PREFIX + sensor_name


# --------------------------------------------------------------------------- writing

def cloud_message(points: np.ndarray, stamp: int, frame_id: str) -> Any:
    """A rosbags PointCloud2 of (N,) structured points."""
    return rosbags_cloud(points, make_header(stamp, frame_id), typestore())


def ground_truth_message(labels: np.ndarray, instances: np.ndarray, stamp: int,
                         frame_id: str) -> Any:
    """The ground-truth PointCloud2 (label uint8, instance uint16) of a cloud."""
    gt = np.empty(labels.shape[0], GT_DTYPE)
    gt['label'] = labels
    gt['instance'] = instances
    return rosbags_cloud(gt, make_header(stamp, frame_id), typestore())


def _quaternion(roll: float, pitch: float, yaw: float) -> Any:
    x, y, z, w = quaternion_from_rpy(roll, pitch, yaw)
    return typestore().types['geometry_msgs/msg/Quaternion'](x=x, y=y, z=z, w=w)


def boxes_message(boxes: np.ndarray, stamp: int, frame_id: str,
                  class_names: Sequence[str]) -> Any:
    """MarkerArray of (M,) BOX_DTYPE boxes: DELETEALL, then one CUBE per box."""
    types = typestore().types
    marker_cls = types['visualization_msgs/msg/Marker']
    header = make_header(stamp, frame_id)
    vector3 = types['geometry_msgs/msg/Vector3']
    point = types['geometry_msgs/msg/Point']
    color_cls = types['std_msgs/msg/ColorRGBA']
    colours = class_rgb_float(class_names)
    duration = types['builtin_interfaces/msg/Duration']
    texture = types['sensor_msgs/msg/CompressedImage'](
        header=make_header(0, ''), format='', data=np.zeros(0, np.uint8))
    mesh = types['visualization_msgs/msg/MeshFile'](filename='', data=np.zeros(0, np.uint8))

    def marker(ns: str, ident: int, action: int, pose: Any, scale: Any, color: Any) -> Any:
        return marker_cls(header=header, ns=ns, id=ident, type=marker_cls.CUBE, action=action,
                          pose=pose, scale=scale, color=color,
                          lifetime=duration(sec=0, nanosec=0), frame_locked=False, points=[],
                          colors=[], texture_resource='', texture=texture, uv_coordinates=[],
                          text='', mesh_resource='', mesh_file=mesh,
                          mesh_use_embedded_materials=False)

    pose_cls = types['geometry_msgs/msg/Pose']
    identity = pose_cls(position=point(x=0.0, y=0.0, z=0.0), orientation=_quaternion(0, 0, 0))
    markers = [marker('', 0, marker_cls.DELETEALL, identity, vector3(x=0.0, y=0.0, z=0.0),
                      color_cls(r=0.0, g=0.0, b=0.0, a=0.0))]
    for box in boxes:   # one marker per object: a few dozen per frame
        class_id = int(box['class_id'])
        r, g, b = (float(v) for v in colours[class_id])
        cx, cy, cz = (float(v) for v in box['center'])
        length, width, height = (float(v) for v in box['size'])
        pose = pose_cls(position=point(x=cx, y=cy, z=cz),
                        orientation=_quaternion(0.0, 0.0, float(box['yaw'])))
        markers.append(marker(class_names[class_id], int(box['instance']), marker_cls.ADD, pose,
                              vector3(x=length, y=width, z=height),
                              color_cls(r=r, g=g, b=b, a=0.5)))
    return types['visualization_msgs/msg/MarkerArray'](markers=markers)


def boxes_from_markers(msg: Any, class_names: Sequence[str]) -> np.ndarray:
    """(M,) BOX_DTYPE from a boxes MarkerArray (ADD cubes only; ns must be a class name)."""
    cubes = [m for m in msg.markers if m.action == 0 and m.type == 1]
    boxes = np.zeros(len(cubes), BOX_DTYPE)
    for i, m in enumerate(cubes):   # a few dozen objects
        if m.ns not in class_names:
            raise BagFormatError(f'box marker ns {m.ns!r} is not a class name {list(class_names)}')
        q = m.pose.orientation
        boxes[i] = (class_names.index(m.ns), m.id,
                    (m.pose.position.x, m.pose.position.y, m.pose.position.z),
                    (m.scale.x, m.scale.y, m.scale.z),
                    math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z)))
    return boxes


def _transform(parent: str, child: str, stamp: int, matrix: np.ndarray | None = None,
               translation: Sequence[float] = (0, 0, 0), rpy: Sequence[float] = (0, 0, 0)
               ) -> Any:
    types = typestore().types
    if matrix is not None:
        translation = matrix[:3, 3]
        rot = matrix[:3, :3]
        rpy = (math.atan2(rot[2, 1], rot[2, 2]), -math.asin(max(-1.0, min(1.0, rot[2, 0]))),
               math.atan2(rot[1, 0], rot[0, 0]))
    return types['geometry_msgs/msg/TransformStamped'](
        header=make_header(stamp, parent), child_frame_id=child,
        transform=types['geometry_msgs/msg/Transform'](
            translation=types['geometry_msgs/msg/Vector3'](
                x=float(translation[0]), y=float(translation[1]), z=float(translation[2])),
            rotation=_quaternion(*(float(a) for a in rpy))))


def tf_static_message(config: VolMapConfig, stamp: int) -> Any:
    """TFMessage with vehicle_frame -> every sensor frame (the rig's extrinsics)."""
    transforms = [_transform(config.vehicle_frame, s.frame_id, stamp, translation=s.translation,
                             rpy=np.deg2rad(s.rotation_rpy_deg)) for s in config.sensors]
    return typestore().types[TF_MESSAGE](transforms=transforms)


def odometry_tf_message(world_from_base: np.ndarray, stamp: int, vehicle_frame: str) -> Any:
    """TFMessage with odom -> vehicle_frame."""
    return typestore().types[TF_MESSAGE](
        transforms=[_transform(WORLD_FRAME, vehicle_frame, stamp, matrix=world_from_base)])


class SimBagWriter:
    """Writes simulator frames into a new bag in the layout of this module's docstring."""

    def __init__(self, path: str | os.PathLike, config: VolMapConfig, compress: bool = False,
                 ground_truth: bool = True, overwrite: bool = False) -> None:
        self.config = config
        self.ground_truth = ground_truth
        self.bag = open_writer(path, compress, overwrite)
        self._static_written = False
        for sensor in config.sensors:
            self.bag.add_topic(sensor.topic, POINTCLOUD2)
        if ground_truth:
            for sensor in config.sensors:
                self.bag.add_topic(ground_truth_topic(sensor.name), POINTCLOUD2)
            self.bag.add_topic(BOXES_TOPIC, MARKER_ARRAY)
        self.bag.add_topic(TF_STATIC_TOPIC, TF_MESSAGE, LATCHED_QOS)
        self.bag.add_topic(TF_TOPIC, TF_MESSAGE, qos(depth=100))
        self.frames = 0
        self.points = 0

    def write_frame(self, frame: SimFrame) -> None:
        bag = self.bag
        vehicle = self.config.vehicle_frame
        if not self._static_written:
            bag.write(TF_STATIC_TOPIC, frame.stamp_ns, tf_static_message(self.config,
                                                                         frame.stamp_ns))
            self._static_written = True
        bag.write(TF_TOPIC, frame.stamp_ns,
                  odometry_tf_message(frame.world_from_base, frame.stamp_ns, vehicle))
        if self.ground_truth:
            bag.write(BOXES_TOPIC, frame.stamp_ns, boxes_message(
                frame.boxes, frame.stamp_ns, vehicle, self.config.class_names))
        for sensor, scan in zip(self.config.sensors, frame.clouds):
            bag.write(sensor.topic, scan.stamp_ns,
                      cloud_message(scan.points, scan.stamp_ns, scan.frame_id))
            if self.ground_truth:
                if scan.labels is None or scan.instances is None:
                    raise BagFormatError(f'frame {frame.index} sensor {scan.sensor}: no ground '
                                         f'truth to record')
                bag.write(ground_truth_topic(sensor.name), scan.stamp_ns, ground_truth_message(
                    scan.labels, scan.instances, scan.stamp_ns, scan.frame_id))
            self.points += len(scan)
        self.frames += 1

    def close(self) -> None:
        self.bag.close()

    def __enter__(self) -> 'SimBagWriter':
        return self

    def __exit__(self, *exc: Any) -> None:
        self.bag.__exit__(*exc)  # a failed or interrupted recording leaves no bag


def write_sim_bag(path: str | os.PathLike, config: VolMapConfig, frames: Iterable[SimFrame],
                  compress: bool = False, ground_truth: bool = True) -> tuple[int, int]:
    """Record ``frames`` into a new bag; returns (frames, points) written."""
    with SimBagWriter(path, config, compress, ground_truth) as writer:
        for frame in frames:
            writer.write_frame(frame)
    return writer.frames, writer.points


# --------------------------------------------------------------------------- reading

@dataclass
class BagFrame:
    """The clouds of one rig cycle read back from a bag.

    Attributes:
        index: 0, 1, ... in the order the cycles ran.
        stamp_ns: the frame stamp: the earliest of its clouds' stamps minus each one's
            ``stamp_offset``.
        clouds: per sensor in rig order, its SensorScan (points decoded with
            :func:`volmap_ros.pointcloud.read_points`, labels and instances from the ground truth
            when the bag has it, else None), or None when the sensor has no cloud in the cycle.
        boxes: (M,) BOX_DTYPE ground-truth boxes at the frame stamp, None if absent.
    """

    index: int
    stamp_ns: int
    clouds: list[SensorScan | None]
    boxes: np.ndarray | None = None

    @property
    def num_points(self) -> int:
        return sum(len(c) for c in self.clouds if c is not None)


def read_frames(bag_path: str | os.PathLike, config: VolMapConfig, ground_truth: bool = True,
                salvage: bool = False, status: ReadStatus | None = None) -> Iterator[BagFrame]:
    """The bag's sensor clouds grouped into rig cycles, with their ground truth.

    The clouds are grouped as the segmenter groups them (``config.sync``, the bag's log time as
    the clock): the same cycles, in the same order, as ``volmap segment-bag`` labels. Ground
    truth (when ``ground_truth`` and present) is matched to its cloud by sensor and exact stamp;
    boxes by the frame stamp (within ``sync.tolerance``).

    With ``salvage`` a damaged bag gives the frames of what can still be read
    (:func:`volmap_ros.bagio.iter_messages`); ``status.damage`` then says what was lost.

    Raises:
        BagFormatError: the bag is unreadable or (without ``salvage``) damaged, none of the
            rig's sensor topics is in the bag, a cloud is malformed, or a ground-truth cloud
            does not have as many points as its sensor cloud.
    """
    topics = bag_topics(bag_path, salvage=salvage)
    sensor_of = {s.topic: s for s in config.sensors if s.topic in topics}
    if not sensor_of:
        raise BagFormatError(f'{bag_path}: none of the rig topics '
                             f'{[s.topic for s in config.sensors]} is in the bag')
    gt_of: dict[str, str] = {}
    wanted = list(sensor_of)
    if ground_truth:
        gt_of = {ground_truth_topic(s.name): s.name for s in config.sensors
                 if ground_truth_topic(s.name) in topics}
        wanted += list(gt_of)
        if BOXES_TOPIC in topics:
            wanted.append(BOXES_TOPIC)
    offsets = {s.name: seconds_to_ns(s.stamp_offset) for s in config.sensors}
    tolerance_ns = seconds_to_ns(config.sync.tolerance)
    max_age_ns = seconds_to_ns(config.sync.max_age)
    stream = StreamGrouper(CloudGrouper.from_config(config))
    truth: dict[tuple[str, int], np.ndarray] = {}
    boxes: dict[int, np.ndarray] = {}
    waiting: list[tuple[Group, int]] = []
    emitted = 0

    def emit(group: Group) -> BagFrame:
        nonlocal emitted
        clouds: list[SensorScan | None] = [None] * len(config.sensors)
        for index, sensor in enumerate(config.sensors):
            if sensor.name not in group.clouds:
                continue
            stamp, points = group.stamps_ns[sensor.name], group.clouds[sensor.name]
            gt = truth.pop((sensor.name, stamp), None)
            if gt is None and salvage and ground_truth_topic(sensor.name) in gt_of:
                continue  # its ground truth was lost with the damage: the cloud is unscorable
            labels = instances = None
            if gt is not None:
                if gt.shape[0] != points.shape[0]:
                    raise BagFormatError(f'{ground_truth_topic(sensor.name)} at {stamp}: '
                                         f'{gt.shape[0]} labels for {points.shape[0]} points')
                labels = np.ascontiguousarray(gt['label']).astype(np.uint8)
                instances = np.ascontiguousarray(gt['instance']).astype(np.uint16)
            clouds[index] = SensorScan(sensor.name, sensor.frame_id, stamp, points, labels,
                                       instances)
        key = min(stamp - offsets[name] for name, stamp in group.stamps_ns.items())
        near = [k for k in boxes if abs(k - key) <= tolerance_ns]
        frame_boxes = boxes.pop(min(near, key=lambda k: abs(k - key))) if near else None
        for old in [k for k in truth if k[1] < key - max_age_ns]:
            del truth[old]
        for old in [k for k in boxes if k < key - max_age_ns]:
            del boxes[old]
        frame = BagFrame(emitted, key, clouds, frame_boxes)
        emitted += 1
        return frame

    for message in iter_messages(bag_path, wanted, salvage=salvage, status=status):
        # A ground-truth cloud is logged at its sensor cloud's stamp, right after it: a cycle
        # that ran at log time t has all its ground truth once the log time passes t.
        while waiting and waiting[0][1] < message.log_time_ns:
            yield emit(waiting.pop(0)[0])
        topic = message.topic
        if topic == BOXES_TOPIC:
            markers = message.msg.markers
            stamp = stamp_to_ns(markers[0].header.stamp) if markers else message.log_time_ns
            boxes[stamp] = boxes_from_markers(message.msg, config.class_names)
        elif topic in gt_of:
            try:
                gt = read_points(message.msg, require_xyz=False)
            except CloudFormatError as error:
                raise BagFormatError(f'{topic} at {message.log_time_ns}: {error}') from None
            if gt.dtype.names is None or not {'label', 'instance'} <= set(gt.dtype.names):
                raise BagFormatError(f'{topic}: expected fields label and instance, got '
                                     f'{gt.dtype.names}')
            truth[(gt_of[topic], stamp_to_ns(message.msg.header.stamp))] = gt
        else:
            sensor = sensor_of[topic]
            stamp = stamp_to_ns(message.msg.header.stamp)
            try:
                points = read_points(message.msg)
            except CloudFormatError as error:
                raise BagFormatError(f'{topic} at {stamp}: {error}') from None
            waiting.extend(stream.add(sensor.name, stamp, points, message.log_time_ns))
    waiting.extend(stream.finish())
    for group, _ in waiting:
        yield emit(group)
