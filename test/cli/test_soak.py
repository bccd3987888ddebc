"""``volmap soak`` is volmap_ros.ros.soak: the command forwards its arguments, ``--help``
included, to the soak's own parser (run as a subprocess: the CLI layer imports no rclpy), so the
options are declared once and cannot drift."""

from __future__ import annotations

import argparse

import pytest

from volmap_ros.cli import main as volmap


def soak_options() -> list[str]:
    """Every option string of the soak's parser."""
    from volmap_ros.ros.soak import add_arguments

    parser = argparse.ArgumentParser()
    add_arguments(parser)
    return [s for action in parser._actions for s in action.option_strings]


def test_help_is_the_soaks_with_every_option(capfd):
    with pytest.raises(SystemExit) as exit_info:
        volmap(['soak', '--help'])
    assert exit_info.value.code == 0
    out = capfd.readouterr().out
    assert out.startswith('usage: volmap soak ')
    options = soak_options()
    assert {'--report', '--min-delivery'} <= set(options)
    assert [o for o in options if o not in out] == []


def test_arguments_reach_the_soaks_parser(capfd):
    # --report was not an option of the old copy; the check of --minutes is the soak's.
    assert volmap(['soak', '--report', '5', '--min-delivery', '0.5', '--minutes', '0', '-q']) == 2
    assert capfd.readouterr().err.strip() == ('volmap soak: --minutes, --rate and --points must '
                                              'be > 0')
    assert volmap(['soak', '--bogus', '1']) == 2
    assert 'volmap soak: error: unrecognized arguments: --bogus 1' in capfd.readouterr().err
