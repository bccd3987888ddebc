"""What happens to each cloud as it arrives, before grouping; free of ROS.

The same for the segmenter node and ``volmap segment-bag``: :func:`admit_cloud` checks and
decodes one PointCloud2 (wrong frame, too large, malformed: dropped and counted; NaN points and
empty clouds: kept and counted). The node also counts, per sensor, the clouds that its header
stamps show were lost on the way (:class:`ArrivalMonitor`). Grouping the admitted clouds into
cycles is :mod:`volmap_ros.sync`.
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
INPUT_COUNTERS = ('wrong_frame', 'too_large', 'invalid_cloud', 'empty_cloud', 'nonfinite_points')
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
    noted: an empty cloud (the sensor is alive and saw nothing) and NaN/Inf points (filtered).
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
    if not len(transformed.points):
        admission.problem('empty_cloud', 'empty cloud (no valid points)')
    return admission


# --------------------------------------------------------------------------- arrivals

GAP_FACTOR = 1.5
"""A stamp interval above this many sensor periods means clouds were lost in between."""
MAX_GAP_S = 5.0
"""Longer gaps are an outage (a stopped sensor, a paused bag), counted once, not as losses."""


class ArrivalMonitor:
    """Per sensor: clouds that arrived, clouds lost as the header stamps show them, and the
    arrival rate; free of ROS.

    The sensor period is the median of the last 16 stamp intervals; an interval of ``k`` periods
    (``k >= GAP_FACTOR``) counts ``round(k) - 1`` lost clouds: whatever lost them (DDS, a full
    subscription queue, the publisher), they never reached the node. Time going backwards (a
    bag loop) restarts the estimate.
    """

    def __init__(self, names: Sequence[str]) -> None:
        self.arrived = dict.fromkeys(names, 0)
        self.lost = dict.fromkeys(names, 0)
        self.outages = dict.fromkeys(names, 0)
        self._last: dict[str, int] = {}
        self._intervals: dict[str, list[int]] = {name: [] for name in names}
        self._window_start = time.monotonic()
        self._window_counts = dict.fromkeys(names, 0)

    def period_ns(self, name: str) -> int | None:
        """The sensor's estimated period (None until 4 intervals were seen)."""
        intervals = self._intervals.get(name) or []
        return int(sorted(intervals)[len(intervals) // 2]) if len(intervals) >= 4 else None

    def add(self, name: str, stamp_ns: int) -> int:
        """One cloud of ``name`` arrived with header stamp ``stamp_ns``; returns the clouds lost
        just before it (0 mostly)."""
        if name not in self.arrived:
            return 0
        self.arrived[name] += 1
        self._window_counts[name] += 1
        last = self._last.get(name)
        self._last[name] = stamp_ns
        if last is None:
            return 0
        interval = stamp_ns - last
        if interval <= 0:
            if interval < 0:
                self._intervals[name].clear()
            return 0
        period = self.period_ns(name)
        lost = 0
        if period is not None and interval >= GAP_FACTOR * period:
            if interval > MAX_GAP_S * NS_PER_S:
                self.outages[name] += 1
                return 0
            lost = int(round(interval / period)) - 1
            self.lost[name] += lost
        else:
            window = self._intervals[name]
            window.append(interval)
            del window[:-16]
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
