"""Which PyTorch build tools/setup.sh installs, and from where: prints the pip arguments.

Run with the venv's Python (``python tools/torch_source.py``); prints one pip argument per line
(nothing when the wanted build is installed already) or, exit status 2, a message saying why no
source can serve it. The choice:

1. ``torch==VERSION`` with the wanted build (``VOLMAP_TORCH``: ``cpu``, the default, or a CUDA /
   ROCm tag such as ``cu124``) already installed: nothing to do.
2. A local wheel: what ``pip install --no-index --no-deps --dry-run torch==VERSION`` finds in the
   configured find-links folders (``PIP_FIND_LINKS``, pip.conf), if its local version label is
   the wanted build (``2.13.0+cpu``; on macOS, where every wheel is a CPU build, no label). No
   network is needed for torch then; pip is asked for exactly that version.
3. Otherwise PyTorch's own wheel index for the build, ``https://download.pytorch.org/whl/<build>``
   (``VOLMAP_TORCH_INDEX`` replaces it), with ``VOLMAP_TORCH_EXTRA_INDEX`` (default: pip's
   ``PIP_INDEX_URL`` or PyPI) for torch's own requirements; the index is probed first (10 s) and
   pip gets ``--timeout 15 --retries 1``, so an unreachable index fails in seconds.

``VOLMAP_TORCH_VERSION`` overrides the version (default :data:`DEFAULT_VERSION`). On macOS only
``cpu`` exists and PyPI's wheel is it (no ``--index-url`` unless ``VOLMAP_TORCH_INDEX`` is set).
"""

from __future__ import annotations

import argparse
import importlib.metadata
import json
import os
from pathlib import Path
import subprocess
import sys
import tempfile
import urllib.error
import urllib.parse
import urllib.request

DEFAULT_VERSION = '2.13.0'
PYTORCH_INDEX = 'https://download.pytorch.org/whl/'
PYPI_INDEX = 'https://pypi.org/simple'
PROBE_TIMEOUT_S = 10.0
PIP_NETWORK_ARGS = ('--timeout', '15', '--retries', '1')


class SourceError(RuntimeError):
    """No source can serve the wanted torch build."""


def wanted_build(environ: dict[str, str]) -> tuple[str, str]:
    """(version, build) from VOLMAP_TORCH_VERSION and VOLMAP_TORCH."""
    version = environ.get('VOLMAP_TORCH_VERSION') or DEFAULT_VERSION
    build = (environ.get('VOLMAP_TORCH') or 'cpu').strip().lower()
    if not build.replace('.', '').isalnum():
        raise SourceError(f'VOLMAP_TORCH={build!r}: expected cpu or a build tag such as cu124')
    if sys.platform == 'darwin' and build != 'cpu':
        raise SourceError(f'VOLMAP_TORCH={build}: PyTorch has only CPU builds for macOS')
    return version, build


def label_matches(installed_version: str, version: str, build: str) -> bool:
    """Whether ``2.13.0+cpu`` is ``version`` in the ``build`` wanted."""
    base, _, label = installed_version.partition('+')
    if base != version:
        return False
    if sys.platform == 'darwin':
        return label in ('', 'cpu')
    return label == build


def installed(version: str, build: str) -> bool:
    try:
        return label_matches(importlib.metadata.version('torch'), version, build)
    except importlib.metadata.PackageNotFoundError:
        return False


def local_wheel(version: str, build: str, python: str = sys.executable) -> str | None:
    """The version of the torch wheel pip finds without an index (find-links only), if it is
    the wanted build; None otherwise."""
    with tempfile.TemporaryDirectory() as folder:
        report = Path(folder) / 'report.json'
        done = subprocess.run([python, '-m', 'pip', 'install', '--dry-run', '--no-deps',
                               '--no-index', '--ignore-installed', '--quiet', '--report',
                               str(report), f'torch=={version}'],
                              capture_output=True, text=True, timeout=120)
        if done.returncode != 0 or not report.is_file():
            return None
        items = json.loads(report.read_text()).get('install', [])
    for item in items:
        found = item.get('metadata', {}).get('version', '')
        if item.get('metadata', {}).get('name', '').lower() == 'torch' and label_matches(
                found, version, build):
            return found
    return None


def reachable(index: str, timeout: float = PROBE_TIMEOUT_S) -> str | None:
    """None if ``index``'s torch page answers, else why not."""
    url = index.rstrip('/') + '/torch/'
    if url.startswith('file:'):
        path = Path(urllib.parse.urlparse(url).path)
        return None if path.is_dir() or path.with_suffix('.html').is_file() else (
            f'{path} does not exist')
    try:
        with urllib.request.urlopen(url, timeout=timeout) as response:  # noqa: S310
            response.read(1)
        return None
    except (urllib.error.URLError, OSError, ValueError) as error:
        return str(getattr(error, 'reason', error))


def pip_arguments(environ: dict[str, str], python: str = sys.executable,
                  probe: bool = True) -> list[str]:
    """The arguments of ``pip install`` for torch; [] when it is installed already."""
    version, build = wanted_build(environ)
    if installed(version, build):
        return []
    custom_index = environ.get('VOLMAP_TORCH_INDEX', '')
    if not custom_index:
        found = local_wheel(version, build, python)
        if found is not None:
            return [f'torch=={found}']
    spec = f'torch=={version}' if sys.platform == 'darwin' else f'torch=={version}+{build}'
    if sys.platform == 'darwin' and not custom_index:
        index = environ.get('PIP_INDEX_URL') or PYPI_INDEX
        problem = reachable(index) if probe else None
        if problem:
            raise SourceError(f'cannot reach the package index {index} ({problem}); set '
                              'PIP_INDEX_URL to a reachable one')
        return [*PIP_NETWORK_ARGS, spec]
    index = custom_index or PYTORCH_INDEX + build
    problem = reachable(index) if probe else None
    if problem:
        raise SourceError(
            f'cannot reach the PyTorch wheel index {index} ({problem}). No local torch '
            f'{version}+{build} wheel was found either (pip --no-index with the configured '
            'find-links). Set VOLMAP_TORCH_INDEX to a reachable index or mirror, or put the '
            'wheel in a folder named by PIP_FIND_LINKS.')
    extra = environ.get('VOLMAP_TORCH_EXTRA_INDEX', environ.get('PIP_INDEX_URL', PYPI_INDEX))
    arguments = [*PIP_NETWORK_ARGS, '--index-url', index]
    if extra:
        arguments += ['--extra-index-url', extra]
    return [*arguments, spec]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--no-probe', action='store_true',
                        help='print the arguments without probing the index (what setup.sh '
                             'would ask pip for)')
    args = parser.parse_args(argv)
    try:
        arguments = pip_arguments(dict(os.environ), probe=not args.no_probe)
    except SourceError as error:
        print(f'tools/setup.sh: {error}', file=sys.stderr)
        return 2
    for argument in arguments:
        print(argument)
    return 0


if __name__ == '__main__':
    sys.exit(main())
