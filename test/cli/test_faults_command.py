"""``volmap faults``: every case holds against the installed package, exit status 0;
a case that does not hold is a FAILED line and exit status 1, and the suite goes on."""

from __future__ import annotations

import json
from pathlib import Path
import subprocess
import sys

import pytest

from volmap_ros.cli import main as volmap
from volmap_ros.learning import faults


def case_lines(out: str) -> dict[str, str]:
    """Case name -> its verdict ('held' or 'FAILED') from the command's output."""
    verdicts = {}
    for line in out.splitlines():
        words = line.split()
        if len(words) > 2 and words[0] in ('held', 'FAILED') and words[1] in faults.CASES:
            verdicts[words[1]] = words[0]
    return verdicts


SMOKE_CASES = ('lost-clouds-steady-loss', 'check-bag-agrees-with-reader',
               'params-file-nested-5000-deep', 'output-topic-onto-an-input')
"""The fast cases, one command case among them: the whole suite is the command (about 35 s, as
docs/node.md shows), and each case's fault has its own tests (test/cli/test_output_rule.py,
test/cli/test_leftovers.py, test/core/test_mcap_check.py, test/core/test_arrivals.py)."""


def test_the_cases_hold_as_a_user_runs_them(tmp_path):
    """``volmap faults --case ...`` as a subprocess: one line per case, all held, exit 0, the
    JSON agrees, no folder left."""
    results = tmp_path / 'faults.json'
    chosen = [argument for name in SMOKE_CASES for argument in ('--case', name)]
    done = subprocess.run([sys.executable, '-m', 'volmap_ros.cli', 'faults', *chosen, '--json',
                           str(results)], cwd=tmp_path, capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    assert case_lines(done.stdout) == dict.fromkeys(SMOKE_CASES, 'held'), done.stdout
    total = done.stdout.strip().splitlines()[-1]
    assert total.startswith(f'{len(SMOKE_CASES)} of {len(SMOKE_CASES)} held in '), total
    summary = json.loads(results.read_text())
    assert summary['held'] == summary['cases'] == len(SMOKE_CASES)
    assert [r['name'] for r in summary['results']] == list(SMOKE_CASES)
    assert all(r['held'] and r['seconds'] >= 0 and r['detail'] for r in summary['results'])
    folder = Path(done.stdout.split(' in ', 1)[1].split()[0])
    assert folder.name.startswith('volmap-faults-') and not folder.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ['faults.json']


def test_every_case_is_listed_and_grouped() -> None:
    """The command's cases: each has a kind and a function; the smoke set is a subset."""
    assert set(SMOKE_CASES) <= set(faults.CASES)
    assert {area for area, _function in faults.CASES.values()} == {
        'outputs', 'counters', 'check-bag', 'start-up', 'leftovers', 'messages', 'input'}


def keep_everything(result, origin, limit):
    """A drop_far that drops nothing: the far-points case must not hold."""
    return result


class BrokenAlarm:
    def __init__(self, names):
        raise RuntimeError('alarm broken')


@pytest.mark.parametrize('name, attribute, broken, detail', [
    ('far-points-dropped-and-counted', 'drop_far', keep_everything, '0 dropped, 400 kept'),
    ('loss-alarm-above-one-percent', 'LossAlarm', BrokenAlarm, 'RuntimeError: alarm broken'),
])
def test_a_case_that_does_not_hold_is_failed(tmp_path, capsys, monkeypatch, name, attribute,
                                             broken, detail):
    monkeypatch.setattr(faults, attribute, broken)
    results = tmp_path / 'faults.json'
    other = 'output-topic-onto-an-input'
    assert volmap(['faults', '--case', name, '--case', other, '--json', str(results),
                   '--keep']) == 1
    out = capsys.readouterr().out
    assert case_lines(out) == {name: 'FAILED', other: 'held'}, out
    assert out.strip().splitlines()[-1].startswith('1 of 2 held in '), out
    (result, _) = json.loads(results.read_text())['results']
    assert result['name'] == name and not result['held'] and detail in result['detail']
    kept = Path(out.split('(kept ', 1)[1].split(')')[0])
    assert kept.is_dir()


def test_json_obeys_the_output_rule(tmp_path, capsys):
    bag = tmp_path / 'bag'
    bag.mkdir()
    (bag / 'metadata.yaml').write_text('rosbag2_bagfile_information: {}\n')
    assert volmap(['faults', '--case', 'output-topic-onto-an-input', '--json',
                   str(bag / 'faults.json')]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and 'lies inside the bag' in err[0], err
    assert sorted(p.name for p in bag.iterdir()) == ['metadata.yaml']
