"""Time in one unit: integer nanoseconds, the unit of ROS stamps, bag log times and the grouper."""

from __future__ import annotations

from typing import Any

NS_PER_S = 1_000_000_000


def seconds_to_ns(seconds: float) -> int:
    """Seconds (float) -> integer nanoseconds, rounded."""
    return int(round(seconds * NS_PER_S))


def stamp_to_ns(stamp: Any) -> int:
    """A ``builtin_interfaces/Time`` (rclpy or rosbags: ``sec``, ``nanosec``) -> nanoseconds."""
    return int(stamp.sec) * NS_PER_S + int(stamp.nanosec)


def ns_to_sec_nanosec(stamp_ns: int) -> tuple[int, int]:
    """Nanoseconds -> (sec, nanosec) of a ``builtin_interfaces/Time``."""
    return divmod(int(stamp_ns), NS_PER_S)
