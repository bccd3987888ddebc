"""What the tests share besides fixtures: paths, the nodes as subprocesses, the test process's
own rclpy node and the offline reference pipeline. Import with ``from helpers import ...``."""

from __future__ import annotations

import contextlib
import os
from pathlib import Path
import resource
import signal
import subprocess
import sys
import time
from typing import Any, Callable, Iterator, Sequence

import pytest

REPO = Path(__file__).resolve().parent.parent
REAL_DATA = REPO.parent / 'shared' / 'data' / 'real'
"""The real labelled scans beside the checkout; tests that need them skip without."""
VENV = Path(sys.prefix)
WIDTHS = (12, 24, 48, 96)
BAG_FRAMES = 20
BAG_SEED = 7
PIPELINE_PARAMS = ('-p', 'model.threads:=1', '-p', 'model.backend:=eager',
                   '-p', 'pipeline.kernels:=numpy')
"""How the nodes under test and the offline reference run the network: one thread, eager
PyTorch, so that both compute the same floats (the default ``auto`` backend is covered by the
colcon test of the installed node); the numpy point stages, so that no node subprocess pays
numba's import and cache load (~1 s each; the kernels' bytes are numpy's: core/test_kernels.py)."""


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
    """``python -m volmap_ros.ros.segmenter`` with the test weights, PIPELINE_PARAMS and
    ``-p`` overrides."""
    command = [sys.executable, '-m', 'volmap_ros.ros.segmenter', *extra, '--ros-args',
               '-p', f'model.weights:={weights}', *PIPELINE_PARAMS]
    for param in params:
        command += ['-p', param]
    return command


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


# --------------------------------------------------------------------------- training

def small_train_options(tmp_path: Path, **overrides: Any) -> Any:
    """The smoke-sized :class:`~volmap_ros.learning.training.TrainOptions` of the training
    tests (4 epochs, batch 8, Adam 3e-3, widths 8-24, one thread, no progress), writing into
    ``tmp_path / 'run'``; ``overrides`` replace fields."""
    from volmap_ros.learning.training import TrainOptions

    options = {'epochs': 4, 'batch_size': 8, 'optimizer': 'adam', 'lr': 3e-3,
               'widths': (8, 12, 16, 24), 'output': str(tmp_path / 'run'), 'progress': False,
               'seed': 3, 'threads': 1}
    options.update(overrides)
    return TrainOptions(**options)


def train_refusal(argv: Sequence[str], tmp_path: Path, capsys: pytest.CaptureFixture) -> str:
    """The one error line of ``volmap train`` on toy data with ``argv``, which must refuse
    with exit status 2 before loading anything."""
    from volmap_ros import cli

    assert cli.main(['train', '--data', 'toy:1:2', '--output', str(tmp_path / 'run'), *argv,
                     '-q']) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith('volmap train: '), err
    return err[0]


def sigterm_in_training(monkeypatch: pytest.MonkeyPatch, epoch: int,
                        step: int) -> Callable[[], None]:
    """Make ``volmap train``'s loop see a SIGTERM after ``step`` steps of ``epoch``, as the
    signal handler would set it; -> a function that puts the real step hook back."""
    from volmap_ros.learning import training

    real_after_step = training._after_step

    def stop_there(run: Any, state: Any, stop: Any, done: int, running: Any) -> bool:
        if (state.epoch, done) == (epoch, step):
            stop.signal = signal.SIGTERM
        return real_after_step(run, state, stop, done, running)

    monkeypatch.setattr(training, '_after_step', stop_there)
    return lambda: monkeypatch.setattr(training, '_after_step', real_after_step)


# --------------------------------------------------------------------------- offline reference

def make_pipeline(weights: Path, *params: str) -> Any:
    """The cocoon pipeline with the test weights, one torch thread (as the nodes under test)
    and ``NAME:=VALUE`` overrides."""
    from volmap_ros.config import apply_overrides, load_preset
    from volmap_ros.pipeline import VolMapPipeline

    assignments = [f'model.weights:={weights}', *(p for p in PIPELINE_PARAMS if p != '-p'),
                   *params]
    return VolMapPipeline.from_config(apply_overrides(load_preset('cocoon'), assignments))


def require_real(path: Path, what: str) -> Path:
    """``path`` under the real data, or skip the test with a message saying what is missing."""
    if not path.exists():
        pytest.skip(f'{what} not found at {path} (expected ../shared/data/real beside the '
                    'repository)')
    return path


@contextlib.contextmanager
def file_size_limit(nbytes: int) -> Iterator[None]:
    """Writes past ``nbytes`` of any file of this process fail with EFBIG, as on a full disk
    (RLIMIT_FSIZE with SIGXFSZ ignored), until the block ends; the limit and the handler are
    this process's again afterwards. The main thread only (the signal handler)."""
    limits = resource.getrlimit(resource.RLIMIT_FSIZE)
    handler = signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    try:
        resource.setrlimit(resource.RLIMIT_FSIZE, (nbytes, limits[1]))
        yield
    finally:
        resource.setrlimit(resource.RLIMIT_FSIZE, limits)
        signal.signal(signal.SIGXFSZ, handler)
