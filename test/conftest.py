"""Shared fixtures: an isolated DDS domain, a random-init checkpoint, a simulated cocoon bag, and
helpers to run the nodes as subprocesses and to talk to them from the test process."""

from __future__ import annotations

import os
from pathlib import Path
import shutil
import signal
import subprocess
import sys
import time
from typing import Any, Callable, Sequence

import pytest

REPO = Path(__file__).resolve().parent.parent
VENV = Path(sys.prefix)
WIDTHS = (12, 24, 48, 96)
BAG_FRAMES = 20
BAG_SEED = 7
PIPELINE_PARAMS = ('-p', 'model.threads:=1', '-p', 'model.backend:=eager')
"""How the nodes under test and the offline reference run the network: one thread, eager
PyTorch, so that both compute the same floats (the default ``auto`` backend is covered by the
colcon test of the installed node)."""


def _domain_id() -> int:
    """A DDS domain of this test session (1..100), from the pid unless ROS_DOMAIN_ID is set."""
    return 1 + os.getpid() % 100


@pytest.fixture(scope='session', autouse=True)
def ros_environment() -> dict[str, str]:
    """Keep every DDS participant of this session on loopback, in a domain of its own.

    Set for the test process and inherited by every subprocess: the repository on PYTHONPATH and
    the venv as an ament prefix.
    """
    values = {
        'ROS_DOMAIN_ID': os.environ.get('VOLMAP_TEST_DOMAIN_ID', str(_domain_id())),
        'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST',
        'RCUTILS_COLORIZED_OUTPUT': '0',
        'RCUTILS_LOGGING_BUFFERED_STREAM': '0',
        'PYTHONUNBUFFERED': '1',
        'PYTHONPATH': os.pathsep.join(p for p in (str(REPO), os.environ.get('PYTHONPATH'))
                                      if p),
        'AMENT_PREFIX_PATH': os.pathsep.join(
            p for p in (str(VENV), os.environ.get('AMENT_PREFIX_PATH')) if p),
    }
    saved = {key: os.environ.get(key) for key in values}
    os.environ.update(values)
    os.environ.pop('ROS_LOCALHOST_ONLY', None)
    yield values
    for key, value in saved.items():
        if value is None:
            os.environ.pop(key, None)
        else:
            os.environ[key] = value


@pytest.fixture(scope='session')
def weights_path(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A deterministic random-init cocoon checkpoint (the shipped weights do not exist yet)."""
    import torch

    from volmap_ros.config import config_to_dict, load_preset
    from volmap_ros.model import save_checkpoint, VolMapNet, VolMapNetConfig

    config = load_preset('cocoon')
    torch.manual_seed(1234)
    model = VolMapNet(VolMapNetConfig(in_channels=4, num_classes=6, widths=WIDTHS))
    path = tmp_path_factory.mktemp('weights') / 'random_cocoon.pt'
    save_checkpoint(path, model, class_names=config.class_names, rig=config_to_dict(config))
    return path


@pytest.fixture(scope='session')
def sim_bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A simulated cocoon drive of BAG_FRAMES frames at 10 Hz, as an MCAP bag folder."""
    out = tmp_path_factory.mktemp('sim') / 'cocoon'
    command = [sys.executable, '-m', 'volmap_ros.cli', 'simulate', '--rig', 'cocoon',
               '--frames', str(BAG_FRAMES), '--seed', str(BAG_SEED), '--out', str(out)]
    done = subprocess.run(command, cwd=REPO, capture_output=True, text=True, timeout=240)
    if done.returncode != 0:
        pytest.fail(f'simulate failed ({done.returncode}):\n{done.stdout[-3000:]}\n'
                    f'{done.stderr[-3000:]}')
    return out


@pytest.fixture(scope='session')
def workspace(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A colcon workspace with volmap_ros built and installed (no network, no symlinks); one per
    session, shared by test_colcon.py and test_launch_files.py."""
    colcon = shutil.which('colcon', path=str(VENV / 'bin')) or shutil.which('colcon')
    if colcon is None:
        pytest.fail('colcon is not installed (pip install colcon-common-extensions)')
    root = tmp_path_factory.mktemp('colcon_ws')
    env = dict(os.environ, PIP_NO_INDEX='1', COLCON_HOME=str(root / '.colcon'))
    env['PATH'] = os.pathsep.join([str(VENV / 'bin'), env.get('PATH', '')])
    command = [colcon, 'build', '--base-paths', str(REPO), '--build-base', str(root / 'build'),
               '--install-base', str(root / 'install'), '--merge-install',
               '--event-handlers', 'console_direct-']
    start = time.monotonic()
    done = subprocess.run(command, cwd=root, env=env, capture_output=True, text=True,
                          timeout=300)
    print(f'colcon build took {time.monotonic() - start:.1f} s')
    if done.returncode != 0:
        pytest.fail(f'colcon build failed ({done.returncode}):\n{done.stdout[-4000:]}\n'
                    f'{done.stderr[-4000:]}')
    return root


# --------------------------------------------------------------------------- processes

class NodeProcess:
    """A node running as a subprocess, its output in a log file."""

    def __init__(self, command: Sequence[str], log_path: Path, cwd: Path = REPO,
                 env: dict[str, str] | None = None) -> None:
        self.command = list(command)
        self.log_path = log_path
        self._log = open(log_path, 'w')
        self.proc = subprocess.Popen(self.command, cwd=cwd, stdout=self._log,
                                     stderr=subprocess.STDOUT, env=env,
                                     start_new_session=True)

    def alive(self) -> bool:
        return self.proc.poll() is None

    def log(self, tail: int = 4000) -> str:
        self._log.flush()
        try:
            return self.log_path.read_text()[-tail:]
        except FileNotFoundError:
            return ''

    def wait(self, timeout: float) -> int:
        try:
            return self.proc.wait(timeout)
        except subprocess.TimeoutExpired:
            pytest.fail(f'{self.command[:4]} still running after {timeout} s:\n{self.log()}')

    def stop(self, timeout: float = 10.0) -> int | None:
        """SIGINT, then SIGKILL after ``timeout``; returns the exit status."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
            try:
                self.proc.wait(timeout)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(timeout)
        self._log.close()
        return self.proc.returncode


def segmenter_command(weights: Path, *params: str, extra: Sequence[str] = ()) -> list[str]:
    """``python -m volmap_ros.segmenter_node`` with the test weights, PIPELINE_PARAMS and
    ``-p`` overrides."""
    command = [sys.executable, '-m', 'volmap_ros.segmenter_node', *extra, '--ros-args',
               '-p', f'model.weights:={weights}', *PIPELINE_PARAMS]
    for param in params:
        command += ['-p', param]
    return command


@pytest.fixture
def start_node(tmp_path: Path) -> Callable[..., NodeProcess]:
    """Start subprocesses; every one is stopped when the test ends."""
    started: list[NodeProcess] = []

    def start(command: Sequence[str], name: str = 'node', **kwargs: Any) -> NodeProcess:
        process = NodeProcess(command, tmp_path / f'{name}-{len(started)}.log', **kwargs)
        started.append(process)
        return process

    yield start
    for process in reversed(started):
        process.stop()


# --------------------------------------------------------------------------- the test process

class RosProbe:
    """The test process's own rclpy node: publishes inputs, collects outputs, spins."""

    def __init__(self) -> None:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor

        self.rclpy = rclpy
        self.context = rclpy.context.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node(f'volmap_test_probe_{os.getpid()}', context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def spin_for(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=min(0.01, max(0.0, end - time.monotonic())))

    def spin_until(self, predicate: Callable[[], bool], timeout: float,
                   what: str | Callable[[], str], processes: Sequence[NodeProcess] = ()) -> None:
        """Spin until ``predicate()``; fail naming ``what`` (a string, or a callable giving one
        at the time of failure) with the processes' logs if it does not come."""
        end = time.monotonic() + timeout
        while not predicate():
            if callable(what) and (not all(p.alive() for p in processes)
                                   or time.monotonic() > end):
                what = what()
            for process in processes:
                if not process.alive():
                    pytest.fail(f'{what}: {process.command[:4]} exited with '
                                f'{process.proc.returncode}:\n{process.log()}')
            if time.monotonic() > end:
                logs = '\n'.join(f'--- {p.command[:4]}\n{p.log()}' for p in processes)
                pytest.fail(f'timed out after {timeout} s waiting for {what}\n{logs}')
            self.executor.spin_once(timeout_sec=0.01)

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        self.rclpy.try_shutdown(context=self.context)


@pytest.fixture(scope='session')
def ros_probe(ros_environment: dict[str, str]) -> RosProbe:
    probe = RosProbe()
    yield probe
    probe.close()


# --------------------------------------------------------------------------- offline reference

def make_pipeline(weights: Path, *params: str) -> Any:
    """The cocoon pipeline with the test weights, one torch thread (as the nodes under test)
    and ``NAME:=VALUE`` overrides."""
    from volmap_ros.config import load_preset
    from volmap_ros.pipeline import VolMapPipeline
    from volmap_ros.segment_bag import override_config

    assignments = [f'model.weights:={weights}', *(p for p in PIPELINE_PARAMS if p != '-p'),
                   *params]
    return VolMapPipeline.from_config(override_config(load_preset('cocoon'), assignments))


@pytest.fixture(scope='session')
def offline_run(sim_bag: Path, weights_path: Path, tmp_path_factory: pytest.TempPathFactory
                ) -> tuple[Path, list[Any], Any]:
    """``segment_bag`` over the simulated bag: (output bag, cycles, report)."""
    from volmap_ros.segment_bag import segment_bag

    out = tmp_path_factory.mktemp('segmented') / 'cocoon_labels'
    cycles: list[Any] = []
    report = segment_bag(sim_bag, out, make_pipeline(weights_path), on_cycle=cycles.append)
    return out, cycles, report
