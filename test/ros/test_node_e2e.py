"""End to end over real DDS: a simulated cocoon bag replayed by ``replay`` (one process) into the
running ``segmenter`` (another) under ``use_sim_time``; this process collects /volmap/labels and
compares them with ``segment_bag`` over the same bag, point for point.

One segmenter serves the module (each replay starts the bag's timeline again: the node resets).
Its sync timeout is 0.5 s of simulated time so that a busy 2-core machine cannot turn a complete
cycle into a partial one; with every sensor present the groups are the same as offline.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
import re
import sys
import time
from typing import Any

import numpy as np
import pytest

from helpers import BAG_FRAMES, make_pipeline, NodeProcess, RosProbe, segmenter_command
from volmap_ros.config import load_preset
from volmap_ros.pointcloud import read_points
from volmap_ros.sim.bag import read_frames
from volmap_ros.stamps import NS_PER_S, stamp_to_ns

pytestmark = [pytest.mark.ros, pytest.mark.slow]

CONFIG = load_preset('cocoon')
SENSOR_TOPICS = [s.topic for s in CONFIG.sensors]
SYNC_TIMEOUT = 0.5


@dataclass
class Collected:
    """What the probe received during one replay (monotonic arrival times)."""

    labels: list[tuple[float, Any]] = field(default_factory=list)
    diagnostics: list[Any] = field(default_factory=list)
    first_cloud: dict[int, float] = field(default_factory=dict)

    def by_stamp(self) -> dict[int, list[tuple[float, Any]]]:
        stamps: dict[int, list[tuple[float, Any]]] = {}
        for arrival, msg in self.labels:
            stamps.setdefault(stamp_to_ns(msg.header.stamp), []).append((arrival, msg))
        return stamps

    def cycle_statuses(self) -> list[dict[str, Any]]:
        statuses = []
        for array_msg in self.diagnostics:
            for status in array_msg.status:
                values = {kv.key: kv.value for kv in status.values}
                if 'latency_ms' in values:
                    statuses.append({'level': status.level[0], 'message': status.message,
                                     'header_ns': stamp_to_ns(array_msg.header.stamp),
                                     **values})
        return statuses


class Segmenter:
    """The module's segmenter subprocess and the probe's endpoints."""

    def __init__(self, probe: RosProbe, process: NodeProcess) -> None:
        from diagnostic_msgs.msg import DiagnosticArray
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        from sensor_msgs.msg import PointCloud2

        self.probe = probe
        self.process = process
        self.current = Collected()
        qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
        node = probe.node
        self.subs = [
            node.create_subscription(PointCloud2, '/volmap/labels', self._on_labels, qos),
            node.create_subscription(DiagnosticArray, '/diagnostics',
                                     lambda m: self.current.diagnostics.append(m), 100),
            # the first sensor's clouds: when a frame's first cloud reached this process
            node.create_subscription(PointCloud2, SENSOR_TOPICS[0], self._on_first_cloud, qos),
        ]
        probe.spin_until(lambda: self.subs[0].get_publisher_count() > 0
                         and self.subs[1].get_publisher_count() > 0, 60.0,
                         'the segmenter to publish /volmap/labels', [process])
        probe.spin_for(0.3)  # both ends of every pair have matched by now

    def _on_labels(self, msg: Any) -> None:
        self.current.labels.append((time.monotonic(), msg))

    def _on_first_cloud(self, msg: Any) -> None:
        self.current.first_cloud.setdefault(stamp_to_ns(msg.header.stamp), time.monotonic())

    def replay(self, start_node: Any, bag: Path, expected: int, *args: str,
               timeout: float = 60.0) -> tuple[Collected, str]:
        """Replay ``bag`` and collect until ``expected`` labels came and the replay ended."""
        self.current = Collected()
        command = [sys.executable, '-m', 'volmap_ros.ros.replay', str(bag),
                   '--wait-for-subscribers', '60', '--wait-topics', *SENSOR_TOPICS, '/clock',
                   '--linger', '1.5', *args]
        replay = start_node(command, name='replay')
        self.probe.spin_until(lambda: len(self.current.labels) >= expected
                              and not replay.alive(), timeout,
                              lambda: f'{expected} labels (got {len(self.current.labels)}, '
                                      f'replay {"running" if replay.alive() else "ended"}:\n'
                                      f'{replay.log()})', [self.process])
        self.probe.spin_for(0.3)  # anything extra would show up now
        assert replay.proc.returncode == 0, replay.log()
        return self.current, replay.log(20_000)


@pytest.fixture(scope='module')
def segmenter(tmp_path_factory: pytest.TempPathFactory, weights_path: Path,
              ros_probe: RosProbe) -> Segmenter:
    log = tmp_path_factory.mktemp('e2e') / 'segmenter.log'
    process = NodeProcess(segmenter_command(weights_path, 'use_sim_time:=true',
                                            'qos.profile:=reliable',
                                            f'sync.timeout:={SYNC_TIMEOUT}'), log)
    try:
        runner = Segmenter(ros_probe, process)
        yield runner
        for sub in runner.subs:
            ros_probe.node.destroy_subscription(sub)
        assert process.alive(), process.log()
    finally:
        status = process.stop()
    assert status == 0, f'segmenter exit status {status}:\n{process.log()}'


def assert_same_points(msg: Any, expected: np.ndarray) -> None:
    got = read_points(msg)
    assert got.dtype.names == expected.dtype.names
    assert len(got) == len(expected)
    np.testing.assert_array_equal(got['label'], expected['label'])
    for name in ('x', 'y', 'z', 'intensity', 'sensor', 'ring'):
        np.testing.assert_array_equal(got[name], expected[name], err_msg=name)
    np.testing.assert_allclose(got['confidence'], expected['confidence'], rtol=1e-5, atol=1e-6)


def replay_wall_seconds(log: str) -> float:
    match = re.search(r'published \d+ messages in ([0-9.]+) s', log)
    assert match, log
    return float(match.group(1))


def test_replayed_bag_gives_the_offline_labels_in_real_time(segmenter: Segmenter,
                                                            start_node: Any, sim_bag: Path,
                                                            offline_run: Any) -> None:
    _out, cycles, _report = offline_run
    expected = {cycle.stamp_ns: cycle.points for cycle in cycles}
    collected, log = segmenter.replay(start_node, sim_bag, BAG_FRAMES)
    stamps = collected.by_stamp()
    assert sorted(stamps) == sorted(expected), (
        f'one output per input frame, same stamps: missing '
        f'{sorted(set(expected) - set(stamps))}, extra {sorted(set(stamps) - set(expected))}\n'
        f'{segmenter.process.log()}')
    assert all(len(v) == 1 for v in stamps.values()), 'no duplicates'
    for stamp, [(_arrival, msg)] in stamps.items():
        assert msg.header.frame_id == 'base_link'
        assert_same_points(msg, expected[stamp])
    # real time: the replay kept its schedule and the outputs came while it played
    bag_seconds = (max(expected) - min(expected)) / NS_PER_S
    wall = replay_wall_seconds(log)
    assert bag_seconds <= wall < bag_seconds + 1.0, log
    arrivals = sorted(a for v in stamps.values() for a, _ in v)
    assert arrivals[-1] - arrivals[0] > 0.8 * bag_seconds
    # latency: first cloud of a frame in this process -> its labels in this process
    e2e_ms = [1000.0 * (stamps[s][0][0] - collected.first_cloud[s]) for s in stamps
              if s in collected.first_cloud]
    statuses = [s for s in collected.cycle_statuses() if int(float(s['stamp']) * 1e9 + 0.5)
                in expected]
    assert len(statuses) == BAG_FRAMES
    assert all(s['missing_sensors'] == '' and s['trigger'] == 'complete' for s in statuses)
    node_ms = np.array([float(s['latency_ms']) for s in statuses])
    inference_ms = np.array([float(s['inference_ms']) for s in statuses])
    # diagnostics are stamped with the node's (simulated) clock: within the bag's timeline
    for status in statuses:
        assert min(expected) <= status['header_ns'] <= max(expected) + 2 * NS_PER_S
    through = (f'mean {np.mean(e2e_ms):.1f} ms, max {np.max(e2e_ms):.1f} ms over '
               f'{len(e2e_ms)} frames' if e2e_ms else 'n/a (the probe matched the replay late)')
    print(f'\nlatency over {len(node_ms)} cycles: node (first cloud received -> published) '
          f'mean {node_ms.mean():.1f} ms, p95 {np.percentile(node_ms, 95):.1f} ms, max '
          f'{node_ms.max():.1f} ms; inference mean {inference_ms.mean():.1f} ms; through DDS '
          f'(first cloud -> labels in the test process) {through}; replay {wall:.2f} s for '
          f'{bag_seconds:.2f} s of bag')


def test_bag_loop_resets_and_labels_every_pass(segmenter: Segmenter, start_node: Any,
                                               sim_bag: Path, offline_run: Any) -> None:
    expected = {cycle.stamp_ns: cycle.points for cycle in offline_run[1]}
    collected, log = segmenter.replay(start_node, sim_bag, 2 * BAG_FRAMES, '--loops', '2')
    stamps = collected.by_stamp()
    assert sorted(stamps) == sorted(expected)
    assert all(len(v) == 2 for v in stamps.values()), {s: len(v) for s, v in stamps.items()}
    for stamp, outputs in stamps.items():
        for _arrival, msg in outputs:
            assert_same_points(msg, expected[stamp])
    statuses = collected.cycle_statuses()
    assert int(statuses[-1]['resets']) >= 1  # the loop (and the start of an earlier replay)
    assert all(s['missing_sensors'] == '' for s in statuses)


def test_silent_sensor_under_sim_time(segmenter: Segmenter, start_node: Any, sim_bag: Path,
                                      weights_path: Path) -> None:
    collected, _log = segmenter.replay(start_node, sim_bag, BAG_FRAMES, '--exclude-topics',
                                       '/lidar/s3/points')
    pipeline = make_pipeline(weights_path)
    stamps = collected.by_stamp()
    frames = list(read_frames(sim_bag, CONFIG, ground_truth=False))
    assert sorted(stamps) == [f.stamp_ns for f in frames]
    for frame in frames:
        clouds = {scan.sensor: scan.points for scan in frame.clouds if scan.sensor != 'S3'}
        result = pipeline.segment_arrays(clouds)
        [(_arrival, msg)] = stamps[frame.stamp_ns]
        got = read_points(msg)
        np.testing.assert_array_equal(got['label'], result.labels)
        assert not np.any(got['sensor'] == CONFIG.sensor_names.index('S3'))
    statuses = collected.cycle_statuses()
    assert len(statuses) == BAG_FRAMES
    for status in statuses:
        assert status['level'] == 1 and 'missing S3' in status['message']
        assert status['missing_sensors'] == 'S3' and status['trigger'] == 'timeout'
