"""The one error rule: every exception the package defines is a VolmapError, and the commands
raise it for ``volmap`` (volmap_ros/cli/__init__.py) to print as one line with the command's
name and the error's exit status, instead of printing it themselves."""

from __future__ import annotations

import ast
import importlib

import pytest

from helpers import REPO
from volmap_ros.cli import main as volmap
from volmap_ros.cli import train_bench
from volmap_ros.errors import VolmapError

PACKAGE = REPO / 'volmap_ros'


def defined_exceptions() -> list[tuple[str, str]]:
    """(module, class) of every class in the package whose base is named like an exception."""
    found = []
    for path in sorted(PACKAGE.rglob('*.py')):
        module = '.'.join(path.relative_to(REPO).with_suffix('').parts)
        for node in ast.walk(ast.parse(path.read_text())):
            if not isinstance(node, ast.ClassDef):
                continue
            bases = [b.id if isinstance(b, ast.Name) else getattr(b, 'attr', '')
                     for b in node.bases]
            if any(b.endswith(('Error', 'Exception')) for b in bases):
                found.append((module, node.name))
    return found


def test_every_package_exception_is_a_volmap_error():
    found = defined_exceptions()
    assert ('volmap_ros.learning.realism', 'RealismError') in found
    assert ('volmap_ros.learning.distributed', 'DistributedError') in found
    outside = [f'{module}.{name}' for module, name in found
               if not issubclass(getattr(importlib.import_module(module), name), VolmapError)]
    assert not outside, outside


def one_line(capsys: pytest.CaptureFixture, argv: list[str], status: int, match: str) -> None:
    """``volmap argv`` returns ``status`` with one stderr line ``volmap COMMAND: ...match...``."""
    assert volmap([*argv, '-q']) == status
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert err[0].startswith(f'volmap {argv[0]}: ') and match in err[0], err[0]


@pytest.mark.parametrize('argv, match', [
    (['simulate', '--out', '/no/such/bag', '--frames', '0'], '--frames'),
    (['simulate', '--out', '/no/such/bag', '--seed', '-1'], '--seed'),
    (['simulate', '--out', '/no/such/bag', '--density', '2'], 'density'),
    (['simulate', '--out', '/no/such/bag', '--rig', 'nope'], 'nope'),
    (['sim-vs-real', '--real', 'kitti:/no/such', '--preset', 'cocoon'], '--preset'),
    (['sim-vs-real', '--real', 'nope:/no/such'], 'unknown real kind'),
    (['train-bench', '--procs', '1,a'], '--procs'),
    (['train-bench', '--procs', '0'], '--procs'),
    (['demo', '--out', '/no/such/demo', '--frames', '0'], '--frames'),
    (['segment-bag', '/no/in', '/no/out', '--workers', '0'], '--workers'),
])
def test_commands_raise_and_volmap_prints_one_line(argv, match, capsys):
    one_line(capsys, argv, 2, match)


def test_a_failed_benchmark_run_exits_1(monkeypatch, capsys):
    def failing(procs, args, work):
        raise train_bench.BenchRunError(f'volmap train with {procs} processes failed (1):')

    monkeypatch.setattr(train_bench, 'bench_one', failing)
    one_line(capsys, ['train-bench', '--procs', '1'], 1, 'with 1 processes failed')


def test_an_unknown_option_is_one_line(capsys):
    # Only a command that forwards its arguments (soak) takes options its parser does not know.
    with pytest.raises(SystemExit) as exit_info:
        volmap(['simulate', '--out', '/no/such/bag', '--bogus', '1'])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ['volmap: unrecognized arguments: --bogus 1 (see volmap --help)']
