"""``colcon build`` of the package into a temporary workspace; the installed ``segmenter`` is found
through the ament index exactly as ``ros2 run volmap_ros segmenter`` finds it, and runs."""

from __future__ import annotations

import os
from pathlib import Path
import re
import subprocess
import sys

import numpy as np
import pytest
import yaml

from helpers import NodeProcess, RosProbe, VENV
from volmap_ros.config import config_to_dict, load_preset

pytestmark = [pytest.mark.ros, pytest.mark.slow]

PYTHON_DIR = f'python{sys.version_info.major}.{sys.version_info.minor}'


def installed_env(root: Path) -> dict[str, str]:
    """The environment ``source install/setup.bash`` gives: the ament prefix and Python path of
    the workspace, the venv underneath; the source tree is not on the path."""
    install = root / 'install'
    env = dict(os.environ)
    env['AMENT_PREFIX_PATH'] = os.pathsep.join([str(install), str(VENV)])
    env['PYTHONPATH'] = str(install / 'lib' / PYTHON_DIR / 'site-packages')
    return env


def ros2_run_executable(root: Path, package: str, executable: str) -> Path:
    """What ``ros2 run PACKAGE EXECUTABLE`` runs: ``<prefix>/lib/<package>/<executable>``, the
    prefix from the ament index."""
    script = ('import sys\nfrom ament_index_python.packages import get_package_prefix\n'
              'print(get_package_prefix(sys.argv[1]))\n')
    done = subprocess.run([sys.executable, '-c', script, package], env=installed_env(root),
                          cwd=root, capture_output=True, text=True, timeout=60, check=True)
    prefix = Path(done.stdout.strip())
    assert prefix == root / 'install'
    path = prefix / 'lib' / package / executable
    assert path.is_file() and os.access(path, os.X_OK), f'{path} is not an executable file'
    return path


def test_build_installs_the_executables_and_the_presets(workspace: Path) -> None:
    share = workspace / 'install' / 'share' / 'volmap_ros'
    assert (share / 'package.xml').is_file()
    assert (share / 'config' / 'cocoon.yaml').is_file()
    assert (share / 'config' / 'fastdds_large_clouds.xml').is_file()
    assert (workspace / 'install' / 'share' / 'ament_index' / 'resource_index' / 'packages'
            / 'volmap_ros').is_file()
    for executable in ('segmenter', 'replay', 'volmap'):
        ros2_run_executable(workspace, 'volmap_ros', executable)


def test_installed_segmenter_prints_the_shipped_settings(workspace: Path) -> None:
    segmenter = ros2_run_executable(workspace, 'volmap_ros', 'segmenter')
    done = subprocess.run([str(segmenter), '--print-params'], env=installed_env(workspace),
                          cwd=workspace, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    document = yaml.safe_load(done.stdout)
    assert document['/**']['ros__parameters'] == config_to_dict(load_preset('cocoon'))


def test_installed_segmenter_labels_a_frame_with_the_default_qos(
        workspace: Path, weights_path: Path, ros_probe: RosProbe) -> None:
    """The installed node, the shipped params file, sensor-data (best effort) input QoS: a frame
    published here comes back labelled; SIGINT ends it with status 0."""
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import PointCloud2
    from std_msgs.msg import Header

    from volmap_ros.pointcloud import rclpy_cloud, read_points
    from volmap_ros.ros.segmenter import ros_time

    segmenter = ros2_run_executable(workspace, 'volmap_ros', 'segmenter')
    params = workspace / 'install' / 'share' / 'volmap_ros' / 'config' / 'cocoon.yaml'
    process = NodeProcess([str(segmenter), '--ros-args', '--params-file', str(params),
                           '-p', f'model.weights:={weights_path}', '-p', 'model.threads:=1',
                           '-p', 'output.topic:=/colcon_test/labels'],
                          workspace / 'segmenter.log', cwd=workspace,
                          env=installed_env(workspace))
    node = ros_probe.node
    config = load_preset('cocoon')
    qos = QoSProfile(depth=5, reliability=ReliabilityPolicy.RELIABLE)
    pubs = [node.create_publisher(PointCloud2, s.topic, qos) for s in config.sensors]
    labels: list = []
    sub = node.create_subscription(PointCloud2, '/colcon_test/labels', labels.append, qos)
    try:
        ros_probe.spin_until(lambda: all(p.get_subscription_count() for p in pubs)
                             and sub.get_publisher_count() > 0
                             and 'ready: subscribed' in process.log(), 60.0,
                             'the installed segmenter to subscribe', [process])
        log = process.log()
        assert 'ready: subscribed to 5 topics' in log and f'weights {weights_path}' in log
        # The precision line; the check frames were installed with the weights.
        assert 'precision ' in log and ' (auto): ' in log and 'no check frames' not in log
        rng = np.random.default_rng(0)
        cloud = np.zeros(500, [('x', '<f4'), ('y', '<f4'), ('z', '<f4')])
        cloud['x'] = rng.uniform(1.0, 20.0, 500)
        for attempt in range(10):  # best effort: a first sample may go before matching
            stamp = 3_000_000_000_000 + attempt * 100_000_000
            for sensor, pub in zip(config.sensors, pubs):
                pub.publish(rclpy_cloud(cloud, Header(stamp=ros_time(stamp),
                                                      frame_id=sensor.frame_id)))
            ros_probe.spin_for(0.5)
            if labels:
                break
        assert labels, f'no labels from the installed segmenter:\n{process.log()}'
        assert labels[0].header.frame_id == 'base_link'
        assert len(read_points(labels[0])) in (500 * k for k in range(1, 6))
    finally:
        for pub in pubs:
            node.destroy_publisher(pub)
        node.destroy_subscription(sub)
        status = process.stop()
    log = process.log_path.read_text()
    assert status == 0, log
    assert re.search(r'stopped after [0-9.]+ s: [1-9]\d* cycles \(\d+ complete, \d+ partial\), '
                     r'latency mean [0-9.]+ ms, max [0-9.]+ ms; dropped ', log), log[-3000:]


def test_installed_replay_runs(workspace: Path) -> None:
    replay = ros2_run_executable(workspace, 'volmap_ros', 'replay')
    done = subprocess.run([str(replay), '--help'], env=installed_env(workspace), cwd=workspace,
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 0 and '--start-offset' in done.stdout
    done = subprocess.run([str(replay), str(workspace / 'no_bag')],
                          env=installed_env(workspace), cwd=workspace, capture_output=True,
                          text=True, timeout=60)
    assert done.returncode == 1 and 'cannot play' in done.stderr


def test_installed_segmenter_without_weights_exits_non_zero(workspace: Path) -> None:
    segmenter = ros2_run_executable(workspace, 'volmap_ros', 'segmenter')
    done = subprocess.run([str(segmenter), '--ros-args', '-p',
                           f'model.weights:={workspace / "missing.pt"}'],
                          env=installed_env(workspace), cwd=workspace, capture_output=True,
                          text=True, timeout=120)
    assert done.returncode != 0
    assert 'cannot start: weights file not found' in done.stderr + done.stdout
    assert 'Traceback' not in done.stderr


def test_installed_volmap_command_runs(workspace: Path) -> None:
    """``ros2 run volmap_ros volmap ...``: the tools from the colcon install."""
    volmap = ros2_run_executable(workspace, 'volmap_ros', 'volmap')
    done = subprocess.run([str(volmap), '--help'], env=installed_env(workspace), cwd=workspace,
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert all(name in done.stdout for name in ('simulate', 'segment-bag', 'evaluate'))
