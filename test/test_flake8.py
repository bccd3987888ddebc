"""The ament linters' flake8 check over the package, with this package's import names."""

from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


@pytest.mark.flake8
@pytest.mark.linter
def test_flake8():
    main_with_errors = pytest.importorskip(
        'ament_flake8.main', reason='ament_flake8 not installed (pip install '
        'ros-jazzy-ament-flake8, or apt install ros-jazzy-ament-flake8)').main_with_errors
    rc, errors = main_with_errors(argv=['--config', str(REPO / 'setup.cfg'),
                                        str(REPO / 'volmap_ros'), str(REPO / 'test'),
                                        str(REPO / 'tools'), str(REPO / 'setup.py')])
    assert rc == 0, f'Found {len(errors)} code style errors / warnings:\n' + '\n'.join(errors)
