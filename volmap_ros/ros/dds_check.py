"""How many large clouds DDS delivers on this host: a sender and a receiver of PointCloud2.

``python -m volmap_ros.ros.dds_check receive --seconds S`` counts the clouds of ``--topic``
(default QoS of the segmenter: ``sensor_data``, best effort, depth 5) and the samples the
middleware reports lost (``message_lost``), then prints one JSON line. ``... send --points N
--rate HZ --seconds S`` publishes HDL-64E-like clouds (x, y, z, intensity, ring, time: 22 bytes
a point) best effort, stamped so the receiver can tell which ones it missed. Used by the DDS
delivery test and ``volmap soak``; the Fast DDS profile in ``config/fastdds_large_clouds.xml``
is what makes large clouds arrive (see docs/node.md, Large clouds over DDS).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from typing import Sequence

import numpy as np
import rclpy
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.executors import ExternalShutdownException
from rclpy.qos import HistoryPolicy, qos_profile_sensor_data, QoSProfile
from sensor_msgs.msg import PointCloud2
from std_msgs.msg import Header

from volmap_ros.arrivals import MiddlewareLoss
from volmap_ros.pointcloud import rclpy_cloud
from volmap_ros.stamps import ns_to_sec_nanosec, stamp_to_ns

CLOUD_DTYPE = np.dtype([('x', '<f4'), ('y', '<f4'), ('z', '<f4'), ('intensity', '<f4'),
                        ('ring', '<u2'), ('time', '<f4')])
"""The simulator's sensor cloud layout (point_step 22)."""
TOPIC = '/volmap/dds_check/points'


def input_qos(depth: int = 5) -> QoSProfile:
    """The segmenter's default input QoS (``qos.profile: sensor_data``, ``qos.depth: 5``)."""
    return QoSProfile(depth=depth, reliability=qos_profile_sensor_data.reliability,
                      durability=qos_profile_sensor_data.durability,
                      history=HistoryPolicy.KEEP_LAST)


def make_cloud(points: int, seed: int = 0) -> np.ndarray:
    """(points,) CLOUD_DTYPE of random returns (the payload size is what matters here)."""
    rng = np.random.default_rng(seed)
    cloud = np.zeros(points, CLOUD_DTYPE)
    for axis in ('x', 'y', 'z', 'intensity', 'time'):
        cloud[axis] = rng.uniform(-50.0, 50.0, points)
    cloud['ring'] = rng.integers(0, 64, points)
    return cloud


def receive(topic: str, seconds: float, depth: int) -> dict[str, int | float]:
    """Count the clouds of ``topic`` for ``seconds`` after the first one."""
    node = rclpy.create_node('volmap_dds_check_receiver')
    stamps: list[int] = []
    lost = [0]
    loss = MiddlewareLoss(['topic'])

    def on_cloud(msg: PointCloud2) -> None:
        stamps.append(stamp_to_ns(msg.header.stamp))

    def on_lost(info: object) -> None:
        lost[0] += loss.add('topic', getattr(info, 'total_count', None),
                            getattr(info, 'total_count_change', None))

    node.create_subscription(PointCloud2, topic, on_cloud, input_qos(depth),
                             event_callbacks=SubscriptionEventCallbacks(message_lost=on_lost))
    print(json.dumps({'ready': True}), flush=True)
    end = None
    deadline = time.monotonic() + seconds + 60.0
    while time.monotonic() < (end or deadline):
        rclpy.spin_once(node, timeout_sec=0.05)
        if stamps and end is None:
            end = time.monotonic() + seconds
    node.destroy_node()
    return {'received': len(stamps), 'dds_lost': lost[0],
            'first_stamp_ns': stamps[0] if stamps else 0,
            'last_stamp_ns': stamps[-1] if stamps else 0}


def send(topic: str, points: int, rate: float, seconds: float, wait: float) -> dict[str, int]:
    """Publish ``rate * seconds`` clouds of ``points`` points, best effort, once a reader
    matched (or after ``wait`` seconds)."""
    node = rclpy.create_node('volmap_dds_check_sender')
    publisher = node.create_publisher(PointCloud2, topic, input_qos())
    cloud = make_cloud(points)
    start = time.monotonic()
    while publisher.get_subscription_count() == 0 and time.monotonic() - start < wait:
        rclpy.spin_once(node, timeout_sec=0.05)
    time.sleep(0.5)  # let discovery settle on both ends
    count = int(round(rate * seconds))
    period = 1.0 / rate
    begin = time.monotonic()
    for index in range(count):
        stamp = time.time_ns()
        header = Header(frame_id='velodyne')
        header.stamp.sec, header.stamp.nanosec = ns_to_sec_nanosec(stamp)
        publisher.publish(rclpy_cloud(cloud, header, is_dense=True))
        delay = begin + (index + 1) * period - time.monotonic()
        if delay > 0:
            time.sleep(delay)
    time.sleep(0.5)
    node.destroy_node()
    return {'sent': count, 'points': points, 'bytes': points * CLOUD_DTYPE.itemsize}


def main(args: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog='dds_check', description=__doc__.splitlines()[0])
    parser.add_argument('role', choices=('send', 'receive'))
    parser.add_argument('--topic', default=TOPIC)
    parser.add_argument('--points', type=int, default=120_000)
    parser.add_argument('--rate', type=float, default=10.0)
    parser.add_argument('--seconds', type=float, default=5.0)
    parser.add_argument('--depth', type=int, default=5)
    parser.add_argument('--wait', type=float, default=30.0,
                        help='send: seconds to wait for a receiver')
    options = parser.parse_args(list(sys.argv[1:] if args is None else args))
    if options.points < 1 or options.rate <= 0 or options.seconds <= 0:
        print('dds_check: --points, --rate and --seconds must be > 0', file=sys.stderr)
        return 2
    rclpy.init()
    try:
        if options.role == 'send':
            result = send(options.topic, options.points, options.rate, options.seconds,
                          options.wait)
        else:
            result = receive(options.topic, options.seconds + 1.0 / options.rate,
                             options.depth)
    except (KeyboardInterrupt, ExternalShutdownException):
        return 130
    finally:
        rclpy.try_shutdown()
    print(json.dumps(result), flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
