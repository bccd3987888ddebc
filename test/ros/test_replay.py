"""The ``replay`` node: topic selection, start offset, rate and /clock, over real DDS."""

from __future__ import annotations

from pathlib import Path
import re
import sys
import time
from typing import Any

import pytest

from helpers import BAG_FRAMES, RosProbe
from volmap_ros.bagio import bag_topics
from volmap_ros.stamps import stamp_to_ns

pytestmark = [pytest.mark.ros, pytest.mark.slow]

S1 = '/lidar/s1/points'


def test_offset_rate_topics_and_clock(ros_probe: RosProbe, start_node: Any, sim_bag: Path
                                      ) -> None:
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import PointCloud2

    node = ros_probe.node
    clouds: list[tuple[float, Any]] = []
    clock: list[int] = []
    qos = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE)
    subs = [node.create_subscription(PointCloud2, S1, lambda m: clouds.append(
                (time.monotonic(), m)), qos),
            node.create_subscription(Clock, '/clock', lambda m: clock.append(
                stamp_to_ns(m.clock)), qos)]
    try:
        replay = start_node([sys.executable, '-m', 'volmap_ros.ros.replay', str(sim_bag),
                             '--topics', S1, '/no/such/topic', '--start-offset', '1.0',
                             '--rate', '2.0', '--wait-for-subscribers', '30',
                             '--linger', '0.2'], name='replay')
        ros_probe.spin_until(lambda: not replay.alive(), 60.0, 'the replay to finish')
        ros_probe.spin_for(0.2)
        assert replay.proc.returncode == 0, replay.log()
    finally:
        for sub in subs:
            node.destroy_subscription(sub)
    stamps = [stamp_to_ns(m.header.stamp) for _, m in clouds]
    first = min(stamps) if stamps else 0
    assert len(clouds) == BAG_FRAMES - 10, replay.log()  # frames 10..19 after 1 s
    assert stamps == sorted(stamps)
    # twice the recorded speed: 9 frame periods of 0.1 s in about 0.45 s
    span = clouds[-1][0] - clouds[0][0]
    assert 0.35 < span < 0.8, span
    assert clock == sorted(clock), '/clock never goes back within a pass'
    assert clock[0] >= first - 1 and clock[-1] >= max(stamps)
    log = replay.log()
    assert '/no/such/topic: not in the bag' in log
    match = re.search(r'lag behind schedule mean ([0-9.]+) ms, max ([0-9.]+) ms', log)
    assert match and float(match.group(2)) < 200.0, log


def test_unknown_message_types_are_skipped(start_node: Any, sim_bag: Path,
                                           ros_environment: dict) -> None:
    import importlib.util

    replay = start_node([sys.executable, '-m', 'volmap_ros.ros.replay', str(sim_bag),
                         '--rate', '20', '--no-clock', '--linger', '0'], name='replay')
    replay.wait(60.0)
    assert replay.proc.returncode == 0, replay.log()
    log = replay.log()
    topics = bag_topics(sim_bag)
    for topic, (msgtype, _count) in topics.items():
        package = msgtype.split('/')[0]
        if importlib.util.find_spec(package) is None:
            assert f'{topic}: message type {msgtype} is not installed here; skipped' in log
        else:
            assert f'{topic} ' in log.split('published', 1)[1]


def test_a_missing_bag_is_an_error(start_node: Any, tmp_path: Path) -> None:
    replay = start_node([sys.executable, '-m', 'volmap_ros.ros.replay',
                         str(tmp_path / 'nothing')], name='replay')
    assert replay.wait(60.0) == 1
    assert 'cannot play' in replay.log()
