"""Tests of volmap_ros.sync: the ROS-free cloud grouper shared by the node and segment-bag."""

from __future__ import annotations

import pytest

from volmap_ros.stamps import seconds_to_ns, stamp_to_ns
from volmap_ros.sync import CloudGrouper, StreamGrouper

NAMES = ('S1', 'S2', 'S3', 'S4', 'S5')
MS = 1_000_000
FRAME = 100 * MS
T0 = 1_000 * 1_000_000_000


def group_stream(g: CloudGrouper, clouds) -> list:
    """(sensor, stamp_ns, payload, now_ns) in arrival order -> (group, run at ns), as offline."""
    stream = StreamGrouper(g)
    ready = []
    for sensor, stamp, payload, now in clouds:
        ready += stream.add(sensor, stamp, payload, now)
    return ready + stream.finish()


def grouper(names=NAMES, tolerance=0.04, timeout=0.06, max_age=1.0) -> CloudGrouper:
    return CloudGrouper(names, tolerance, timeout, max_age)


def frame_clouds(k: int, names=NAMES, offset_ms: int = 4, base: int = T0):
    """(sensor, stamp, payload, now) of frame k: each sensor 4 ms after the previous."""
    for i, name in enumerate(names):
        stamp = base + k * FRAME + i * offset_ms * MS
        yield name, stamp, (name, k), stamp + 2 * MS


def test_complete_group_is_ready_on_last_cloud_with_earliest_stamp():
    g = grouper()
    ready = []
    for sensor, stamp, payload, now in frame_clouds(0):
        result = g.add(sensor, stamp, payload, now)
        assert result.dropped is None
        ready.extend(result.ready)
    assert len(ready) == 1
    group = ready[0]
    assert group.complete and group.reason == 'complete' and group.missing == ()
    assert group.stamp_ns == T0
    assert list(group.clouds) == list(NAMES)
    assert g.pending == ()
    assert g.counters['complete'] == 1


def test_group_stamp_is_earliest_even_when_reference_sensor_arrives_late():
    g = grouper()
    order = [('S2', 4), ('S1', 0), ('S3', 8), ('S4', 12), ('S5', 16)]
    ready = []
    for sensor, offset in order:
        ready += g.add(sensor, T0 + offset * MS, sensor, T0 + 20 * MS).ready
    assert [grp.stamp_ns for grp in ready] == [T0]
    assert ready[0].anchor_ns == T0 + 4 * MS


def test_dead_sensor_times_out_on_the_clock_and_is_reported_missing():
    g = grouper()
    for sensor, stamp, payload, now in frame_clouds(0, names=NAMES[:4]):
        assert g.add(sensor, stamp, payload, now).ready == []
    first_arrival = T0 + 2 * MS
    assert g.next_deadline_ns() == first_arrival + 60 * MS
    assert g.poll(first_arrival + 59 * MS) == []
    ready = g.poll(first_arrival + 60 * MS)
    assert len(ready) == 1 and ready[0].reason == 'timeout'
    assert ready[0].missing == ('S5',)
    assert g.counters['partial'] == 1


def test_dead_sensor_never_stalls_a_stream():
    g = grouper()
    clouds = [c for k in range(10) for c in frame_clouds(k) if c[0] != 'S3']
    groups = list(group_stream(g, clouds))
    assert len(groups) == 10
    assert all(group.missing == ('S3',) for group, _ in groups)
    stamps = [group.stamp_ns for group, _ in groups]
    assert stamps == sorted(stamps) and len(set(stamps)) == 10
    for (group, emit_ns) in groups:
        assert emit_ns == group.first_arrival_ns + 60 * MS


def test_late_cloud_after_timeout_is_dropped_and_counted():
    g = grouper()
    for sensor, stamp, payload, now in frame_clouds(0, names=NAMES[:4]):
        g.add(sensor, stamp, payload, now)
    assert len(g.poll(T0 + 70 * MS)) == 1
    result = g.add('S5', T0 + 16 * MS, 'late', T0 + 80 * MS)
    assert result.dropped == 'late' and result.ready == [] and not result.reset
    assert g.add('S1', T0 + FRAME, 'fresh', T0 + FRAME + 2 * MS).dropped is None
    assert g.counters['dropped_late'] == 1
    assert g.counters['resets'] == 0


def test_consistently_late_sensor_keeps_output_flowing():
    g = grouper()
    clouds = []
    for k in range(12):
        for sensor, stamp, payload, now in frame_clouds(k):
            if sensor == 'S5':  # arrives 250 ms after its stamp, past the timeout
                now += 250 * MS
            clouds.append((sensor, stamp, payload, now))
    clouds.sort(key=lambda c: c[3])
    groups = [group for group, _ in group_stream(g, clouds)]
    assert len(groups) == 12
    assert all(group.missing == ('S5',) for group in groups)
    assert g.counters['resets'] == 0
    assert g.counters['dropped_late'] >= 10


def test_out_of_order_cloud_is_dropped():
    g = grouper()
    for k in (0, 1):
        for sensor, stamp, payload, now in frame_clouds(k):
            g.add(sensor, stamp, payload, now)
    g.add('S1', T0 + 2 * FRAME, 'p', T0 + 2 * FRAME)
    result = g.add('S2', T0 + FRAME // 2, 'old', T0 + 2 * FRAME + MS)
    assert result.held
    g.add('S3', T0 + 2 * FRAME + 8 * MS, 'p', T0 + 2 * FRAME + 9 * MS)
    assert g.counters['dropped_late'] == 1


def test_duplicate_within_a_group_is_dropped():
    g = grouper()
    g.add('S1', T0, 'a', T0)
    result = g.add('S1', T0 + 10 * MS, 'b', T0 + 10 * MS)
    assert result.dropped == 'duplicate'
    assert g.pending[0].clouds == {'S1': 'a'}


def test_unknown_sensor_is_dropped():
    result = grouper().add('S9', T0, 'x', T0)
    assert result.dropped == 'unknown_sensor'


def test_newer_complete_group_supersedes_an_older_pending_one():
    g = grouper(timeout=10.0)
    g.add('S1', T0, 'old', T0)
    ready = []
    for sensor, stamp, payload, now in frame_clouds(1):
        ready += g.add(sensor, stamp, payload, now).ready
    assert [grp.reason for grp in ready] == ['superseded', 'complete']
    assert ready[0].missing == NAMES[1:]
    assert ready[0].stamp_ns < ready[1].stamp_ns


def test_stamp_loop_on_wall_clock_resets_without_losing_the_new_epoch():
    g = grouper()
    groups = []
    now = T0
    for loop in range(2):
        for k in range(5):
            for sensor, stamp, payload, _ in frame_clouds(k):
                now += 4 * MS
                groups += list(g.add(sensor, stamp, payload, now).ready)
            now += FRAME
            groups += g.poll(now)
    assert len(groups) == 10
    assert all(grp.complete for grp in groups)
    assert [grp.stamp_ns for grp in groups] == [T0 + k * FRAME for k in range(5)] * 2
    assert g.counters['resets'] == 1
    assert g.counters['dropped_late'] == 0


def test_short_loop_within_max_age_also_resets():
    g = grouper(max_age=10.0)
    groups = []
    for loop in range(3):  # a 2-frame bag looped on the wall clock (which runs on)
        for k in range(2):
            for sensor, stamp, payload, now in frame_clouds(k):
                groups += g.add(sensor, stamp, payload, now + loop * 2 * FRAME).ready
    assert len(groups) == 6 and all(grp.complete for grp in groups)
    assert g.counters['resets'] == 2


def test_clock_jumping_back_resets_pending_state():
    g = grouper()
    g.add('S1', T0, 'a', T0)
    g.add('S2', T0, 'b', T0 + MS)
    assert len(g.pending) == 1
    result = g.add('S1', T0 - 5 * FRAME, 'loop', T0 - 5 * FRAME)
    assert result.reset
    assert [grp.clouds for grp in g.pending] == [{'S1': 'loop'}]
    assert g.counters['resets'] == 1 and g.counters['discarded_pending'] == 1
    # a later poll on the new timeline times that group out normally
    ready = g.poll(T0 - 5 * FRAME + 60 * MS)
    assert len(ready) == 1 and ready[0].clouds == {'S1': 'loop'}


def test_clock_loop_in_a_stream_gives_every_frame_twice():
    g = grouper()
    clouds = [c for _ in range(2) for k in range(4) for c in frame_clouds(k)]
    groups = [grp for grp, _ in group_stream(g, clouds)]
    assert len(groups) == 8 and all(grp.complete for grp in groups)


def test_first_clock_message_does_not_expire_everything():
    g = grouper()
    g.add('S1', T0, 'a', 0)  # sim time not received yet: the clock reads 0
    assert g.poll(T0) == []   # the first /clock: a forward jump restarts the timeout
    assert len(g.poll(T0 + 60 * MS)) == 1


def test_overflow_when_the_clock_stands_still():
    g = grouper()
    ready = []
    for k in range(20):
        ready += g.add('S1', T0 + k * FRAME, k, 0).ready
    assert len(g.pending) == 16
    assert [grp.clouds['S1'] for grp in ready] == [0, 1, 2, 3]
    assert all(grp.reason == 'overflow' for grp in ready)


def test_flush_emits_everything_pending_in_order():
    g = grouper(timeout=5.0)
    g.add('S1', T0 + FRAME, 'b', T0)
    g.add('S1', T0, 'a', T0)
    assert [grp.clouds['S1'] for grp in g.flush()] == ['a', 'b']
    assert g.pending == ()


def test_single_sensor_rig():
    g = grouper(names=('velodyne',))
    ready = g.add('velodyne', T0, 'a', T0).ready
    assert len(ready) == 1 and ready[0].complete
    # its stamps going back is a rewind at once
    result = g.add('velodyne', T0 - FRAME, 'b', T0 + FRAME)
    assert result.reset and len(result.ready) == 1


def test_time_helpers_and_validation():
    assert seconds_to_ns(0.04) == 40 * MS
    assert stamp_to_ns(type('T', (), {'sec': 3, 'nanosec': 5})()) == 3_000_000_005
    with pytest.raises(ValueError, match='duplicate'):
        CloudGrouper(('a', 'a'), 0.1, 0.1, 1.0)
    with pytest.raises(ValueError, match='> 0'):
        CloudGrouper(('a',), 0.0, 0.1, 1.0)


def test_old_epoch_stragglers_after_a_loop_are_dropped():
    """At a bag loop other topics may overtake the last frame's clouds: S4 and S5 of the last
    frame arrive after the first cloud of the new pass (sim clock, which jumped back)."""
    g = grouper()
    groups = []
    for k in range(5):
        clouds = list(frame_clouds(k))
        if k == 4:
            clouds = clouds[:3]
        for sensor, stamp, payload, now in clouds:
            groups += g.add(sensor, stamp, payload, now).ready
    assert len(groups) == 4
    late = list(frame_clouds(4))[3:]
    first, *rest = list(frame_clouds(0))
    result = g.add(*first)
    assert result.reset
    for sensor, stamp, payload, now in late:  # the stragglers, clock already on the new pass
        assert g.add(sensor, stamp, payload, first[3] + MS).dropped == 'stale'
    for cloud in rest:
        groups += g.add(*cloud).ready
    assert len(groups) == 5 and groups[-1].complete and groups[-1].stamp_ns == T0
    for k in range(1, 5):
        for cloud in frame_clouds(k):
            groups += g.add(*cloud).ready
    assert [grp.stamp_ns for grp in groups[4:]] == [T0 + k * FRAME for k in range(5)]
    assert all(grp.complete for grp in groups)
    assert g.counters['dropped_stale'] == 2 and g.counters['discarded_pending'] == 1


def test_stragglers_after_a_stamp_rewind_on_the_wall_clock_are_dropped():
    g = grouper()
    now = T0
    for k in range(5):
        for sensor, stamp, payload, _ in frame_clouds(k):
            now += MS
            g.add(sensor, stamp, payload, now)
    # the new pass: three clouds of frame 0 make the rewind, then an old straggler
    groups = []
    for sensor, stamp, payload, _ in list(frame_clouds(0))[:3]:
        now += MS
        groups += g.add(sensor, stamp, payload, now).ready
    assert g.counters['resets'] == 1
    now += MS
    assert g.add('S5', T0 + 4 * FRAME + 16 * MS, 'old', now).dropped == 'stale'
    for sensor, stamp, payload, _ in list(frame_clouds(0))[3:]:
        now += MS
        groups += g.add(sensor, stamp, payload, now).ready
    assert len(groups) == 1 and groups[0].complete


def test_repeated_message_of_a_single_sensor_is_late_not_a_rewind():
    g = grouper(names=('velodyne',))
    assert len(g.add('velodyne', T0, 'a', T0).ready) == 1
    result = g.add('velodyne', T0, 'a again', T0 + MS)
    assert result.dropped == 'late' and not result.reset and result.ready == []
    assert g.counters['dropped_late'] == 1 and g.counters['resets'] == 0
