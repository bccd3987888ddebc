"""The ament linters' flake8 check over the package, with this package's import names."""

import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
CHECKED = ('volmap_ros', 'test', 'tools', 'setup.py')


@pytest.mark.flake8
@pytest.mark.linter
def test_flake8(tmp_path, monkeypatch):
    main_with_errors = pytest.importorskip(
        'ament_flake8.main', reason='ament_flake8 not installed (pip install '
        'ros-jazzy-ament-flake8, or apt install ros-jazzy-ament-flake8)').main_with_errors
    # ament_flake8 walks its working directory for AMENT_IGNORE and excludes every folder that
    # starts with '.' or '_' there: from the repository that is the whole .venv (tens of
    # thousands of folders, each name then matched against every file). From an empty folder
    # the exclusions are flake8's defaults, which cover the only such folders of CHECKED
    # (__pycache__), and no AMENT_IGNORE is in the repository: the same files are checked.
    assert not [d for d in CHECKED for _, names, files in os.walk(REPO / d)
                if 'AMENT_IGNORE' in names + files]
    monkeypatch.chdir(tmp_path)
    rc, errors = main_with_errors(argv=['--config', str(REPO / 'setup.cfg'),
                                        *(str(REPO / name) for name in CHECKED)])
    assert rc == 0, f'Found {len(errors)} code style errors / warnings:\n' + '\n'.join(errors)
