"""The loss counters of issue 22 count: ``lost_clouds`` from stamp gaps agrees with what was
sent when a known share is dropped, ``dds_lost`` adds the middleware event's change in its
total, never a saturated INT32_MAX; and the node's once-per-sensor loss warning."""

from __future__ import annotations

import time

import numpy as np
import pytest

from volmap_ros.arrivals import (ArrivalMonitor, estimate_period, LOSS_WARN_MIN_SENT,
                                 LossAlarm, MAX_SENSOR_HZ, MiddlewareLoss)
from volmap_ros.stamps import NS_PER_S

PERIOD_NS = 100_000_000   # 10 Hz
JITTER_NS = 3_000_000     # driver stamps +-3 ms off the grid
INT32_MAX = 2**31 - 1


def sent_stamps(count: int, rng: np.random.Generator) -> np.ndarray:
    """(count,) int64 stamps at 10 Hz with jitter."""
    jitter = rng.integers(-JITTER_NS, JITTER_NS + 1, count)
    return 1_000 * NS_PER_S + np.arange(count, dtype=np.int64) * PERIOD_NS + jitter


def count_lost(stamps: np.ndarray) -> ArrivalMonitor:
    monitor = ArrivalMonitor(['S1'])
    for stamp in stamps:
        monitor.add('S1', int(stamp))
    return monitor


@pytest.mark.parametrize('share', [0.01, 0.1, 0.3, 0.5, 0.7])
def test_lost_clouds_agree_with_a_known_random_share_dropped(share):
    """600 clouds at 10 Hz, a random ``share`` of them dropped: the stamp gaps count every
    dropped cloud between the first and the last arrival (tolerance: 1 % of those sent; the
    issue's run lost 295 of 600 and reported 18)."""
    rng = np.random.default_rng(int(share * 100))
    stamps = sent_stamps(600, rng)
    keep = rng.random(600) >= share
    keep[[0, -1]] = True   # losses outside the first and last arrival leave no gap
    monitor = count_lost(stamps[keep])
    dropped = int(np.count_nonzero(~keep))
    assert monitor.arrived['S1'] == 600 - dropped
    assert abs(monitor.lost['S1'] - dropped) <= 0.01 * 600, (monitor.lost['S1'], dropped)
    assert monitor.expected_hz('S1') == pytest.approx(10.0, rel=0.05)


def test_lost_clouds_under_mostly_alternating_loss():
    """Large clouds over DDS lose about every other cloud, with a consecutive pair now and then
    (the issue: 295 of 600 lost, 18 reported): the rare single intervals give the period."""
    rng = np.random.default_rng(7)
    stamps = sent_stamps(600, rng)
    keep = (np.arange(600) % 2 == 0) | (rng.random(600) < 0.08)
    keep[-1] = True
    monitor = count_lost(stamps[keep])
    dropped = int(np.count_nonzero(~keep))
    assert dropped > 250
    assert abs(monitor.lost['S1'] - dropped) <= 0.01 * 600, (monitor.lost['S1'], dropped)


def test_lost_clouds_count_bursts_and_the_first_intervals():
    """Losses before the period is known (the first intervals) and in bursts are counted
    exactly; an outage (a gap over MAX_GAP_S) is not a loss."""
    rng = np.random.default_rng(3)
    stamps = sent_stamps(200, rng)
    dropped = {1, 3, 4, 50, 51, 52, 53, 54, 120}
    keep = np.array([i not in dropped for i in range(200)])
    monitor = count_lost(stamps[keep])
    assert monitor.lost['S1'] == len(dropped)
    monitor.add('S1', int(stamps[-1]) + 60 * NS_PER_S)
    assert monitor.lost['S1'] == len(dropped) and monitor.outages['S1'] == 1


def test_period_estimate_holds_under_steady_loss():
    intervals = [PERIOD_NS * k for k in (1, 2, 1, 3, 2, 1, 4, 2, 2, 1)]
    assert estimate_period(intervals) == PERIOD_NS


def test_time_going_back_restarts_without_losses():
    rng = np.random.default_rng(4)
    stamps = sent_stamps(30, rng)
    monitor = count_lost(np.concatenate([stamps, stamps]))   # a bag loop
    assert monitor.lost['S1'] == 0


class FakeClock:
    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


def test_dds_lost_adds_the_change_in_the_total():
    """Events as Fast DDS gives them: a running ``total_count`` and the ``total_count_change``
    since the last event; the counter adds what the total grew by."""
    clock = FakeClock()
    loss = MiddlewareLoss(['S1', 'S2'], clock)
    measured = 0
    for step, lost_now in enumerate([3, 1, 7, 2]):
        clock.now = float(step + 1)
        measured += lost_now
        assert loss.add('S1', measured, lost_now) == lost_now
    assert loss.lost == {'S1': measured, 'S2': 0}
    # a change field that disagrees with the totals (a coalesced or re-read status) does not
    # count twice: the total is what counts
    assert loss.add('S1', measured + 2, measured + 2) == 2
    assert loss.lost['S1'] == measured + 2


def test_dds_lost_refuses_saturated_counts():
    """INT32_MAX in either field (the issue: 10,737,418,243 from five such events) is not a
    loss; the real losses around it still count."""
    clock = FakeClock()
    loss = MiddlewareLoss(['S1'], clock)
    clock.now = 2.0
    assert loss.add('S1', INT32_MAX, INT32_MAX) == 0
    assert loss.add('S1', INT32_MAX + 4, 4) == 4     # the total went on from there
    assert loss.add('S1', 2, 2) == 2                 # a total that went down: the change counts
    assert loss.add('S1', None, INT32_MAX) == 0
    assert loss.lost['S1'] == 6 and loss.implausible['S1'] == 2
    assert loss.add('S1', 0, int(MAX_SENSOR_HZ * 3.0)) == int(MAX_SENSOR_HZ * 3.0)


def test_loss_alarm_once_per_sensor_above_one_percent():
    alarm = LossAlarm(['S1', 'S2'])
    assert not alarm.check('S1', LOSS_WARN_MIN_SENT // 2, 5)     # too few clouds to judge
    assert not alarm.check('S1', 100 * LOSS_WARN_MIN_SENT, LOSS_WARN_MIN_SENT)   # 1 %: not above
    assert alarm.check('S1', 100 * LOSS_WARN_MIN_SENT, LOSS_WARN_MIN_SENT + 1)
    assert not alarm.check('S1', 1000, 500)                    # once
    assert alarm.check('S2', 300, 200)
    assert not alarm.check('S3', 300, 200)                     # not a sensor of the rig


# --------------------------------------------------------------------------- over DDS

TICKS = 36
"""Clouds per topic, 10 Hz: 3.6 s of publishing."""
LARGE_TICKS = 30
"""The first ticks' clouds on S1 are 120 k points (2.6 MB: lost as UDP fragments without the
large-cloud profile); the rest, small, arrive and reveal the losses before them."""
SKIPPED = frozenset({3, 7, 8, 9, 15, 20, 21, 27, 30})
"""Ticks at which S2's 'driver' sends nothing: the stamps skip them."""


@pytest.mark.ros
@pytest.mark.slow
def test_node_counts_what_was_sent_and_warns_once(tmp_path, weights_path, ros_probe):
    """The segmenter over best-effort DDS without the large-cloud profile: on S1 ``dds_lost``
    equals the measured loss (sent - arrived) and on S2 the stamp gaps count the skipped stamps
    plus any cloud the middleware lost (tolerance: one cloud each); each of the two topics
    gets one warning naming the large-cloud route."""
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import PointCloud2
    from std_msgs.msg import Header

    from helpers import NodeProcess, segmenter_command
    from volmap_ros.config import load_preset
    from volmap_ros.pointcloud import rclpy_cloud
    from volmap_ros.ros.dds_check import make_cloud
    from volmap_ros.ros.segmenter import ros_time

    config = load_preset('cocoon')
    process = NodeProcess(segmenter_command(weights_path), tmp_path / 'segmenter.log')
    node = ros_probe.node
    qos = QoSProfile(depth=5, reliability=ReliabilityPolicy.BEST_EFFORT,
                     history=HistoryPolicy.KEEP_LAST)
    pubs = {name: node.create_publisher(PointCloud2, config.sensor(name).topic, qos)
            for name in ('S1', 'S2')}
    diagnostics: list[dict[str, str]] = []
    sub = node.create_subscription(
        DiagnosticArray, '/diagnostics',
        lambda msg: diagnostics.extend({kv.key: kv.value for kv in s.values}
                                       for s in msg.status), 50)
    try:
        ros_probe.spin_until(lambda: all(p.get_subscription_count() for p in pubs.values()),
                             60.0, 'the segmenter to subscribe', [process])
        ros_probe.spin_for(0.5)
        large, small = make_cloud(120_000), make_cloud(2_000, seed=1)
        start = time.monotonic()
        for tick in range(TICKS):
            stamp = 3_000 * NS_PER_S + tick * PERIOD_NS
            for name in ('S1', 'S2'):
                if name == 'S2' and tick in SKIPPED:
                    continue
                sensor = config.sensor(name)
                header = Header(stamp=ros_time(stamp + int(sensor.stamp_offset * NS_PER_S)),
                                frame_id=sensor.frame_id)
                cloud = large if name == 'S1' and tick < LARGE_TICKS else small
                pubs[name].publish(rclpy_cloud(cloud, header))
            ros_probe.spin_for(max(0.0, start + (tick + 1) * 0.1 - time.monotonic()))
        ros_probe.spin_for(2.5)   # the heartbeat's counters after the last cloud
        assert diagnostics, process.log()
        counters = diagnostics[-1]
        assert process.alive(), process.log()
    finally:
        for pub in pubs.values():
            node.destroy_publisher(pub)
        node.destroy_subscription(sub)
        status = process.stop()
    assert status == 0, process.log()
    log = process.log_path.read_text()
    arrived = {name: int(counters[f'arrived.{name}']) for name in ('S1', 'S2')}
    middleware_s2 = TICKS - len(SKIPPED) - arrived['S2']   # small clouds: 0 mostly
    measured_s1 = TICKS - arrived['S1']
    assert arrived['S1'] >= TICKS - LARGE_TICKS, counters
    assert abs(int(counters['dds_lost']) - measured_s1 - middleware_s2) <= 1, counters
    assert abs(int(counters['lost.S2']) - len(SKIPPED) - middleware_s2) <= 1, counters
    for name in ('S1', 'S2'):
        warnings = [line for line in log.splitlines() if 'Large clouds over DDS' in line
                    and f'{config.sensor(name).topic}:' in line]
        expected = 1 if name == 'S2' or measured_s1 > 0.01 * arrived['S1'] else 0
        assert len(warnings) == expected, (name, counters, log[-4000:])
