"""The replay node: plays a rosbag2 bag onto its topics with the recorded timing, and /clock.

``ros2 run volmap_ros replay BAG [--rate R] [--loop] [--start-offset S] [--topics T ...]``

A stand-in for ``ros2 bag play --clock`` on machines without rosbag2, written with ``rosbags`` and
rclpy. Messages are published as the bag stores them (serialized CDR, no decode), at their
recorded log times scaled by ``--rate``, reliable, transient local where the recording offered it
(``/tf_static``). ``/clock`` (``rosgraph_msgs/Clock``) carries the bag's time, published before
every message and at ``--clock-rate`` Hz in between, so that nodes run with
``use_sim_time:=true`` see the recorded timeline; between loop passes and after the last message
it runs on for ``--loop-gap`` / ``--linger`` seconds (so the last cycles' timeouts expire), then
a loop jumps it back to the start. Topics whose message type has no Python package on this
machine are skipped with a warning.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass, field
import importlib
from pathlib import Path
import sys
import time
from typing import Any, Iterator, Sequence

from builtin_interfaces.msg import Time
import rclpy
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from rclpy.utilities import remove_ros_args
from rosbags.rosbag2 import Reader, ReaderError
from rosgraph_msgs.msg import Clock

from volmap_ros.bagio import check_bag_path
from volmap_ros.errors import VolmapError
from volmap_ros.ros.shutdown import ignore_further_sigint
from volmap_ros.stamps import NS_PER_S, ns_to_sec_nanosec

NODE_NAME = 'volmap_replay'
LATCHED_TOPICS = ('/tf_static',)
"""Topics published transient-local when the bag recorded no QoS for them."""
SETTLE_S = 0.5
"""After the wait for subscribers, the time their side of the discovery may still take: a
subscriber learns of the publisher after the publisher learns of it, and DDS drops what reaches
it before (a best-effort node lost the first frame of a bag without this)."""


class ReplayError(VolmapError, RuntimeError):
    """The bag cannot be opened or holds nothing to play."""


def message_class(msgtype: str) -> type | None:
    """``sensor_msgs/msg/PointCloud2`` -> the rclpy message class, None if not installed."""
    parts = msgtype.split('/')
    if len(parts) != 3:
        return None
    package, kind, name = parts
    try:
        return getattr(importlib.import_module(f'{package}.{kind}'), name)
    except (ImportError, AttributeError):
        return None


def publisher_qos(connection: Any, options: argparse.Namespace) -> QoSProfile:
    """The QoS to publish a bag topic with: reliable, keep last ``--qos-depth``, and transient
    local where the recording offered it (``/tf_static``) or, without a recorded profile, for
    LATCHED_TOPICS. Reliable publishers serve best-effort subscribers as well."""
    profiles = getattr(getattr(connection, 'ext', None), 'offered_qos_profiles', None) or []
    if profiles:
        latched = any(getattr(p.durability, 'name', '') == 'TRANSIENT_LOCAL' for p in profiles)
    else:
        latched = connection.topic in LATCHED_TOPICS
    depth = max([options.qos_depth] + [int(getattr(p, 'depth', 0)) for p in profiles])
    return QoSProfile(depth=depth, history=HistoryPolicy.KEEP_LAST,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=(DurabilityPolicy.TRANSIENT_LOCAL if latched
                                  else DurabilityPolicy.VOLATILE))


@dataclass
class PlaybackStats:
    """What a playback did: counts and how far behind schedule messages went out."""

    published: dict[str, int] = field(default_factory=dict)
    loops: int = 0
    max_lag_ms: float = 0.0
    lag_sum_ms: float = 0.0
    wall_s: float = 0.0

    @property
    def total(self) -> int:
        return sum(self.published.values())

    @property
    def frames(self) -> int:
        """Frames played: the message count of the busiest topic (one per sensor and frame)."""
        return max(self.published.values(), default=0)

    def summary(self) -> str:
        mean = self.lag_sum_ms / self.total if self.total else 0.0
        topics = ', '.join(f'{topic} {count}' for topic, count in self.published.items())
        rate = self.frames / self.wall_s if self.wall_s > 0 else 0.0
        return (f'{self.frames} frames in {self.wall_s:.1f} s ({rate:.1f} frames/s); '
                f'published {self.total} messages in {self.wall_s:.2f} s over {self.loops} '
                f'pass(es); lag behind schedule mean {mean:.2f} ms, max {self.max_lag_ms:.2f} ms'
                f'; {topics}')


def _parse_args(argv: Sequence[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        prog='replay', description='Play a rosbag2 bag (MCAP or sqlite3) with /clock.')
    parser.add_argument('bag', type=Path,
                        help='bag folder (with metadata.yaml) or a bare .mcap file')
    parser.add_argument('--rate', type=float, default=1.0,
                        help='playback speed factor (default 1.0 = recorded timing)')
    parser.add_argument('--loop', action='store_true', help='start over at the end, forever')
    parser.add_argument('--loops', type=int, default=1, metavar='N',
                        help='play the bag N times (default 1; --loop: forever)')
    parser.add_argument('--loop-gap', type=float, default=0.1, metavar='S',
                        help='between passes, S seconds with /clock running on from the last '
                             'message before it jumps back (default 0.1)')
    parser.add_argument('--start-offset', type=float, default=0.0, metavar='S',
                        help='skip the first S seconds of the bag')
    parser.add_argument('--topics', nargs='+', metavar='TOPIC',
                        help='play only these topics (default: all)')
    parser.add_argument('--exclude-topics', nargs='+', default=[], metavar='TOPIC',
                        help='do not play these topics')
    parser.add_argument('--no-clock', action='store_true', help='do not publish /clock')
    parser.add_argument('--clock-rate', type=float, default=100.0, metavar='HZ',
                        help='/clock messages per second between messages (default 100)')
    parser.add_argument('--wait-for-subscribers', type=float, default=0.0, metavar='S',
                        help='before playing, wait up to S seconds until every topic of '
                             '--wait-topics has a subscriber; if one has none by then, play '
                             'nothing and exit with status 1')
    parser.add_argument('--wait-topics', nargs='+', metavar='TOPIC',
                        help='the topics --wait-for-subscribers waits for (default: every '
                             'played topic, and /clock); an argument may hold several, '
                             'separated by spaces (as a launch substitution gives them)')
    parser.add_argument('--delay', type=float, default=0.0, metavar='S',
                        help='sleep S seconds before playing (after the wait)')
    parser.add_argument('--linger', type=float, default=0.5, metavar='S',
                        help='after the last message, keep the publishers S seconds (so that '
                             'reliable subscribers get everything) and /clock running on from '
                             'the last message time, as if the bag went on silently (default '
                             '0.5)')
    parser.add_argument('--qos-depth', type=int, default=10, help='publisher history depth')
    options = parser.parse_args(list(argv))
    if options.wait_topics:
        options.wait_topics = [topic for item in options.wait_topics for topic in item.split()]
    if options.rate <= 0.0:
        parser.error('--rate must be > 0')
    if options.clock_rate <= 0.0:
        parser.error('--clock-rate must be > 0')
    if options.loops < 1:
        parser.error('--loops must be >= 1')
    if options.loop_gap < 0.0 or options.linger < 0.0:
        parser.error('--loop-gap and --linger must be >= 0')
    if options.start_offset < 0.0:
        parser.error('--start-offset must be >= 0')
    return options


class BagPlayer:
    """Publishes a bag's messages on ``node`` with their recorded timing."""

    def __init__(self, node: Node, reader: Reader, options: argparse.Namespace) -> None:
        self.node = node
        self.reader = reader
        self.options = options
        log = node.get_logger()
        wanted = set(options.topics) if options.topics else None
        self.connections = []
        self.publishers: dict[int, Any] = {}
        by_topic: dict[str, Any] = {}
        for connection in reader.connections:
            topic = connection.topic
            if (wanted is not None and topic not in wanted) or topic in options.exclude_topics:
                continue
            cls = message_class(connection.msgtype)
            if cls is None:
                log.warning(f'{topic}: message type {connection.msgtype} is not installed '
                            f'here; skipped')
                continue
            if topic not in by_topic:
                by_topic[topic] = node.create_publisher(cls, topic,
                                                        publisher_qos(connection, options))
            self.publishers[connection.id] = by_topic[topic]
            self.connections.append(connection)
        if wanted:
            for topic in sorted(wanted - {c.topic for c in reader.connections}):
                log.warning(f'{topic}: not in the bag')
        if not self.connections:
            raise ReplayError(f'{options.bag}: nothing to play (topics in the bag: '
                              f'{sorted({c.topic for c in reader.connections})})')
        self.topics = by_topic
        self.clock_pub = None
        if not options.no_clock:
            self.clock_pub = node.create_publisher(
                Clock, '/clock', QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
        self.stats = PlaybackStats()
        self._last_clock: int | None = None
        self._last_message_ns: int | None = None

    def wait_for_subscribers(self, timeout: float, topics: Sequence[str] | None = None
                             ) -> list[str]:
        """Wait until each of ``topics`` (default: every played topic and /clock) has a
        subscriber, then SETTLE_S; the topics still without one after ``timeout`` (empty: none).

        A topic of ``topics`` that is not played is left out, with a warning; ReplayError if
        none of them is played (nothing to wait for: a bag of another rig).
        """
        deadline = time.monotonic() + timeout
        publishers = dict(self.topics)
        if self.clock_pub is not None:
            publishers['/clock'] = self.clock_pub
        if topics:
            unknown = sorted(set(topics) - set(publishers))
            if unknown:
                self.node.get_logger().warning(f'--wait-topics {unknown}: not played')
            inputs = set(topics) - {'/clock'}
            if inputs and inputs <= set(unknown):
                raise ReplayError(f'--wait-topics {sorted(inputs)}: none is played (played: '
                                  f'{sorted(self.topics)})')
            publishers = {t: p for t, p in publishers.items() if t in topics}
        while True:
            missing = [t for t, pub in publishers.items() if pub.get_subscription_count() == 0]
            if not missing:
                time.sleep(SETTLE_S)
                return missing
            if time.monotonic() >= deadline:
                return missing
            time.sleep(0.02)

    def _publish_clock(self, bag_ns: int) -> None:
        if self.clock_pub is None:
            return
        if self._last_clock is not None and bag_ns < self._last_clock:
            bag_ns = self._last_clock
        self._last_clock = bag_ns
        sec, nanosec = ns_to_sec_nanosec(bag_ns)
        self.clock_pub.publish(Clock(clock=Time(sec=sec, nanosec=nanosec)))

    def _messages(self, start_ns: int) -> Iterator[tuple[Any, int, bytes]]:
        return self.reader.messages(connections=self.connections, start=start_ns)

    def play_once(self) -> None:
        """One pass over the bag (from the start offset), in real time scaled by the rate."""
        rate = self.options.rate
        start_ns = self.reader.start_time + int(self.options.start_offset * NS_PER_S)
        clock_period = 1.0 / self.options.clock_rate
        self._last_clock = None  # a loop may jump back
        self._publish_clock(start_ns)
        wall_start = time.monotonic()
        next_tick = wall_start + clock_period
        for connection, log_ns, raw in self._messages(start_ns):
            target = wall_start + (log_ns - start_ns) / NS_PER_S / rate
            while True:
                now = time.monotonic()
                if now >= target:
                    break
                if self.clock_pub is not None and now >= next_tick:
                    self._publish_clock(start_ns + int((now - wall_start) * rate * NS_PER_S))
                    next_tick += clock_period * max(1, int((now - next_tick) / clock_period))
                wake = min(target, next_tick) if self.clock_pub is not None else target
                time.sleep(max(0.0, wake - now))
                if not rclpy.ok():
                    return
            self._publish_clock(log_ns)
            self.publishers[connection.id].publish(bytes(raw))
            self._last_message_ns = log_ns
            lag_ms = max(0.0, (time.monotonic() - target) * 1000.0)
            self.stats.max_lag_ms = max(self.stats.max_lag_ms, lag_ms)
            self.stats.lag_sum_ms += lag_ms
            self.stats.published[connection.topic] = (
                self.stats.published.get(connection.topic, 0) + 1)
        self.stats.loops += 1

    def linger(self, seconds: float) -> None:
        """Keep publishing /clock for ``seconds`` (at the rate), on from the last message."""
        start = time.monotonic()
        end = start + seconds
        origin = self._last_message_ns
        period = 1.0 / self.options.clock_rate
        while True:
            now = time.monotonic()
            if now >= end:
                return
            if self.clock_pub is not None and origin is not None:
                self._publish_clock(origin + int((now - start) * self.options.rate * NS_PER_S))
            time.sleep(min(period, end - now))

    def play(self) -> PlaybackStats:
        start = time.monotonic()
        try:
            self.play_once()
            while rclpy.ok() and (self.options.loop or self.stats.loops < self.options.loops):
                self.linger(self.options.loop_gap)
                self.play_once()
        finally:
            self.stats.wall_s = time.monotonic() - start
        return self.stats


def main(args: Sequence[str] | None = None) -> int:
    """``ros2 run volmap_ros replay BAG``: 0 when the bag was played, 1 if it cannot be."""
    argv = list(sys.argv if args is None else args)
    options = _parse_args(remove_ros_args(argv)[1:])
    # Ctrl-C is a KeyboardInterrupt in the sleeps of the playback loop, not a context shutdown
    # between a check and a publish.
    rclpy.init(args=argv, signal_handler_options=SignalHandlerOptions.NO)
    node = Node(NODE_NAME)
    log = node.get_logger()
    player = None
    try:
        with Reader(check_bag_path(options.bag)) as reader:
            player = BagPlayer(node, reader, options)
            log.info(f'{options.bag}: {len(player.topics)} topics, '
                     f'{reader.duration / NS_PER_S:.2f} s, rate {options.rate}, '
                     f'{"loop" if options.loop else f"{options.loops} pass(es)"}, clock '
                     f'{"off" if options.no_clock else f"{options.clock_rate:g} Hz"}')
            if options.wait_for_subscribers > 0.0:
                missing = player.wait_for_subscribers(options.wait_for_subscribers,
                                                      options.wait_topics)
                if missing:
                    log.error(f'no subscriber on {missing} after '
                              f'{options.wait_for_subscribers:g} s: nothing played')
                    return 1
            if options.delay > 0.0:
                time.sleep(options.delay)
            stats = player.play()
            log.info(stats.summary())
            player.linger(options.linger)
    except (ReplayError, ReaderError, OSError) as exc:
        log.fatal(f'cannot play {options.bag}: {exc}')
        return 1
    except KeyboardInterrupt:
        ignore_further_sigint()  # the second one, which ros2 launch forwards
        if player is not None:
            log.info(f'interrupted: {player.stats.summary()}')
        return 0
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
