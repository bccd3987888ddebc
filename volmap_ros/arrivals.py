"""What happens to each cloud as it arrives, before grouping; free of ROS.

The same for the segmenter node and ``volmap segment-bag``: :func:`admit_cloud` checks and
decodes one PointCloud2 (wrong frame, too large, malformed: dropped and counted; NaN and far
points, empty clouds: kept and counted). The node also counts, per sensor, the clouds that its
header stamps (:class:`ArrivalMonitor`) and the middleware (:class:`MiddlewareLoss`) show were
lost on the way. Grouping the admitted clouds into cycles is :mod:`volmap_ros.sync`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import time
from typing import Any, Sequence

from volmap_ros.errors import clip_text, MAX_TEXT
from volmap_ros.fusion import PointFieldError, Points
from volmap_ros.pointcloud import CloudFormatError
from volmap_ros.stamps import NS_PER_S

MAX_CLOUD_POINTS = 2_000_000
"""A cloud with more points than this is dropped (a 128-layer LiDAR gives ~260 k per scan)."""
INPUT_COUNTERS = ('wrong_frame', 'too_large', 'invalid_cloud', 'empty_cloud', 'nonfinite_points',
                  'far_points')
"""What :func:`admit_cloud` counts: dropped clouds per reason, and filtered points."""


# --------------------------------------------------------------------------- input checks

@dataclass
class CloudItem:
    """A decoded, vehicle-frame cloud waiting in a group.

    Attributes:
        points: the sensor's points in the vehicle frame (non-finite ones removed).
        decode_ms: time spent decoding and transforming it.
    """

    points: Points
    decode_ms: float


@dataclass
class Admission:
    """What :func:`admit_cloud` made of one message.

    Attributes:
        item: the decoded cloud, None when the message is dropped.
        problems: (kind, text) for each problem found: kinds are INPUT_COUNTERS names.
        counts: INPUT_COUNTERS name -> how much to add (clouds, or points for nonfinite_points).
    """

    item: CloudItem | None
    problems: list[tuple[str, str]] = field(default_factory=list)
    counts: dict[str, int] = field(default_factory=dict)

    def problem(self, kind: str, text: str, count: int = 1) -> 'Admission':
        self.problems.append((kind, text))
        self.counts[kind] = self.counts.get(kind, 0) + count
        return self


def admit_cloud(pipeline: Any, sensor_name: str, msg: Any) -> Admission:
    """Check and decode one PointCloud2 (rclpy or rosbags) of ``sensor_name`` on arrival.

    Dropped: a ``header.frame_id`` other than the sensor's ``frame_id``, more than
    MAX_CLOUD_POINTS points, a malformed cloud (CloudFormatError, no x/y/z). Kept with a problem
    noted: an empty cloud (the sensor is alive and saw nothing), NaN/Inf points and points
    beyond the sensor's ``range_limit`` (filtered).
    ``pipeline`` is a :class:`volmap_ros.pipeline.VolMapPipeline`.
    """
    sensor = pipeline.config.sensor(sensor_name)
    frame_id = msg.header.frame_id
    if frame_id != sensor.frame_id:
        return Admission(None).problem(
            'wrong_frame', f'cloud in frame {clip_text(frame_id)}, expected '
            f'{sensor.frame_id!r}; dropped')
    try:
        count = int(msg.width) * int(msg.height)
    except (TypeError, ValueError):
        count = 0
    if count > MAX_CLOUD_POINTS:
        return Admission(None).problem(
            'too_large', f'cloud of {count} points exceeds {MAX_CLOUD_POINTS}; dropped')
    start = time.perf_counter()
    try:
        transformed = pipeline.decode(sensor_name, msg)
    except (CloudFormatError, PointFieldError) as exc:
        return Admission(None).problem('invalid_cloud',
                                       f'malformed cloud: {str(exc)[:MAX_TEXT]}; dropped')
    admission = Admission(CloudItem(transformed.points,
                                    (time.perf_counter() - start) * 1000.0))
    if transformed.dropped_nonfinite:
        admission.problem('nonfinite_points', f'{transformed.dropped_nonfinite} points with '
                          f'NaN/Inf coordinates filtered out', transformed.dropped_nonfinite)
    if transformed.dropped_far:
        admission.problem('far_points', f'{transformed.dropped_far} points farther than '
                          f'sensors.{sensor_name}.range_limit {sensor.range_limit:g} m filtered '
                          'out', transformed.dropped_far)
    if not len(transformed.points):
        admission.problem('empty_cloud', 'empty cloud (no valid points)')
    return admission


# --------------------------------------------------------------------------- arrivals

GAP_FACTOR = 1.5
"""A stamp interval above this many sensor periods means clouds were lost in between."""
MAX_GAP_S = 5.0
"""Longer gaps are an outage (a stopped sensor, a paused bag), counted once, not as losses."""
PERIOD_WINDOW = 256
"""Stamp intervals of a sensor kept for its period estimate (25 s at 10 Hz)."""
MIN_PERIOD_INTERVALS = 4
"""Intervals needed before the period is estimated (and the losses before it counted)."""


def estimate_period(intervals: Sequence[int]) -> int:
    """The sensor period (ns) behind positive stamp intervals (ns) of which some span lost
    clouds: the median of the intervals shorter than GAP_FACTOR times a low (3 %) quantile.

    A median of all intervals drifts to two periods or more under steady loss (half the clouds
    lost: most intervals span two); the shortest intervals are the single periods as long as
    one in 32 is (random loss up to ~95 %; loss of exactly every other cloud, forever, looks
    like a sensor at half the rate).
    """
    ordered = sorted(intervals)
    shortest = ordered[len(ordered) // 32]
    single = [interval for interval in ordered if interval < GAP_FACTOR * shortest]
    return int(single[len(single) // 2])


def lost_between(interval_ns: int, period_ns: int) -> int:
    """Clouds missing in one stamp interval: ``round(interval / period) - 1`` from GAP_FACTOR
    periods on, else 0."""
    if interval_ns < GAP_FACTOR * period_ns:
        return 0
    return int(round(interval_ns / period_ns)) - 1


class ArrivalMonitor:
    """Per sensor: clouds that arrived, clouds lost as the header stamps show them, and the
    arrival rate; free of ROS.

    The sensor period is :func:`estimate_period` of the last PERIOD_WINDOW stamp intervals; an
    interval of ``k`` periods (``k >= GAP_FACTOR``) counts ``round(k) - 1`` lost clouds:
    whatever lost them (DDS, a full subscription queue, the publisher), they never reached the
    node. The first intervals are counted once the period is known. Time going backwards (a bag
    loop) restarts the estimate; a gap over MAX_GAP_S is an outage, not a loss.
    """

    def __init__(self, names: Sequence[str]) -> None:
        self.arrived = dict.fromkeys(names, 0)
        self.lost = dict.fromkeys(names, 0)
        self.outages = dict.fromkeys(names, 0)
        self._last: dict[str, int] = {}
        self._intervals: dict[str, list[int]] = {name: [] for name in names}
        self._period: dict[str, int] = {}
        self._window_start = time.monotonic()
        self._window_counts = dict.fromkeys(names, 0)

    def period_ns(self, name: str) -> int | None:
        """The sensor's estimated period (None until MIN_PERIOD_INTERVALS intervals were
        seen)."""
        return self._period.get(name)

    def add(self, name: str, stamp_ns: int) -> int:
        """One cloud of ``name`` arrived with header stamp ``stamp_ns``; returns the clouds lost
        just before it (0 mostly; the first period's worth when the period becomes known)."""
        if name not in self.arrived:
            return 0
        self.arrived[name] += 1
        self._window_counts[name] += 1
        last = self._last.get(name)
        self._last[name] = stamp_ns
        if last is None:
            return 0
        interval = stamp_ns - last
        window = self._intervals[name]
        if interval <= 0:
            if interval < 0:
                window.clear()
                self._period.pop(name, None)
            return 0
        period = self._period.get(name)
        if interval > MAX_GAP_S * NS_PER_S:  # never part of the period estimate
            self.outages[name] += period is not None
            return 0
        window.append(interval)
        del window[:-PERIOD_WINDOW]
        if period is not None:
            lost = lost_between(interval, period)
            period = estimate_period(window)
        elif len(window) >= MIN_PERIOD_INTERVALS:  # the losses since the start, now visible
            period = estimate_period(window)
            lost = sum(lost_between(gap, period) for gap in window)
        else:
            return 0
        self._period[name] = period
        self.lost[name] += lost
        return lost

    def rates(self) -> dict[str, float]:
        """Clouds per second of each sensor since the last call."""
        now = time.monotonic()
        span = max(now - self._window_start, 1e-9)
        rates = {name: count / span for name, count in self._window_counts.items()}
        self._window_start = now
        self._window_counts = dict.fromkeys(self._window_counts, 0)
        return rates

    def expected_hz(self, name: str) -> float | None:
        """The rate the stamps say the sensor publishes at."""
        period = self.period_ns(name)
        return NS_PER_S / period if period else None


MAX_SENSOR_HZ = 1000.0
"""No sensor topic carries more clouds a second than this: a middleware loss report above what
could have been sent since the subscription started is a counter artefact, not a loss."""


class MiddlewareLoss:
    """Per sensor: the samples the middleware reports lost (the rmw ``message_lost`` event:
    ``total_count``, cumulative, and ``total_count_change``, since the last event); free of ROS.

    The loss of an event is its change in the cumulative total (``total_count_change`` where
    the total cannot tell: the first event, a total that went down). Fast DDS has reported
    INT32_MAX (2,147,483,647) there; a change larger than the clouds that could have been sent
    since the start (MAX_SENSOR_HZ) is not counted but kept apart in ``implausible``.
    """

    def __init__(self, names: Sequence[str], clock: Any = time.monotonic) -> None:
        self.lost = dict.fromkeys(names, 0)
        self.implausible = dict.fromkeys(names, 0)
        self._total: dict[str, int] = {}
        self._clock = clock
        self._start = clock()

    def add(self, name: str, total_count: Any, total_count_change: Any) -> int:
        """One message_lost event of ``name``; returns the samples it counts as lost."""
        if name not in self.lost:
            return 0
        total = _count(total_count)
        change = _count(total_count_change)
        previous = self._total.get(name)
        if total is not None:
            self._total[name] = total
            if previous is not None and total >= previous:
                change = total - previous
        if change is None or change <= 0:
            return 0
        if change > MAX_SENSOR_HZ * (self._clock() - self._start + 1.0):
            self.implausible[name] += 1
            return 0
        self.lost[name] += change
        return change


def _count(value: Any) -> int | None:
    """An event's count field as an int (None where it is not one)."""
    try:
        return int(value)
    except (TypeError, ValueError, OverflowError):
        return None


LOSS_WARN_SHARE = 0.01
"""The node warns once per sensor when its lost clouds exceed this share of its arrivals."""
LOSS_WARN_MIN_SENT = 20
"""... judged from this many clouds sent (arrived + lost) on."""


class LossAlarm:
    """Once per sensor: the loss counters grew faster than LOSS_WARN_SHARE of the arrivals."""

    def __init__(self, names: Sequence[str]) -> None:
        self._raised = dict.fromkeys(names, False)

    def check(self, name: str, arrived: int, lost: int) -> bool:
        """True the first time ``lost`` (the larger of the two loss counters) of ``name``
        exceeds LOSS_WARN_SHARE of ``arrived``, once LOSS_WARN_MIN_SENT clouds were sent."""
        if self._raised.get(name, True) or arrived + lost < LOSS_WARN_MIN_SENT:
            return False
        if lost <= LOSS_WARN_SHARE * arrived:
            return False
        self._raised[name] = True
        return True
