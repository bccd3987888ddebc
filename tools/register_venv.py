"""Make a venv with volmap_ros installed in editable mode a complete ament prefix, as colcon's.

``python tools/register_venv.py .venv`` (tools/setup.sh runs it) creates, from setup.py's own
``data_files`` and ``console_scripts``:

* ``share/ament_index/resource_index/packages/volmap_ros`` (the marker file), so that the ament
  index, ``ros2 pkg prefix volmap_ros`` and ``get_package_share_directory`` find the package
  wherever ``AMENT_PREFIX_PATH`` names the venv;
* ``share/volmap_ros/package.xml``, ``config/*.yaml``, ``launch/*.launch.xml``, ``rviz/*.rviz``
  as symbolic links to the checkout (an editable install: edits show at once);
* ``lib/volmap_ros/<executable>`` beside ``bin/<executable>`` for each console script, so that
  ``ros2 run volmap_ros segmenter`` finds it, and ``bin/<executable>`` where only
  ``lib/volmap_ros/`` has it (setup.cfg's ``script_dir`` for colcon), so that ``segmenter``,
  ``replay`` and ``volmap`` are on the venv's PATH either way.

Safe to re-run: links are replaced, nothing else in the prefix is touched.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
import runpy
import sys
from typing import Any
from unittest import mock

REPO = Path(__file__).resolve().parent.parent
PACKAGE = 'volmap_ros'


def setup_kwargs(repo: Path = REPO) -> dict[str, Any]:
    """The keyword arguments setup.py passes to ``setuptools.setup`` (run from ``repo``)."""
    import setuptools

    captured: dict[str, Any] = {}
    cwd = os.getcwd()
    os.chdir(repo)
    try:
        with mock.patch.object(setuptools, 'setup', lambda **kwargs: captured.update(kwargs)):
            runpy.run_path(str(repo / 'setup.py'), run_name='__main__')
    finally:
        os.chdir(cwd)
    if 'data_files' not in captured:
        raise RuntimeError(f'{repo / "setup.py"} did not call setuptools.setup(data_files=...)')
    return captured


def _link(path: Path, target: Path) -> Path:
    """``path`` -> ``target`` as a symbolic link (relative where both share a root)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.is_symlink() or path.is_file():
        path.unlink()
    elif path.exists():
        raise IsADirectoryError(f'{path} is in the way of a link to {target}')
    try:
        relative = os.path.relpath(target, path.parent)
    except ValueError:  # another drive
        relative = str(target)
    path.symlink_to(relative)
    return path


def register(prefix: Path, repo: Path = REPO) -> list[Path]:
    """Create the ament index entry, share files and executable links; returns what was made."""
    prefix = Path(prefix).absolute()
    repo = Path(repo).absolute()
    kwargs = setup_kwargs(repo)
    made: list[Path] = []
    for destination, files in kwargs['data_files']:
        for name in files:
            source = repo / name
            if not source.is_file():
                raise FileNotFoundError(f'data file {source} (setup.py) does not exist')
            target = prefix / destination / Path(name).name
            if destination == 'share/ament_index/resource_index/packages':
                target.parent.mkdir(parents=True, exist_ok=True)
                if target.is_symlink():
                    target.unlink()
                target.write_bytes(source.read_bytes())  # the marker: a plain file
                made.append(target)
            else:
                made.append(_link(target, source))
    scripts = [entry.split('=')[0].strip()
               for entry in kwargs['entry_points']['console_scripts']]
    for script in scripts:
        in_bin = prefix / 'bin' / script
        in_lib = prefix / 'lib' / PACKAGE / script
        if in_bin.is_file() and not in_bin.is_symlink():
            made.append(_link(in_lib, in_bin))
        elif in_lib.is_file() and not in_lib.is_symlink():
            made.append(_link(in_bin, in_lib))
        else:
            raise FileNotFoundError(f'console script {script} is in neither {in_bin} nor '
                                    f'{in_lib}: install the package first (pip install -e .)')
    return made


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('prefix', type=Path, help='the venv (an ament prefix), e.g. .venv')
    args = parser.parse_args(argv)
    try:
        made = register(args.prefix)
    except (OSError, RuntimeError) as error:
        print(f'register_venv: {error}', file=sys.stderr)
        return 1
    print(f'registered {PACKAGE} in the ament prefix {args.prefix} ({len(made)} entries)')
    return 0


if __name__ == '__main__':
    sys.exit(main())
