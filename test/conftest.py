"""Shared fixtures: an isolated DDS domain, a random-init checkpoint, a simulated cocoon bag,
the nodes as subprocesses and the test process's own rclpy node (classes in helpers.py)."""

from __future__ import annotations

import fcntl
import os
from pathlib import Path
import pickle
import shutil
import subprocess
import sys
import time
from typing import Any, Callable, Sequence

import pytest

from helpers import BAG_FRAMES, BAG_SEED, make_pipeline, NodeProcess, REPO, RosProbe, VENV, WIDTHS


SLOW_FIRST = ('test_flake8.py', 'learning/test_distributed.py', 'core/test_shipped_weights.py',
              'test_colcon.py', 'cli/test_bench.py', 'ros/test_launch_real.py',
              'cli/test_faults.py', 'cli/test_leftovers.py', 'core/test_arrivals.py',
              'ros/test_node_e2e.py', 'ros/test_node_point_head.py', 'cli/test_segment_bag.py')
"""Test files whose tests take longest, in the order the workers should start them: xdist hands
out tests in collection order (``--no-loadscope-reorder``), and a long test started last would
run alone at the end."""


def _workers_fill_the_cores() -> bool:
    return int(os.environ.get('PYTEST_XDIST_WORKER_COUNT', '1')) >= (os.cpu_count() or 1)


ONE_WORKER = ('sim/test_stats.py', 'cli/test_faults.py', 'ros/test_node_faults.py',
              'ros/test_node_e2e.py', 'ros/test_node_config_refusals.py',
              'cli/test_output_rule.py', 'core/test_bagio.py')
"""Test files whose module fixtures cost seconds (a simulation, a bag, a segmenter subprocess):
each file's tests go to one xdist worker (``xdist_group``, pytest.ini's ``--dist loadgroup``),
else both workers would build the fixture."""


@pytest.hookimpl(tryfirst=True)  # before xdist's own hook reads the groups
def pytest_collection_modifyitems(session: pytest.Session, config: pytest.Config,
                                  items: list[pytest.Item]) -> None:
    """Under xdist, the files of SLOW_FIRST first (each file's tests keep their order) and the
    files of ONE_WORKER in a group each."""
    if 'PYTEST_XDIST_WORKER' not in os.environ:
        return
    rank = {name: index for index, name in enumerate(SLOW_FIRST)}

    def path_of(item: pytest.Item) -> str:
        return Path(str(item.fspath)).relative_to(Path(__file__).parent).as_posix()

    for item in items:
        if path_of(item) in ONE_WORKER:
            item.add_marker(pytest.mark.xdist_group(path_of(item)))
    items.sort(key=lambda item: rank.get(path_of(item), len(SLOW_FIRST)))


def shared_build(tmp_path_factory: pytest.TempPathFactory, name: str,
                 build: Callable[[Path], None]) -> Path:
    """``build(folder)`` once per test session, however many xdist workers ask: the first
    builds it under a lock in the session's shared temporary folder, the others wait and find
    it done (a failed build leaves no mark, so the next asker tries again)."""
    if 'PYTEST_XDIST_WORKER' not in os.environ:
        folder = tmp_path_factory.mktemp(name)
        build(folder)
        return folder
    root = tmp_path_factory.getbasetemp().parent
    folder, done = root / f'shared-{name}', root / f'shared-{name}.done'
    with open(root / f'shared-{name}.lock', 'w') as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not done.exists():
            shutil.rmtree(folder, ignore_errors=True)
            folder.mkdir()
            build(folder)
            done.touch()
    return folder


def _domain_id() -> int:
    """A DDS domain of this test session (1..100), from the pid unless ROS_DOMAIN_ID is set."""
    return 1 + os.getpid() % 100


@pytest.fixture(scope='session', autouse=True)
def ros_environment(tmp_path_factory: pytest.TempPathFactory) -> dict[str, str]:
    """Keep every DDS participant of this session on loopback, in a domain of its own.

    Set for the test process and inherited by every subprocess: the repository on PYTHONPATH,
    the venv as an ament prefix and a precision / IR cache of the session's own (never the
    user's ~/.cache/volmap_ros), one for all xdist workers: a precision decision or an
    OpenVINO IR that one measured or exported, the other reads (the cache's own behaviour is
    tested on folders of its own, core/test_precision.py). Where the xdist workers fill the
    cores, one PyTorch thread each (here and in subprocesses that set none): two workers of
    two threads on two cores spin-wait on each other (measured: a third more CPU for the same
    inference).
    """
    values = {
        'VOLMAP_CACHE_DIR': str(shared_build(tmp_path_factory, 'volmap_cache', lambda _: None)),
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
    if _workers_fill_the_cores():
        import torch

        values['OMP_NUM_THREADS'] = '1'
        torch.set_num_threads(1)
    saved = {key: os.environ.get(key) for key in values}
    os.environ.update(values)
    os.environ.pop('ROS_LOCALHOST_ONLY', None)
    yield values
    for key, value in saved.items():
        if value is None:
            os.environ.pop(key, None)
        else:
            os.environ[key] = value


@pytest.fixture(scope='session', autouse=True)
def kernels_compiled_once(tmp_path_factory: pytest.TempPathFactory) -> None:
    """Under xdist, a worker compiles the numba kernels only under a lock of the session: on a
    fresh clone (a cold cache) the first pipelines of both workers come at about the same time,
    and each compiled them (~10 s of CPU); now the second waits for the first, then loads them
    from the on-disk cache it wrote (~1 s). What is compiled and run is unchanged."""
    if 'PYTEST_XDIST_WORKER' not in os.environ:
        yield
        return
    from volmap_ros import kernels

    compile_kernels = kernels._compile
    lock_path = tmp_path_factory.getbasetemp().parent / 'numba-kernels.lock'

    def compile_under_the_lock() -> dict[str, Callable[..., Any]]:
        with open(lock_path, 'w') as lock:
            fcntl.flock(lock, fcntl.LOCK_EX)
            return compile_kernels()

    kernels._compile = compile_under_the_lock
    yield
    kernels._compile = compile_kernels


@pytest.fixture(autouse=True)
def one_torch_thread_again(ros_environment: dict[str, str]) -> None:
    """Back to one PyTorch thread after a test that set more: ``model.threads: 0`` (the
    presets' default, e.g. ``VolMapPipeline.from_config`` or an in-process command) sets all
    cores for the rest of the worker's life, and every later test would spin-wait as above."""
    yield
    torch = sys.modules.get('torch')
    if torch is not None and _workers_fill_the_cores() and torch.get_num_threads() != 1:
        torch.set_num_threads(1)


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

    def build(folder: Path) -> None:
        # What `volmap simulate --rig cocoon --frames BAG_FRAMES --seed BAG_SEED --out OUT`
        # writes (its default scene), in-process: the command itself is tested in test_bagio.
        config = load_preset('cocoon')
        scene = SceneConfig(density=0.5, ego_speed=0.0, terrain=True, clutter=True)
        write_sim_bag(folder / 'cocoon', config,
                      Simulator(config, scene, seed=BAG_SEED).frames(BAG_FRAMES))

    return shared_build(tmp_path_factory, 'sim', build) / 'cocoon'


@pytest.fixture(scope='session')
def workspace(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A colcon workspace with volmap_ros built and installed (no network, no symlinks); one per
    session (all workers), shared by test_colcon.py and ros/test_launch_files.py."""
    colcon = shutil.which('colcon', path=str(VENV / 'bin')) or shutil.which('colcon')
    if colcon is None:
        pytest.fail('colcon is not installed (pip install colcon-common-extensions)')
    return shared_build(tmp_path_factory, 'colcon_ws', lambda root: _colcon_build(colcon, root))


def _colcon_build(colcon: str, root: Path) -> None:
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
    _share_kernel_cache(root / 'install')


def _share_kernel_cache(install: Path) -> None:
    """Copy the numba cache of the repository's volmap_ros/kernels.py (compiled here first
    where it is cold) beside the installed copy: numba keys its cache by the source's bytes,
    not its path, so the installed segmenter loads the same kernels (~1 s) instead of compiling
    them a second time in the session (~10 s of CPU). Nothing is copied where numba does not
    import, the cache is elsewhere (NUMBA_CACHE_DIR) or the installed file differs."""
    source = REPO / 'volmap_ros' / 'kernels.py'
    installed = next(install.glob('lib/python*/site-packages/volmap_ros/kernels.py'), None)
    if installed is None or installed.read_bytes() != source.read_bytes():
        return
    from volmap_ros import kernels

    try:
        kernels.load()
    except ImportError:
        return
    target = installed.parent / '__pycache__'
    target.mkdir(exist_ok=True)
    for path in (source.parent / '__pycache__').glob('kernels.*.nb[ci]'):
        shutil.copy2(path, target / path.name)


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
    """``segment_bag`` over the simulated bag: (output bag, cycles, report); once per session
    (the first worker to ask runs it, the other unpickles its cycles and report: the weights
    are the same seeded random init in every worker)."""
    from volmap_ros.offline import segment_bag

    def build(folder: Path) -> None:
        cycles: list[Any] = []
        report = segment_bag(sim_bag, folder / 'cocoon_labels', make_pipeline(weights_path),
                             on_cycle=cycles.append)
        (folder / 'run.pickle').write_bytes(pickle.dumps((cycles, report)))

    folder = shared_build(tmp_path_factory, 'segmented', build)
    cycles, report = pickle.loads((folder / 'run.pickle').read_bytes())
    return folder / 'cocoon_labels', cycles, report
