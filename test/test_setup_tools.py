"""tools/setup.sh's helpers: the torch source (tools/torch_source.py) and the venv's ament
registration (tools/register_venv.py). No network: local wheels are small fake ones, indexes are
file:// folders, and the default index is only printed (``--no-probe``)."""

from __future__ import annotations

import os
from pathlib import Path
import subprocess
import sys
import zipfile

import pytest

from helpers import REPO

TOOLS = REPO / 'tools'
SCRIPTS = ('segmenter', 'replay', 'volmap')


def fake_wheel(folder: Path, version: str) -> Path:
    """A pure-Python wheel named torch with ``version``: enough for pip's resolver."""
    folder.mkdir(parents=True, exist_ok=True)
    info = f'torch-{version}.dist-info'
    path = folder / f'torch-{version}-py3-none-any.whl'
    with zipfile.ZipFile(path, 'w') as wheel:
        wheel.writestr('torch/__init__.py', '')
        wheel.writestr(f'{info}/METADATA',
                       f'Metadata-Version: 2.1\nName: torch\nVersion: {version}\n')
        wheel.writestr(f'{info}/WHEEL', 'Wheel-Version: 1.0\nGenerator: test\n'
                       'Root-Is-Purelib: true\nTag: py3-none-any\n')
        wheel.writestr(f'{info}/RECORD', '')
    return path


def torch_source(env: dict[str, str], *args: str) -> subprocess.CompletedProcess:
    """tools/torch_source.py with pip's configuration files off and ``env`` on top."""
    base = {key: value for key, value in os.environ.items()
            if not key.startswith(('PIP_', 'VOLMAP_TORCH'))}
    base.update(PIP_CONFIG_FILE=os.devnull, PIP_DISABLE_PIP_VERSION_CHECK='1',
                VOLMAP_TORCH_VERSION='9.9.9', **env)
    return subprocess.run([sys.executable, str(TOOLS / 'torch_source.py'), *args], env=base,
                          capture_output=True, text=True, timeout=180)


@pytest.mark.skipif(sys.platform == 'darwin', reason='Linux build labels')
def test_a_local_cpu_wheel_is_taken(tmp_path: Path) -> None:
    fake_wheel(tmp_path / 'wheels', '9.9.9+cpu')
    done = torch_source({'PIP_FIND_LINKS': str(tmp_path / 'wheels')})
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ['torch==9.9.9+cpu']


@pytest.mark.skipif(sys.platform == 'darwin', reason='Linux build labels')
def test_without_a_matching_local_wheel_the_pytorch_index_is_asked(tmp_path: Path) -> None:
    fake_wheel(tmp_path / 'wheels', '9.9.9+cu124')  # a CUDA build: not taken for cpu
    done = torch_source({'PIP_FIND_LINKS': str(tmp_path / 'wheels')}, '--no-probe')
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ['--timeout', '15', '--retries', '1', '--index-url',
                                   'https://download.pytorch.org/whl/cpu',
                                   '--extra-index-url', 'https://pypi.org/simple',
                                   'torch==9.9.9+cpu']
    done = torch_source({'PIP_FIND_LINKS': str(tmp_path / 'wheels'), 'VOLMAP_TORCH': 'cu124'})
    assert done.returncode == 0 and done.stdout.split() == ['torch==9.9.9+cu124']
    done = torch_source({'VOLMAP_TORCH': 'cu126', 'VOLMAP_TORCH_EXTRA_INDEX': ''},
                        '--no-probe')
    assert done.stdout.split()[-3:] == ['--index-url', 'https://download.pytorch.org/whl/cu126',
                                        'torch==9.9.9+cu126']


@pytest.mark.skipif(sys.platform == 'darwin', reason='Linux build labels')
def test_an_index_override_and_an_unreachable_index(tmp_path: Path) -> None:
    index = tmp_path / 'index'
    (index / 'torch').mkdir(parents=True)
    done = torch_source({'VOLMAP_TORCH_INDEX': index.as_uri(),
                         'VOLMAP_TORCH_EXTRA_INDEX': (tmp_path / 'pypi').as_uri()})
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ['--timeout', '15', '--retries', '1', '--index-url',
                                   index.as_uri(), '--extra-index-url',
                                   (tmp_path / 'pypi').as_uri(), 'torch==9.9.9+cpu']
    missing = (tmp_path / 'nothing').as_uri()
    done = torch_source({'VOLMAP_TORCH_INDEX': missing})
    assert done.returncode == 2 and done.stdout == ''
    assert f'cannot reach the PyTorch wheel index {missing}' in done.stderr
    assert 'VOLMAP_TORCH_INDEX' in done.stderr
    done = torch_source({'VOLMAP_TORCH': 'cu 12!'})
    assert done.returncode == 2 and "'cu 12!'" in done.stderr


def test_setup_sh_installs_torch_first_and_registers_the_venv() -> None:
    script = (REPO / 'tools' / 'setup.sh').read_text()
    order = [script.index(step) for step in ('python tools/torch_source.py',
                                             "pip install --quiet -e '.[test]'",
                                             'python tools/register_venv.py .venv')]
    assert order == sorted(order)
    assert subprocess.run(['bash', '-n', str(REPO / 'tools' / 'setup.sh')]).returncode == 0


def _register(prefix: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(TOOLS / 'register_venv.py'), str(prefix)],
                          capture_output=True, text=True, timeout=60)


def test_register_venv_makes_an_ament_prefix(tmp_path: Path) -> None:
    prefix = tmp_path / 'venv'
    (prefix / 'bin').mkdir(parents=True)
    for name in SCRIPTS:
        (prefix / 'bin' / name).write_text('#!/bin/sh\n')
        (prefix / 'bin' / name).chmod(0o755)
    for _ in range(2):  # re-running replaces the links
        done = _register(prefix)
        assert done.returncode == 0, done.stderr
    assert (prefix / 'share' / 'ament_index' / 'resource_index' / 'packages'
            / 'volmap_ros').is_file()
    share = prefix / 'share' / 'volmap_ros'
    for name in ('package.xml', 'config/cocoon.yaml', 'config/kitti.yaml',
                 'launch/segmenter.launch.xml', 'launch/replay_and_segment.launch.xml',
                 'rviz/volmap.rviz'):
        assert (share / name).is_symlink() and (share / name).resolve() == REPO / name
    for name in SCRIPTS:
        linked = prefix / 'lib' / 'volmap_ros' / name
        assert linked.is_symlink() and linked.resolve() == (prefix / 'bin' / name).resolve()
    code = ('from ament_index_python.packages import get_package_prefix, '
            'get_package_share_directory\n'
            "print(get_package_prefix('volmap_ros'))\n"
            "print(get_package_share_directory('volmap_ros'))\n")
    found = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                           timeout=60, check=True,
                           env=dict(os.environ, AMENT_PREFIX_PATH=str(prefix)))
    assert found.stdout.split() == [str(prefix), str(share)]


def test_register_venv_puts_lib_scripts_on_path(tmp_path: Path) -> None:
    prefix = tmp_path / 'venv'
    (prefix / 'lib' / 'volmap_ros').mkdir(parents=True)
    for name in SCRIPTS:
        (prefix / 'lib' / 'volmap_ros' / name).write_text('#!/bin/sh\n')
    assert _register(prefix).returncode == 0
    for name in SCRIPTS:
        assert (prefix / 'bin' / name).is_symlink()
    empty = tmp_path / 'empty'
    empty.mkdir()
    done = _register(empty)
    assert done.returncode == 1 and 'console script segmenter' in done.stderr
