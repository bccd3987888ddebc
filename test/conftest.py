"""Shared fixtures: an isolated DDS domain, a random-init checkpoint, a simulated cocoon bag,
the nodes as subprocesses and the test process's own rclpy node (classes in helpers.py)."""

from __future__ import annotations

import os
from pathlib import Path
import shutil
import subprocess
import time
from typing import Any, Callable, Sequence

import pytest

from helpers import BAG_FRAMES, BAG_SEED, make_pipeline, NodeProcess, REPO, RosProbe, VENV, WIDTHS


def _domain_id() -> int:
    """A DDS domain of this test session (1..100), from the pid unless ROS_DOMAIN_ID is set."""
    return 1 + os.getpid() % 100


@pytest.fixture(scope='session', autouse=True)
def ros_environment(tmp_path_factory: pytest.TempPathFactory) -> dict[str, str]:
    """Keep every DDS participant of this session on loopback, in a domain of its own.

    Set for the test process and inherited by every subprocess: the repository on PYTHONPATH,
    the venv as an ament prefix and a precision / IR cache of the session's own (never the
    user's ~/.cache/volmap_ros).
    """
    values = {
        'VOLMAP_CACHE_DIR': str(tmp_path_factory.mktemp('volmap_cache')),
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
    """A deterministic random-init cocoon checkpoint: tests of the plumbing, not of accuracy."""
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
    from volmap_ros.config import load_preset
    from volmap_ros.sim import SceneConfig, Simulator
    from volmap_ros.sim.bag import write_sim_bag

    out = tmp_path_factory.mktemp('sim') / 'cocoon'
    # What `volmap simulate --rig cocoon --frames BAG_FRAMES --seed BAG_SEED --out OUT` writes
    # (its default scene), in-process: the command itself is tested in test_bagio.
    config = load_preset('cocoon')
    scene = SceneConfig(density=0.5, ego_speed=0.0, terrain=True, clutter=True)
    write_sim_bag(out, config, Simulator(config, scene, seed=BAG_SEED).frames(BAG_FRAMES))
    return out


@pytest.fixture(scope='session')
def workspace(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A colcon workspace with volmap_ros built and installed (no network, no symlinks); one per
    session, shared by test_colcon.py and ros/test_launch_files.py."""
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


@pytest.fixture(scope='session')
def ros_probe(ros_environment: dict[str, str]) -> RosProbe:
    probe = RosProbe()
    yield probe
    probe.close()


@pytest.fixture(scope='session')
def offline_run(sim_bag: Path, weights_path: Path, tmp_path_factory: pytest.TempPathFactory
                ) -> tuple[Path, list[Any], Any]:
    """``segment_bag`` over the simulated bag: (output bag, cycles, report)."""
    from volmap_ros.offline import segment_bag

    out = tmp_path_factory.mktemp('segmented') / 'cocoon_labels'
    cycles: list[Any] = []
    report = segment_bag(sim_bag, out, make_pipeline(weights_path), on_cycle=cycles.append)
    return out, cycles, report
