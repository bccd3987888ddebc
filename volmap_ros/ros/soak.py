"""Soak the segmenter: clouds of the rig at a fixed rate for minutes, over real DDS.

``python -m volmap_ros.ros.soak --minutes M --rate HZ`` (or ``volmap soak``) starts the
segmenter as a subprocess with a preset, publishes one cloud per sensor per cycle (best effort,
as drivers do; ``--points`` per sensor), and prints every report period: cycles sent, outputs
received (outputs per cycle), the node's latency percentiles (from /diagnostics), its loss
counters (``lost_clouds``: stamp gaps, ``dds_lost``: the middleware's message_lost), and the
node's resident memory at start, middle and end. The Fast DDS profile
``config/fastdds_large_clouds.xml`` is used unless ``--no-profile`` (or the environment already
names one). Exit status 0 when at least ``--min-delivery`` of the cycles gave an output.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
import subprocess
import sys
import time
from typing import Any, Sequence

import numpy as np
import rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import PointCloud2
from std_msgs.msg import Header

from volmap_ros.config import config_dir, load_preset, preset_path
from volmap_ros.pointcloud import rclpy_cloud
from volmap_ros.ros.dds_check import CLOUD_DTYPE, input_qos
from volmap_ros.stamps import NS_PER_S, ns_to_sec_nanosec

PROFILE_NAME = 'fastdds_large_clouds.xml'
PROFILE_VARIABLES = ('FASTDDS_DEFAULT_PROFILES_FILE', 'FASTRTPS_DEFAULT_PROFILES_FILE')


def rss_mb(pid: int) -> float:
    """Resident memory of process ``pid`` in MB (0 when it is gone)."""
    try:
        for line in Path(f'/proc/{pid}/status').read_text().splitlines():
            if line.startswith('VmRSS:'):
                return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return 0.0


def sensor_cloud(points: int, rng: np.random.Generator) -> np.ndarray:
    """(points,) CLOUD_DTYPE returns around a sensor, most inside the ROI."""
    cloud = np.zeros(points, CLOUD_DTYPE)
    cloud['x'] = rng.uniform(0.5, 40.0, points)
    cloud['y'] = rng.uniform(-20.0, 20.0, points)
    cloud['z'] = rng.uniform(-1.5, 1.5, points)
    cloud['intensity'] = rng.uniform(0.0, 1.0, points)
    return cloud


def percentiles(values: Sequence[float]) -> str:
    if not values:
        return 'p50 - p95 - p99 - max -'
    p50, p95, p99 = np.percentile(values, [50, 95, 99])
    return f'p50 {p50:.1f} p95 {p95:.1f} p99 {p99:.1f} max {max(values):.1f} ms'


def environment(profile: bool) -> dict[str, str]:
    """The segmenter's environment: this one, plus the shipped Fast DDS profile."""
    env = dict(os.environ)
    if profile and not any(env.get(name) for name in PROFILE_VARIABLES):
        path = str(config_dir() / PROFILE_NAME)
        env.update(dict.fromkeys(PROFILE_VARIABLES, path))
    return env


def soak(options: argparse.Namespace) -> int:
    config = load_preset(options.preset)
    command = [sys.executable, '-m', 'volmap_ros.ros.segmenter', '--ros-args',
               '--params-file', str(preset_path(options.preset))]
    for assignment in ([f'model.weights:={options.weights}'] if options.weights else []) + \
            list(options.param):
        command += ['-p', assignment]
    env = environment(not options.no_profile)
    os.environ.update({k: v for k, v in env.items() if k in PROFILE_VARIABLES})
    log = open(options.log, 'w') if options.log else subprocess.DEVNULL
    node_process = subprocess.Popen(command, env=env, stdout=log, stderr=subprocess.STDOUT)
    rclpy.init()
    node = rclpy.create_node('volmap_soak')
    try:
        return _run(options, config, node, node_process)
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
        if node_process.poll() is None:
            node_process.terminate()
            try:
                node_process.wait(10)
            except subprocess.TimeoutExpired:
                node_process.kill()
        if log is not subprocess.DEVNULL:
            log.close()


def _run(options: argparse.Namespace, config: Any, node: Any, process: subprocess.Popen
         ) -> int:
    from diagnostic_msgs.msg import DiagnosticArray

    pubs = {s.name: node.create_publisher(PointCloud2, s.topic, input_qos())
            for s in config.sensors}
    outputs: list[float] = []
    latencies: list[float] = []
    counters: dict[str, str] = {}

    def on_diagnostics(msg: Any) -> None:
        for status in msg.status:
            values = {kv.key: kv.value for kv in status.values}
            if 'latency_ms' in values:
                latencies.append(float(values['latency_ms']))
            counters.update(values)

    node.create_subscription(PointCloud2, config.output.topic,
                             lambda _msg: outputs.append(time.monotonic()),
                             QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
    node.create_subscription(DiagnosticArray, '/diagnostics', on_diagnostics, 50)
    rng = np.random.default_rng(0)
    clouds = {s.name: sensor_cloud(options.points, rng) for s in config.sensors}
    deadline = time.monotonic() + 120.0
    while not all(p.get_subscription_count() for p in pubs.values()):
        if process.poll() is not None or time.monotonic() > deadline:
            print(f'soak: the segmenter did not subscribe (exit {process.poll()}); see '
                  f'{options.log or "--log"}', file=sys.stderr)
            return 2
        rclpy.spin_once(node, timeout_sec=0.1)
    end_spin = time.monotonic() + 1.0
    while time.monotonic() < end_spin:
        rclpy.spin_once(node, timeout_sec=0.05)
    total_s = options.minutes * 60.0
    report_s = options.report or max(5.0, total_s / 10.0)
    period = 1.0 / options.rate
    cycles = int(total_s * options.rate)
    print(f'soak: {options.preset}, {len(pubs)} sensors x {options.points} points at '
          f'{options.rate:g} Hz for {total_s:.0f} s ({cycles} cycles); Fast DDS profile '
          f'{os.environ.get(PROFILE_VARIABLES[0]) or "none (built-in transports)"}')
    rss = {'start': rss_mb(process.pid)}
    print(f'rss start {rss["start"]:.0f} MB')
    begin = time.monotonic()
    next_report = begin + report_s
    sent_at_report = outputs_at_report = latencies_at_report = 0
    for index in range(cycles):
        stamp = time.time_ns()
        for sensor in config.sensors:
            header = Header(frame_id=sensor.frame_id)
            header.stamp.sec, header.stamp.nanosec = ns_to_sec_nanosec(
                stamp + int(sensor.stamp_offset * NS_PER_S))
            pubs[sensor.name].publish(rclpy_cloud(clouds[sensor.name], header, is_dense=True))
        if 'middle' not in rss and index >= cycles // 2:
            rss['middle'] = rss_mb(process.pid)
        tick = begin + (index + 1) * period
        while True:
            left = tick - time.monotonic()
            rclpy.spin_once(node, timeout_sec=max(0.0, min(left, 0.01)))
            if left <= 0:
                break
        if time.monotonic() >= next_report or index == cycles - 1:
            sent = index + 1 - sent_at_report
            got = len(outputs) - outputs_at_report
            print(f't {time.monotonic() - begin:6.1f} s: {sent} cycles sent, {got} outputs '
                  f'({got / max(sent, 1):.3f} per cycle); latency '
                  f'{percentiles(latencies[latencies_at_report:])}; lost_clouds '
                  f'{counters.get("lost_clouds", "?")}, dds_lost {counters.get("dds_lost", "?")}'
                  f'; rss {rss_mb(process.pid):.0f} MB', flush=True)
            sent_at_report, outputs_at_report = index + 1, len(outputs)
            latencies_at_report = len(latencies)
            next_report += report_s
        if process.poll() is not None:
            print(f'soak: the segmenter exited with {process.returncode}', file=sys.stderr)
            return 2
    settle = time.monotonic() + 2.0
    while time.monotonic() < settle:
        rclpy.spin_once(node, timeout_sec=0.05)
    rss['end'] = rss_mb(process.pid)
    delivered = len(outputs) / max(cycles, 1)
    arrived = {k: v for k, v in counters.items() if k.startswith('arrived.')}
    print(f'rss start {rss["start"]:.0f} MB, middle {rss.get("middle", 0):.0f} MB, end '
          f'{rss["end"]:.0f} MB')
    print(f'total: {cycles} cycles sent, {len(outputs)} outputs ({delivered:.3f} per cycle); '
          f'latency {percentiles(latencies)}; node arrivals {arrived}; lost_clouds '
          f'{counters.get("lost_clouds", "?")}, dds_lost {counters.get("dds_lost", "?")}')
    return 0 if delivered >= options.min_delivery else 1


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of the soak (``volmap soak`` forwards its arguments to them)."""
    parser.add_argument('--minutes', type=float, default=1.0, help='duration (default 1)')
    parser.add_argument('--rate', type=float, default=10.0, help='cycles per second (10)')
    parser.add_argument('--preset', default='kitti', help='rig preset or params file (kitti)')
    parser.add_argument('--points', type=int, default=120_000,
                        help='points per sensor cloud (default 120000, an HDL-64E scan)')
    parser.add_argument('--weights', default='', help='checkpoint (default: shipped)')
    parser.add_argument('-p', '--param', action='append', default=[], metavar='NAME:=VALUE',
                        help='a parameter of the segmenter')
    parser.add_argument('--report', type=float, default=0.0,
                        help='seconds between report lines (default: a tenth of the run)')
    parser.add_argument('--no-profile', action='store_true',
                        help="Fast DDS' built-in transports (to see what the profile fixes)")
    parser.add_argument('--min-delivery', type=float, default=0.99,
                        help='outputs per cycle needed for exit status 0 (default 0.99)')
    parser.add_argument('--log', default='', help="file for the segmenter's log")


def main(args: Sequence[str] | None = None, prog: str = 'soak') -> int:
    """The soak's command line; ``prog`` names it in the usage and errors (``volmap soak``)."""
    parser = argparse.ArgumentParser(prog=prog, description=__doc__.splitlines()[0])
    add_arguments(parser)
    options = parser.parse_args(list(sys.argv[1:] if args is None else args))
    if options.minutes <= 0 or options.rate <= 0 or options.points < 1:
        print(f'{prog}: --minutes, --rate and --points must be > 0', file=sys.stderr)
        return 2
    try:
        return soak(options)
    except KeyboardInterrupt:
        return 130


if __name__ == '__main__':
    sys.exit(main())
