"""The segmenter node: five LiDAR topics in, one labelled cloud per cycle on /volmap/labels.

``ros2 run volmap_ros segmenter [--print-params] --ros-args --params-file config/cocoon.yaml``

A thin rclpy shell around ROS-free parts: :class:`volmap_ros.pipeline.VolMapPipeline` (decode,
fusion, volume, network, back-projection), :class:`volmap_ros.sync.CloudGrouper` (which clouds
form a cycle) and :mod:`volmap_ros.ros.parameters` (parameters <-> config). Each sensor callback
decodes its cloud and transforms it into the vehicle frame on arrival; a cycle only concatenates,
encodes, infers and publishes. Bad input is logged (throttled, naming the topic), dropped or
filtered, and counted on /diagnostics; the node keeps running.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
import logging
import sys
import time
from typing import Any, Callable, Sequence

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
import numpy as np
import rclpy
from rclpy.event_handler import SubscriptionEventCallbacks, UnsupportedEventTypeError
from rclpy.exceptions import NameValidationException, ParameterException
from rclpy.executors import ExternalShutdownException
from rclpy.logging import get_logger
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, qos_profile_sensor_data, QoSProfile, ReliabilityPolicy
from rclpy.utilities import remove_ros_args
from sensor_msgs.msg import PointCloud2
from std_msgs.msg import Header
import yaml

from volmap_ros.arrivals import (admit_cloud, ArrivalMonitor, INPUT_COUNTERS, LOSS_WARN_SHARE,
                                 LossAlarm, MiddlewareLoss)
from volmap_ros.config import (config_to_dict, ConfigError, load_preset, parse_yaml,
                               ROS_PARAMETERS_KEY, VolMapConfig)
from volmap_ros.errors import clip_text, MAX_TEXT, VolmapError
from volmap_ros.model import resolve_weights
from volmap_ros.peers.pipeline import pipeline_from_config
from volmap_ros.pipeline import output_points, SegmentationResult, STAGES, VolMapPipeline
from volmap_ros.pointcloud import aligned_dtype, cloud_buffer, rclpy_cloud
from volmap_ros.progress import NodeRunStats
from volmap_ros.ros.parameters import command_line_overrides, declare_config, NODE_OPTIONS
from volmap_ros.ros.shutdown import ignore_further_sigint
from volmap_ros.stamps import NS_PER_S, stamp_to_ns
from volmap_ros.sync import CloudGrouper, Group
from volmap_ros.viz import packed_rgb
from volmap_ros.volume import UNLABELLED

NODE_NAME = 'volmap_segmenter'
DIAGNOSTIC_NAME = 'volmap_ros: segmenter'
HEARTBEAT_PERIOD = 1.0
"""Seconds (node clock) after which /diagnostics reports that no cycle ran."""
CYCLE_STAGES = ('sync_wait', *STAGES, 'publish')
"""Stages of a cycle's latency: waiting for the group's clouds (first arrival -> cycle start),
decoding (in the callbacks, summed), the pipeline's stages, encoding and publishing."""
WARMUP_CYCLES = 2
"""Inferences on an empty volume before subscribing."""
POLL_PERIOD_MAX = 0.01
"""Seconds: the sync timer period is timeout / 4, at most this."""

COLOURED_DTYPE = aligned_dtype([('x', '<f4'), ('y', '<f4'), ('z', '<f4'), ('rgb', '<f4'),
                                ('label', 'u1')])
"""Fields of the RViz copy on output.colored_topic: ``rgb`` packed as in PCL; naturally
aligned (label at byte 16, 3 bytes of zero padding, point_step 20)."""


# --------------------------------------------------------------------------- ROS-free helpers

def colorize(points: np.ndarray, colours: np.ndarray) -> np.ndarray:
    """Labelled points (N,) OUTPUT_DTYPE -> (N,) COLOURED_DTYPE with ``rgb`` from the label."""
    out = cloud_buffer(points.shape[0], COLOURED_DTYPE)  # zero padding; published uncopied
    for axis in 'xyz':
        out[axis] = points[axis]
    out['label'] = points['label']
    out['rgb'] = colours[points['label']].view(np.float32)
    return out


@dataclass
class CycleReport:
    """What one cycle did, for the log and /diagnostics."""

    stamp_ns: int
    latency_ms: float
    timings_ms: dict[str, float]
    points: int
    labelled: int
    missing: tuple[str, ...]
    reason: str


def diagnostic_values(report: CycleReport, counters: dict[str, int]) -> dict[str, str]:
    """Key/values of the /diagnostics status of one cycle."""
    values = {
        'latency_ms': f'{report.latency_ms:.2f}',
        **{f'{stage}_ms': f'{report.timings_ms.get(stage, 0.0):.2f}'
           for stage in CYCLE_STAGES},
        'points': str(report.points),
        'points_labelled': str(report.labelled),
        'missing_sensors': ','.join(report.missing),
        'stamp': f'{report.stamp_ns / NS_PER_S:.9f}',
        'trigger': report.reason,
    }
    values.update({key: str(value) for key, value in counters.items()})
    return values


def diagnostic_level(report: CycleReport, slow_cycle_ms: float) -> tuple[int, str]:
    """(0 OK / 1 WARN, message) of one cycle: WARN for a missing sensor or a slow cycle."""
    problems = []
    if report.missing:
        problems.append(f'missing {", ".join(report.missing)}')
    if report.latency_ms > slow_cycle_ms:
        problems.append(f'slow cycle {report.latency_ms:.1f} ms > {slow_cycle_ms:.1f} ms')
    if problems:
        return 1, '; '.join(problems)
    return 0, f'ok ({report.points} points, {report.latency_ms:.1f} ms)'


class Throttle:
    """At most one message per key and period (monotonic seconds); counts the suppressed ones."""

    def __init__(self, period: float) -> None:
        self.period = period
        self._last: dict[Any, float] = {}
        self._suppressed: dict[Any, int] = {}

    def __call__(self, key: Any) -> int | None:
        """None to stay quiet, else how many were suppressed since the last message."""
        now = time.monotonic()
        last = self._last.get(key)
        if last is not None and now - last < self.period:
            self._suppressed[key] = self._suppressed.get(key, 0) + 1
            return None
        self._last[key] = now
        return self._suppressed.pop(key, 0)


def settings_lines(config: VolMapConfig, weights: str) -> list[str]:
    """The effective settings, one line per section and per sensor (logged once at start)."""
    c = config
    lines = [
        f'rig: {len(c.sensors)} sensors {list(c.sensor_names)}, vehicle_frame {c.vehicle_frame}',
        f'classes: {list(c.class_names)}',
        f'grid: x [{c.grid.x_min}, {c.grid.x_max}] y [{c.grid.y_min}, {c.grid.y_max}] '
        f'cell {c.grid.cell_size} m -> [C, H, W] = {list(c.grid.shape)}, '
        f'azimuth fov {c.grid.azimuth_fov_deg} deg, intensity_max {c.grid.intensity_max}',
        f'model: weights {weights}, threads {c.model.threads or "all"}, '
        f'backend {c.model.backend}, precision {c.model.precision}',
        f'sync: tolerance {c.sync.tolerance} s, timeout {c.sync.timeout} s, '
        f'max_age {c.sync.max_age} s',
        f'input qos: {c.qos.profile}, depth {c.qos.depth}',
        f'output: {c.output.topic}, coloured {c.output.colored_topic}, diagnostics '
        f'/diagnostics (WARN above {c.output.slow_cycle_ms} ms), log period '
        f'{c.output.log_period} s',
    ]
    for s in c.sensors:
        lines.append(f'sensor {s.name}: {s.topic} frame {s.frame_id}, {s.layers} layers, '
                     f'translation {list(s.translation)} m, rpy {list(s.rotation_rpy_deg)} deg')
    return lines


def params_yaml(config: VolMapConfig) -> str:
    """The config as a ROS 2 params file (``/**: ros__parameters:``)."""
    return yaml.safe_dump({'/**': {ROS_PARAMETERS_KEY: config_to_dict(config)}},
                          sort_keys=False, default_flow_style=None)


# --------------------------------------------------------------------------- the node

def warn_unknown(logger: Any, unknown: Sequence[str]) -> None:
    """Warn about parameter overrides that are not in the vocabulary (probably typos)."""
    for name in unknown:
        logger.warning(f'parameter {name} is not a volmap_ros parameter; ignored')


def ros_time(ns: int) -> Time:
    """Nanoseconds -> ``builtin_interfaces/Time``."""
    return Time(sec=ns // NS_PER_S, nanosec=ns % NS_PER_S)


class SegmenterNode(Node):
    """Subscribes to the rig's topics, groups their clouds, publishes labels per cycle."""

    def __init__(self, pipeline_factory: Callable[[VolMapConfig], VolMapPipeline] | None
                 = None, argv: Sequence[str] | None = None, **node_kwargs: Any) -> None:
        super().__init__(NODE_NAME, **{**NODE_OPTIONS, **node_kwargs})
        log = self.get_logger()
        config, unknown = declare_config(self, load_preset('cocoon'), command_line_overrides(
            sys.argv if argv is None else argv, NODE_NAME))
        warn_unknown(log, unknown)
        self.config = config
        weights = str(resolve_weights(config))
        factory = pipeline_factory or pipeline_from_config  # any kind of checkpoint
        self.pipeline = factory(config)
        warmup_ms = self._warm_up()
        self.grouper = CloudGrouper.from_config(config)
        self.colours = packed_rgb(config.class_names)
        self.topic_of = {s.name: s.topic for s in config.sensors}
        self.invalid: dict[str, int] = dict.fromkeys(
            (*INPUT_COUNTERS, 'callback_errors', 'cycle_errors'), 0)
        self.arrivals = ArrivalMonitor(config.sensor_names)
        self.middleware_loss = MiddlewareLoss(config.sensor_names)
        """Per sensor: samples the middleware reported lost (the message_lost QoS event)."""
        self._loss_alarm = LossAlarm(config.sensor_names)
        self._warn_throttle = Throttle(max(config.output.log_period, 1.0))
        self._latencies: list[float] = []
        self._stage_sums: dict[str, float] = {}
        self._last_log = time.monotonic()
        self._last_cycle_clock: int | None = None
        self.cycles = 0
        self.colored_cycles = 0
        self.run_stats = NodeRunStats()
        self.started_monotonic = time.monotonic()

        output_qos = QoSProfile(depth=5, reliability=ReliabilityPolicy.RELIABLE,
                                history=HistoryPolicy.KEEP_LAST)
        self.labels_pub = self.create_publisher(PointCloud2, config.output.topic,
                                                output_qos)
        self.colored_pub = self.create_publisher(PointCloud2, config.output.colored_topic,
                                                 output_qos)
        self.diag_pub = self.create_publisher(DiagnosticArray, '/diagnostics', 10)
        if config.qos.profile == 'sensor_data':
            input_qos = QoSProfile(depth=config.qos.depth,
                                   reliability=qos_profile_sensor_data.reliability,
                                   durability=qos_profile_sensor_data.durability,
                                   history=HistoryPolicy.KEEP_LAST)
        else:
            input_qos = QoSProfile(depth=config.qos.depth,
                                   reliability=ReliabilityPolicy.RELIABLE,
                                   history=HistoryPolicy.KEEP_LAST)
        self._cloud_subs = [self._subscribe(s.name, s.topic, input_qos) for s in config.sensors]
        period = min(config.sync.timeout / 4.0, POLL_PERIOD_MAX)
        self._sync_timer = self.create_timer(period, self._on_sync_timer)
        self._heartbeat = self.create_timer(HEARTBEAT_PERIOD, self._on_heartbeat)
        for line in settings_lines(config, weights):
            log.info(line)
        log.info(f'inference engine {getattr(self.pipeline.engine, "name", "?")}, warm-up '
                 f'{warmup_ms:.1f} ms')
        choice = self.pipeline.kernel_choice  # resolved before the warm-up's cycles
        (log.warning if choice.level >= logging.WARNING else log.info)(choice.message)
        decision = getattr(self.pipeline.engine, 'decision', None)
        if decision is not None:  # which precision runs and why (measured ms, agreement)
            (log.warning if decision.fallback else log.info)(decision.line())
        log.info(f'ready: subscribed to {len(self._cloud_subs)} topics, publishing '
                 f'{config.output.topic}')

    def _subscribe(self, name: str, topic: str, qos: QoSProfile) -> Any:
        """The sensor's subscription, with the message_lost event where the RMW has it (Fast
        DDS does; elsewhere only the stamp gaps count lost clouds)."""
        def on_cloud(msg: Any) -> None:
            self._on_cloud(name, topic, msg)

        events = SubscriptionEventCallbacks(
            message_lost=lambda info: self._on_message_lost(name, info))
        try:
            return self.create_subscription(PointCloud2, topic, on_cloud, qos,
                                            event_callbacks=events)
        except UnsupportedEventTypeError:
            self.get_logger().info(f'{topic}: this RMW reports no message_lost events; lost '
                                   'clouds are counted from stamp gaps only')
            return self.create_subscription(PointCloud2, topic, on_cloud, qos)

    def _warm_up(self) -> float:
        """Run the network on an empty volume (the first call of a torch model is slow); the
        point stages' kernels are loaded first (numba: import, cache or compile), untimed."""
        self.pipeline.kernel_choice
        start = time.perf_counter()
        for _ in range(WARMUP_CYCLES):
            self.pipeline.segment({})
        return (time.perf_counter() - start) * 1000.0 / WARMUP_CYCLES

    # ------------------------------------------------------------ input

    def _warn(self, topic: str, problem: str, text: str) -> None:
        suppressed = self._warn_throttle((topic, problem))
        if suppressed is not None:
            more = f' ({suppressed} more since the last warning)' if suppressed else ''
            if len(text) > 4 * MAX_TEXT:
                text = f'{text[:4 * MAX_TEXT]}... ({len(text)} characters)'
            self.get_logger().warning(f'{topic}: {text}{more}')

    def _on_message_lost(self, name: str, info: Any) -> None:
        """The middleware lost samples of a sensor's topic (rmw message_lost event)."""
        loss = self.middleware_loss
        total = getattr(info, 'total_count', None)
        change = getattr(info, 'total_count_change', None)
        implausible = loss.implausible[name]
        count = loss.add(name, total, change)
        topic = self.topic_of[name]
        if count:
            self._warn(topic, 'dds_lost', f'{count} clouds lost by the middleware '
                       f'({loss.lost[name]} in all)')
            self._check_loss(name)
        elif loss.implausible[name] != implausible:
            self._warn(topic, 'dds_implausible', f'message_lost event with total_count '
                       f'{clip_text(total)}, total_count_change {clip_text(change)}: more '
                       'than could have been sent; not counted')

    def _check_loss(self, name: str) -> None:
        """Warn once per sensor when its clouds are lost faster than LOSS_WARN_SHARE of its
        arrivals: best-effort large clouds need the sender's transport configured too."""
        arrived = self.arrivals.arrived[name]
        lost = max(self.arrivals.lost[name], self.middleware_loss.lost[name])
        if self._loss_alarm.check(name, arrived, lost):
            self.get_logger().warning(
                f'{self.topic_of[name]}: {lost} clouds lost for {arrived} that arrived (over '
                f'{LOSS_WARN_SHARE:.0%}; lost_clouds {self.arrivals.lost[name]}, dds_lost '
                f'{self.middleware_loss.lost[name]}). Large clouds over DDS need the sender to '
                'use a profile with a large shared-memory segment and socket buffers: set '
                'FASTDDS_DEFAULT_PROFILES_FILE to share/volmap_ros/config/'
                "fastdds_large_clouds.xml in the driver's environment too (docs/node.md, "
                'Large clouds over DDS)')

    def _on_cloud(self, name: str, topic: str, msg: Any) -> None:
        try:
            self._handle_cloud(name, topic, msg)
        except Exception as exc:  # noqa: BLE001 - one bad message must not end the node
            self.invalid['callback_errors'] += 1
            self._warn(topic, type(exc).__name__, f'cloud dropped: {exc!r}')

    def _handle_cloud(self, name: str, topic: str, msg: Any) -> None:
        arrival = time.monotonic()
        now_ns = self.get_clock().now().nanoseconds
        try:
            lost = self.arrivals.add(name, stamp_to_ns(msg.header.stamp))
        except (AttributeError, TypeError, ValueError):
            lost = 0
        if lost:
            self._warn(topic, 'lost', f'{lost} clouds missing before stamp '
                       f'{stamp_to_ns(msg.header.stamp) / NS_PER_S:.3f} (stamp gap; '
                       f'{self.arrivals.lost[name]} in all): they never reached the node')
        self._check_loss(name)
        admission = admit_cloud(self.pipeline, name, msg)
        for kind, text in admission.problems:
            self._warn(topic, kind, text)
        for kind, count in admission.counts.items():
            self.invalid[kind] += count
        if admission.item is None:
            return
        stamp_ns = stamp_to_ns(msg.header.stamp)
        result = self.grouper.add(name, stamp_ns, admission.item, now_ns, arrival)
        if result.reset:
            self.get_logger().info(f'{topic}: time went backwards at stamp '
                                   f'{stamp_ns / NS_PER_S:.3f} ({self.grouper.last_reset_reason}'
                                   f'); sync state reset')
        if result.dropped:
            self._warn_dropped(topic, result.dropped, stamp_ns)
        for sensor, stamp, reason in result.released:
            self._warn_dropped(self.topic_of[sensor], reason, stamp)
        for group in result.ready:
            self._run_cycle(group)

    def _warn_dropped(self, topic: str, reason: str, stamp_ns: int) -> None:
        why = {'late': 'its cycle ran already, or it came out of order',
               'stale': f'more than sync.max_age {self.config.sync.max_age} s behind the newest',
               'duplicate': 'a second cloud of this sensor within one cycle'}.get(reason, reason)
        self._warn(topic, reason, f'cloud dropped ({reason}: {why}; stamp '
                   f'{stamp_ns / NS_PER_S:.3f})')

    def _on_sync_timer(self) -> None:
        resets = self.grouper.counters['resets']
        ready = self.grouper.poll(self.get_clock().now().nanoseconds)
        if self.grouper.counters['resets'] != resets:
            self.get_logger().info(f'time went backwards ({self.grouper.last_reset_reason}); '
                                   f'sync state reset')
        for group in ready:
            self._run_cycle(group)

    # ------------------------------------------------------------ cycle

    def _run_cycle(self, group: Group) -> None:
        try:
            self._cycle(group)
        except Exception as exc:  # noqa: BLE001 - one bad cycle must not end the node
            self.invalid['cycle_errors'] += 1
            self._warn('cycle', type(exc).__name__, f'cycle failed: {exc!r}')

    def _cycle(self, group: Group) -> None:
        sync_wait_ms = (time.monotonic() - group.first_arrival_monotonic) * 1000.0
        clouds = {name: item.points for name, item in group.clouds.items()}
        result: SegmentationResult = self.pipeline.segment(clouds)
        start = time.perf_counter()
        header = Header(stamp=ros_time(group.stamp_ns), frame_id=self.config.vehicle_frame)
        points = output_points(result)
        # The fused points are finite (decode drops NaN/Inf), so is_dense need not be computed.
        self.labels_pub.publish(rclpy_cloud(points, header, is_dense=True))
        if self.colored_pub.get_subscription_count() > 0:
            self.colored_pub.publish(rclpy_cloud(colorize(points, self.colours), header,
                                                 is_dense=True))
            self.colored_cycles += 1
        timings = {'sync_wait': sync_wait_ms,
                   'decode': sum(item.decode_ms for item in group.clouds.values()),
                   **result.timings_ms,
                   'publish': (time.perf_counter() - start) * 1000.0}
        latency_ms = (time.monotonic() - group.first_arrival_monotonic) * 1000.0
        report = CycleReport(group.stamp_ns, latency_ms, timings, len(points),
                             int(np.count_nonzero(result.labels != UNLABELLED)),
                             result.missing_sensors, group.reason)
        self.cycles += 1
        self._last_cycle_clock = self.get_clock().now().nanoseconds
        self._publish_diagnostics(report)
        self._log_status(report)

    # ------------------------------------------------------------ health

    def counters(self) -> dict[str, int]:
        """Cycle, sync, input and loss counters since the start: ``lost_clouds`` (stamp gaps,
        per sensor as ``lost.<name>``) and ``dds_lost`` (the middleware's message_lost)."""
        lost = {f'lost.{name}': count for name, count in self.arrivals.lost.items()}
        return {'cycles': self.cycles, 'colored_cycles': self.colored_cycles,
                **self.grouper.counters, **self.invalid,
                'lost_clouds': sum(self.arrivals.lost.values()),
                'dds_lost': sum(self.middleware_loss.lost.values()), **lost,
                **{f'arrived.{name}': count for name, count in self.arrivals.arrived.items()}}

    def _publish_diagnostics(self, report: CycleReport) -> None:
        level, message = diagnostic_level(report, self.config.output.slow_cycle_ms)
        self._send_status(level, message, diagnostic_values(report, self.counters()))

    def _send_status(self, level: int, message: str, values: dict[str, str]) -> None:
        status = DiagnosticStatus(
            level=bytes([level]), name=DIAGNOSTIC_NAME, message=message,
            hardware_id=self.get_fully_qualified_name(),
            values=[KeyValue(key=k, value=v) for k, v in values.items()])
        array = DiagnosticArray(status=[status])
        array.header.stamp = self.get_clock().now().to_msg()
        self.diag_pub.publish(array)

    def _on_heartbeat(self) -> None:
        now = self.get_clock().now().nanoseconds
        last = self._last_cycle_clock
        if last is not None and now - last < HEARTBEAT_PERIOD * NS_PER_S:
            return
        idle = 'no cycle yet' if last is None else (
            f'no cycle for {(now - last) / NS_PER_S:.1f} s')
        self._send_status(1, f'{idle}: waiting for clouds on '
                          f'{", ".join(s.topic for s in self.config.sensors)}',
                          {key: str(value) for key, value in self.counters().items()})

    def _log_status(self, report: CycleReport) -> None:
        self._latencies.append(report.latency_ms)
        self.run_stats.add(report.latency_ms)
        for stage, ms in report.timings_ms.items():
            self._stage_sums[stage] = self._stage_sums.get(stage, 0.0) + ms
        now = time.monotonic()
        if now - self._last_log < self.config.output.log_period:
            return
        count = len(self._latencies)
        latencies = np.asarray(self._latencies)
        stages = ', '.join(f'{stage} {total / count:.1f}'
                           for stage, total in self._stage_sums.items())
        counters = self.counters()
        dropped = {k: v for k, v in counters.items()
                   if v and (k.startswith('dropped') or k in self.invalid
                             or k in ('lost_clouds', 'dds_lost') or k.startswith('lost.'))}
        rates = ', '.join(f'{name} {hz:.1f}' + (f'/{expected:.1f}' if expected else '')
                          for name, hz in self.arrivals.rates().items()
                          for expected in (self.arrivals.expected_hz(name),))
        self.get_logger().info(
            f'{count} cycles in {now - self._last_log:.1f} s: latency mean '
            f'{latencies.mean():.1f} ms, max {latencies.max():.1f} ms; stages (ms) '
            f'{stages}; last {report.points} points, missing {list(report.missing)}; '
            f'totals cycles {counters["cycles"]} partial {counters["partial"]} '
            f'resets {counters["resets"]}; arrivals Hz (got/stamps say) {rates}; '
            f'dropped {dropped}')
        self._latencies.clear()
        self._stage_sums.clear()
        self._last_log = now


def _parse_args(argv: Sequence[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        prog='segmenter',
        description="VolMap segmenter: fuses the rig's LiDAR topics and publishes per-point "
                    'labels. Settings are ROS parameters: --ros-args --params-file FILE or '
                    '-p NAME:=VALUE (see the README, Parameters).')
    parser.add_argument('--print-params', action='store_true',
                        help='print the effective settings as a ROS 2 params file and exit '
                             '(no weights loaded, nothing subscribed)')
    return parser.parse_args(list(argv))


def _one_line(error: BaseException) -> str:
    text = ' '.join(str(error).split()) or type(error).__name__
    return text if len(text) <= 4 * MAX_TEXT else text[:4 * MAX_TEXT] + '...'


def check_params_files(argv: Sequence[str]) -> str:
    """'' if every ``--params-file`` of the ``--ros-args`` is a readable ROS 2 parameters file,
    else one line saying which is not and why (rcl's own error is a multi-line dump)."""
    items = list(argv)
    for index, item in enumerate(items[:-1]):
        if item != '--params-file':
            continue
        path = items[index + 1]
        try:
            with open(path) as stream:
                text = stream.read()
        except OSError as error:
            return f'--params-file {path}: cannot be read ({error.strerror or error})'
        except UnicodeDecodeError as error:
            return f'--params-file {path}: not valid YAML: {_one_line(error)}'
        try:
            document = parse_yaml(text, f'--params-file {path}')
        except ConfigError as error:
            return _one_line(error)
        if not isinstance(document, dict) or not document or not all(
                isinstance(section, dict) and ROS_PARAMETERS_KEY in section
                for section in document.values()):
            return (f'--params-file {path}: not a ROS 2 parameters file (expected node names, '
                    f'e.g. /**, each with a {ROS_PARAMETERS_KEY} section)')
    return ''


def main(args: Sequence[str] | None = None) -> int:
    """``ros2 run volmap_ros segmenter``: 0 after a clean shutdown, 1 on a start-up error."""
    argv = list(sys.argv if args is None else args)
    problem = check_params_files(argv)
    if problem:
        get_logger(NODE_NAME).fatal(f'cannot start: {problem}')
        return 1
    try:
        options = _parse_args(remove_ros_args(argv)[1:])
        rclpy.init(args=argv)
    except Exception as exc:  # noqa: BLE001 - rcl reports bad arguments as a bare RCLError
        get_logger(NODE_NAME).fatal(f'cannot start: bad --ros-args: {_one_line(exc)}')
        return 1
    node = None
    try:
        if options.print_params:
            node = Node(NODE_NAME, start_parameter_services=False, **NODE_OPTIONS)
            config, unknown = declare_config(node, load_preset('cocoon'),
                                             command_line_overrides(argv, NODE_NAME))
            warn_unknown(node.get_logger(), unknown)
            sys.stdout.write(params_yaml(config))
            sys.stdout.flush()
            return 0
        node = SegmenterNode(argv=argv)
        rclpy.spin(node)
    except (VolmapError, NameValidationException, ParameterException) as exc:
        get_logger(NODE_NAME).fatal(f'cannot start: {_one_line(exc)}')
        return 1
    except (KeyboardInterrupt, ExternalShutdownException):
        ignore_further_sigint()  # the second one, which ros2 launch forwards
    except Exception:  # noqa: BLE001 - rcl's bare RCLError
        if rclpy.ok():
            raise
        # SIGINT shut the context down between two of the executor's waits: a shutdown too.
        ignore_further_sigint()
    finally:
        summary = (node.run_stats.line(node.counters(), time.monotonic() - node.started_monotonic)
                   if isinstance(node, SegmenterNode) else None)
        if node is not None:
            node.destroy_node()
        if summary:  # after destroy_node: not to /rosout, whose context SIGINT has shut down
            get_logger(NODE_NAME).info(summary)
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
