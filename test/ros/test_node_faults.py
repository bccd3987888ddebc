"""Fault tests of the segmenter over real DDS: the node runs as a subprocess, this process feeds it
hand-made clouds and checks /volmap/labels and /diagnostics.

One segmenter serves the module; every test uses newer stamps than the one before, and checks
that the cycle after its fault is correct point for point against the pipeline run here.
"""

from __future__ import annotations

import array
import itertools
from pathlib import Path
import time
from typing import Any

import numpy as np
import pytest

from helpers import make_pipeline, NodeProcess, RosProbe, segmenter_command
from volmap_ros.config import load_preset
from volmap_ros.pipeline import OUTPUT_DTYPE
from volmap_ros.pointcloud import read_points
from volmap_ros.stamps import NS_PER_S

pytestmark = [pytest.mark.ros, pytest.mark.slow]

CONFIG = load_preset('cocoon')
TIMEOUT_S = 0.25
FRAME_NS = 100_000_000
CLOUD_DTYPE = np.dtype([('x', '<f4'), ('y', '<f4'), ('z', '<f4'), ('intensity', '<f4'),
                        ('ring', '<u2')])
_frames = itertools.count()


def sensor_cloud(rng: np.random.Generator, n: int = 1500) -> np.ndarray:
    """(n,) CLOUD_DTYPE points around a sensor, most inside the ROI."""
    cloud = np.zeros(n, CLOUD_DTYPE)
    cloud['x'] = rng.uniform(0.5, 25.0, n)
    cloud['y'] = rng.uniform(-12.0, 12.0, n)
    cloud['z'] = rng.uniform(-0.5, 1.5, n)
    cloud['intensity'] = rng.uniform(0.0, 1.0, n)
    cloud['ring'] = rng.integers(0, 4, n)
    return cloud


class Harness:
    """Publishers for the rig's topics and collectors of the segmenter's outputs."""

    def __init__(self, probe: RosProbe, process: NodeProcess, weights: Path) -> None:
        from diagnostic_msgs.msg import DiagnosticArray
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        from sensor_msgs.msg import PointCloud2

        self.probe = probe
        self.process = process
        qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
        node = probe.node
        self.pubs = {s.name: node.create_publisher(PointCloud2, s.topic, qos)
                     for s in CONFIG.sensors}
        self.labels: list[Any] = []
        self.diagnostics: list[Any] = []
        self.subs = [node.create_subscription(PointCloud2, '/volmap/labels', self.labels.append,
                                              qos),
                     node.create_subscription(DiagnosticArray, '/diagnostics',
                                              self.diagnostics.append, 50)]
        self.pipeline = make_pipeline(weights)
        self.rng = np.random.default_rng(5)
        probe.spin_until(lambda: all(p.get_subscription_count() for p in self.pubs.values())
                         and node.count_publishers('/volmap/labels') > 0,
                         60.0, 'the segmenter to subscribe', [process])
        probe.spin_for(0.3)  # both ends of every pair have matched by now

    def close(self) -> None:
        for entity in [*self.pubs.values()]:
            self.probe.node.destroy_publisher(entity)
        for sub in self.subs:
            self.probe.node.destroy_subscription(sub)

    # ------------------------------------------------------------------ input

    @staticmethod
    def next_stamp() -> int:
        return 2_000 * NS_PER_S + next(_frames) * FRAME_NS

    def message(self, name: str, cloud: np.ndarray, stamp_ns: int, frame_id: str | None = None
                ) -> Any:
        from std_msgs.msg import Header

        from volmap_ros.pointcloud import rclpy_cloud
        from volmap_ros.ros.segmenter import ros_time

        sensor = CONFIG.sensor(name)
        offset = int(sensor.stamp_offset * NS_PER_S)
        header = Header(stamp=ros_time(stamp_ns + offset), frame_id=frame_id or sensor.frame_id)
        return rclpy_cloud(cloud, header)

    def publish(self, name: str, msg: Any) -> None:
        self.pubs[name].publish(msg)

    def frame(self, stamp_ns: int, skip: tuple[str, ...] = ()) -> dict[str, np.ndarray]:
        """Publish a normal frame (clouds of every sensor not in ``skip``); returns the clouds."""
        clouds = {name: sensor_cloud(self.rng) for name in CONFIG.sensor_names
                  if name not in skip}
        for name, cloud in clouds.items():
            self.publish(name, self.message(name, cloud, stamp_ns))
        return clouds

    # ------------------------------------------------------------------ output

    @staticmethod
    def output_stamp(stamp_ns: int, present: Any) -> int:
        """The output stamp of a frame: the earliest header stamp of the ``present`` sensors."""
        return stamp_ns + min(int(CONFIG.sensor(n).stamp_offset * NS_PER_S) for n in present)

    def wait_output(self, stamp_ns: int, timeout: float = 20.0, present: Any = None) -> Any:
        """The /volmap/labels message of the frame at ``stamp_ns`` with ``present`` sensors."""
        if present is not None:
            stamp_ns = self.output_stamp(stamp_ns, present)

        def find() -> Any:
            for msg in self.labels:
                if msg.header.stamp.sec * NS_PER_S + msg.header.stamp.nanosec == stamp_ns:
                    return msg
            return None

        self.probe.spin_until(lambda: find() is not None, timeout,
                              f'labels stamped {stamp_ns / NS_PER_S:.3f}', [self.process])
        return find()

    def wait_diagnostic(self, stamp_ns: int, timeout: float = 10.0, present: Any = None
                        ) -> tuple[int, str, dict]:
        """(level, message, values) of the cycle status of the frame's output."""
        if present is not None:
            stamp_ns = self.output_stamp(stamp_ns, present)
        wanted = f'{stamp_ns / NS_PER_S:.9f}'

        def find() -> Any:
            for array_msg in self.diagnostics:
                for status in array_msg.status:
                    values = {kv.key: kv.value for kv in status.values}
                    if values.get('stamp') == wanted:
                        return status.level[0], status.message, values
            return None

        self.probe.spin_until(lambda: find() is not None, timeout,
                              f'diagnostics of {wanted}', [self.process])
        return find()

    def check_labels(self, msg: Any, clouds: dict[str, np.ndarray | None]) -> None:
        """The published cloud equals the pipeline's output for ``clouds``, point for point."""
        assert msg.header.frame_id == 'base_link'
        assert [f.name for f in msg.fields] == list(OUTPUT_DTYPE.names)
        got = read_points(msg)
        expected = self.pipeline.segment_arrays(clouds)
        assert len(got) == len(expected.points)
        np.testing.assert_array_equal(got['label'], expected.labels)
        np.testing.assert_allclose(got['confidence'], expected.confidence, rtol=1e-5, atol=1e-6)
        np.testing.assert_array_equal(got['sensor'], expected.points.sensor)
        np.testing.assert_allclose(np.stack([got['x'], got['y'], got['z']], 1),
                                   expected.points.xyz, atol=1e-5)

    def normal_cycle(self) -> dict[str, str]:
        """A full frame after a fault: published, complete and correct; its diagnostics."""
        stamp = self.next_stamp()
        clouds = self.frame(stamp)
        self.check_labels(self.wait_output(stamp), clouds)
        level, message, values = self.wait_diagnostic(stamp)
        assert level == 0 or 'slow' in message, message
        assert values['missing_sensors'] == ''
        return values


@pytest.fixture(scope='module')
def harness(tmp_path_factory: pytest.TempPathFactory, weights_path: Path,
            ros_probe: RosProbe) -> Harness:
    log = tmp_path_factory.mktemp('faults') / 'segmenter.log'
    process = NodeProcess(segmenter_command(weights_path, 'qos.profile:=reliable',
                                            f'sync.timeout:={TIMEOUT_S}'), log)
    try:
        harness = Harness(ros_probe, process, weights_path)
        yield harness
        harness.close()
        assert process.alive(), process.log()
    finally:
        status = process.stop()
    assert status == 0, f'segmenter exit status {status}:\n{process.log()}'


def test_normal_frames_are_labelled_like_the_pipeline(harness: Harness) -> None:
    for _ in range(2):
        harness.normal_cycle()


def test_silent_sensor_gives_partial_output_and_warns(harness: Harness) -> None:
    for _ in range(2):
        stamp = harness.next_stamp()
        clouds = harness.frame(stamp, skip=('S3',))
        harness.check_labels(harness.wait_output(stamp), clouds)
        level, message, values = harness.wait_diagnostic(stamp)
        assert level == 1 and 'missing S3' in message
        assert values['missing_sensors'] == 'S3'
        assert values['trigger'] == 'timeout'
        assert float(values['latency_ms']) >= TIMEOUT_S * 1000 * 0.9
    harness.normal_cycle()


def test_late_sensor_within_timeout_joins_its_cycle(harness: Harness) -> None:
    stamp = harness.next_stamp()
    clouds = harness.frame(stamp, skip=('S5',))
    harness.probe.spin_for(TIMEOUT_S / 3)
    clouds['S5'] = sensor_cloud(harness.rng)
    harness.publish('S5', harness.message('S5', clouds['S5'], stamp))
    harness.check_labels(harness.wait_output(stamp), clouds)
    assert harness.wait_diagnostic(stamp)[2]['missing_sensors'] == ''


def test_sensor_later_than_the_timeout_is_dropped(harness: Harness) -> None:
    stamp = harness.next_stamp()
    clouds = harness.frame(stamp, skip=('S5',))
    harness.check_labels(harness.wait_output(stamp), clouds)
    before = int(harness.wait_diagnostic(stamp)[2]['dropped_late'])
    harness.publish('S5', harness.message('S5', sensor_cloud(harness.rng), stamp))
    harness.normal_cycle()
    stamp = harness.next_stamp()
    clouds = harness.frame(stamp)
    harness.check_labels(harness.wait_output(stamp), clouds)
    assert int(harness.wait_diagnostic(stamp)[2]['dropped_late']) == before + 1
    assert '/lidar/s5/points: cloud dropped (late: its cycle ran already' in (
        harness.process.log(200_000))
    assert sum(1 for m in harness.labels if m.header.stamp.sec * NS_PER_S
               + m.header.stamp.nanosec == stamp) == 1


def test_malformed_clouds_are_dropped(harness: Harness) -> None:
    stamp = harness.next_stamp()
    clouds = harness.frame(stamp, skip=('S2', 'S4'))
    truncated = harness.message('S2', sensor_cloud(harness.rng), stamp)
    truncated.data = array.array('B', bytes(truncated.data)[:-7])
    harness.publish('S2', truncated)
    no_xyz = harness.message('S4', np.zeros(10, [('a', '<f4'), ('b', '<f4')]), stamp)
    harness.publish('S4', no_xyz)
    harness.check_labels(harness.wait_output(stamp), clouds)
    level, message, values = harness.wait_diagnostic(stamp)
    assert values['missing_sensors'] == 'S2,S4' and level == 1
    assert int(values['invalid_cloud']) >= 2
    harness.normal_cycle()
    log = harness.process.log(200_000)
    assert '/lidar/s2/points: malformed cloud: data has' in log
    assert '/lidar/s4/points: malformed cloud' in log


def test_wrong_frame_id_is_dropped(harness: Harness) -> None:
    stamp = harness.next_stamp()
    clouds = harness.frame(stamp, skip=('S1',))
    harness.publish('S1', harness.message('S1', sensor_cloud(harness.rng), stamp,
                                          frame_id='lidar_s5'))
    harness.check_labels(harness.wait_output(stamp, present=clouds), clouds)
    level, message, values = harness.wait_diagnostic(stamp, present=clouds)
    assert values['missing_sensors'] == 'S1'
    assert values['stamp'] == f'{(stamp + 4_000_000) / NS_PER_S:.9f}'  # the earliest: S2's
    harness.normal_cycle()
    assert "/lidar/s1/points: cloud in frame 'lidar_s5', expected 'lidar_s1'" in (
        harness.process.log(200_000))


def test_nan_and_inf_points_are_filtered(harness: Harness) -> None:
    stamp = harness.next_stamp()
    clouds = harness.frame(stamp, skip=('S1',))
    bad = sensor_cloud(harness.rng)
    bad['x'][:20] = np.nan
    bad['y'][20:25] = np.inf
    bad['z'][25:27] = -np.inf
    harness.publish('S1', harness.message('S1', bad, stamp))
    clouds['S1'] = bad
    msg = harness.wait_output(stamp)
    assert len(read_points(msg)) == 5 * 1500 - 27
    harness.check_labels(msg, clouds)  # the pipeline filters the same points
    values = harness.wait_diagnostic(stamp)[2]
    assert values['missing_sensors'] == '' and int(values['nonfinite_points']) >= 27
    harness.normal_cycle()


def test_empty_cloud_is_a_present_sensor_without_points(harness: Harness) -> None:
    stamp = harness.next_stamp()
    clouds = harness.frame(stamp, skip=('S4',))
    clouds['S4'] = np.zeros(0, CLOUD_DTYPE)
    harness.publish('S4', harness.message('S4', clouds['S4'], stamp))
    harness.check_labels(harness.wait_output(stamp), clouds)
    values = harness.wait_diagnostic(stamp)[2]
    assert values['trigger'] == 'complete' and int(values['empty_cloud']) >= 1
    harness.normal_cycle()


def test_cloud_of_millions_of_points_is_dropped(harness: Harness) -> None:
    from volmap_ros.arrivals import MAX_CLOUD_POINTS

    stamp = harness.next_stamp()
    clouds = harness.frame(stamp, skip=('S3',))
    huge = np.zeros(MAX_CLOUD_POINTS + 1, [('x', '<f4'), ('y', '<f4'), ('z', '<f4')])
    huge['x'] = 5.0
    start = time.monotonic()
    harness.publish('S3', harness.message('S3', huge, stamp))
    harness.check_labels(harness.wait_output(stamp, timeout=40.0), clouds)
    assert harness.wait_diagnostic(stamp)[2]['missing_sensors'] == 'S3'
    warning = f'/lidar/s3/points: cloud of {MAX_CLOUD_POINTS + 1} points exceeds'
    harness.probe.spin_until(lambda: warning in harness.process.log(200_000), 30.0,
                             'the too-large warning', [harness.process])
    print(f'huge cloud dropped {time.monotonic() - start:.2f} s after publishing')
    assert int(harness.normal_cycle()['too_large']) == 1


def test_stamps_jumping_back_reset_instead_of_wedging(harness: Harness) -> None:
    harness.normal_cycle()
    back = harness.next_stamp() - 50 * NS_PER_S
    for k in range(3):
        stamp = back + k * FRAME_NS
        clouds = harness.frame(stamp)
        harness.check_labels(harness.wait_output(stamp), clouds)
        values = harness.wait_diagnostic(stamp)[2]
        assert values['missing_sensors'] == ''
    assert int(values['resets']) >= 1
    harness.probe.spin_for(TIMEOUT_S)  # stragglers of the old timeline are dropped this long
    harness.normal_cycle()  # and forward again


def test_colored_copy_is_published_only_while_subscribed(harness: Harness) -> None:
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import PointCloud2

    from volmap_ros.viz import packed_rgb

    assert int(harness.normal_cycle()['colored_cycles']) == 0
    colored: list[Any] = []
    node = harness.probe.node
    sub = node.create_subscription(PointCloud2, '/volmap/labels_rgb', colored.append,
                                   QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
    try:
        for _attempt in range(20):  # until the node has discovered the subscription
            stamp = harness.next_stamp()
            clouds = harness.frame(stamp)
            labels = read_points(harness.wait_output(stamp))
            harness.probe.spin_for(0.1)
            match = [m for m in colored if m.header.stamp.sec * NS_PER_S
                     + m.header.stamp.nanosec == stamp]
            if match:
                break
        assert match, 'no colourised cloud while subscribed'
        rgb = read_points(match[0])
        assert rgb.dtype.names == ('x', 'y', 'z', 'rgb', 'label')
        assert match[0].header.frame_id == 'base_link'
        np.testing.assert_array_equal(rgb['label'], labels['label'])
        colours = packed_rgb(CONFIG.class_names)
        np.testing.assert_array_equal(rgb['rgb'].view(np.uint32), colours[labels['label']])
        assert len(clouds) == 5
    finally:
        node.destroy_subscription(sub)
    counts = []
    for _attempt in range(20):  # until the node has seen the subscription go
        counts.append(int(harness.normal_cycle()['colored_cycles']))
        if len(counts) >= 3 and counts[-1] == counts[-2] == counts[-3]:
            break
    assert counts[-1] == counts[-2] == counts[-3] > 0


def test_lost_clouds_are_counted(harness: Harness) -> None:
    """Clouds that never reach the node show as a gap in the stamps: counted per sensor."""
    for _ in range(5):
        harness.normal_cycle()
    before = harness.normal_cycle()
    for _ in range(3):
        harness.next_stamp()   # three frames the rig 'sent' and DDS lost
    after = harness.normal_cycle()
    for name in CONFIG.sensor_names:
        assert int(after[f'lost.{name}']) - int(before[f'lost.{name}']) == 3, after
    assert int(after['lost_clouds']) - int(before['lost_clouds']) == 3 * len(CONFIG.sensors)
    assert after['dds_lost'] == '0'   # reliable input here: the middleware lost nothing
