"""Small promises of the command line: a documented flag that was replaced still works (with a
warning), one rule for what a bag path may be (``segment-bag`` and ``replay`` alike), errors
that name the valid choices, plain ``--help`` text."""

from __future__ import annotations

from pathlib import Path
import re
import shutil
import sys
from typing import Any

import pytest

from helpers import BAG_FRAMES, PIPELINE_PARAMS
from volmap_ros import cli
from volmap_ros.bagio import bag_files, bag_topics, BagPathError, check_bag_path, iter_messages
from volmap_ros.config import ConfigError, load_preset, preset_path, PRESETS
from volmap_ros.pointcloud import read_points

LABELS = '/volmap/labels'
RST_MARKUP = re.compile(r'``|:(mod|class|func|meth|data|attr):`')


def bare_mcap(bag: Path, where: Path) -> Path:
    """The MCAP file of a one-file bag folder, alone (no metadata.yaml) at ``where``."""
    (storage,) = bag_files(bag)
    where.parent.mkdir(parents=True, exist_ok=True)
    return Path(shutil.copyfile(storage, where))


def labels_by_stamp(bag: Path) -> dict[tuple[int, int], Any]:
    return {(m.msg.header.stamp.sec, m.msg.header.stamp.nanosec): read_points(m.msg)
            for m in iter_messages(bag, [LABELS])}


# --------------------------------------------------------------------------- --no-progress

def test_train_no_progress_is_a_deprecated_alias(tmp_path: Path, capsys: Any,
                                                 monkeypatch: Any) -> None:
    """``volmap train --no-progress`` (documented before ``--quiet`` replaced it) trains, warns
    once, and draws no bar where the same run without it draws them."""
    monkeypatch.setenv('VOLMAP_PROGRESS', '1')  # bars even though stderr is no terminal
    base = ['train', '--data', 'toy:1:4', '--epochs', '1', '--batch-size', '4', '--widths',
            '4,4,8,8', '--threads', '1', '--no-cache']
    assert cli.main([*base, '--output', str(tmp_path / 'bars')]) == 0
    with_bars = capsys.readouterr().err
    assert 'batch/s' in with_bars and '--no-progress' not in with_bars
    assert cli.main([*base, '--output', str(tmp_path / 'plain'), '--no-progress']) == 0
    err = capsys.readouterr().err
    assert err.count('--no-progress is deprecated') == 1 and '--quiet' in err
    assert 'batch/s' not in err and '\r' not in err
    assert (tmp_path / 'plain' / 'model.pt').is_file()


# --------------------------------------------------------------------------- bag paths

def test_the_bag_path_rule(sim_bag: Path, tmp_path: Path) -> None:
    mcap = bare_mcap(sim_bag, tmp_path / 'drive.mcap')
    assert check_bag_path(sim_bag) == sim_bag and check_bag_path(str(mcap)) == mcap
    assert bag_files(mcap) == [mcap]
    assert bag_topics(mcap) == bag_topics(sim_bag)
    plain = tmp_path / 'plain'
    plain.mkdir()
    text = tmp_path / 'notes.txt'
    text.write_text('hello')
    for path, words in ((plain, f'{plain / "metadata.yaml"} is missing'),
                        (text, 'not a bag'), (tmp_path / 'nothing', 'no such bag')):
        with pytest.raises(BagPathError, match=re.escape(words)) as caught:
            check_bag_path(path)
        assert str(path) in str(caught.value) and isinstance(caught.value, FileNotFoundError)


def test_segment_bag_takes_a_bare_mcap_as_a_bag(offline_run: Any, sim_bag: Path,
                                                weights_path: Path, tmp_path: Path,
                                                capsys: Any) -> None:
    """The same labels as from the bag folder (the offline_run fixture: same weights, same
    pipeline parameters)."""
    mcap = bare_mcap(sim_bag, tmp_path / 'in' / 'drive.mcap')
    out = tmp_path / 'labelled'
    assert cli.main(['segment-bag', str(mcap), str(out), '--weights', str(weights_path),
                     *PIPELINE_PARAMS, '--quiet']) == 0
    assert f'{BAG_FRAMES} cycles' in capsys.readouterr().out
    from_folder, from_file = labels_by_stamp(offline_run[0]), labels_by_stamp(out)
    assert sorted(from_file) == sorted(from_folder) and len(from_file) == BAG_FRAMES
    for stamp, points in from_folder.items():
        assert (from_file[stamp] == points).all()
    assert bag_topics(out) == bag_topics(offline_run[0])


def test_many_bags_may_mix_folders_and_bare_files(sim_bag: Path, tmp_path: Path) -> None:
    from volmap_ros.cli.segment_bag import plan_jobs

    folder = tmp_path / 'runs' / 'a'
    shutil.copytree(sim_bag, folder)
    mcap = bare_mcap(sim_bag, tmp_path / 'runs' / 'b.mcap')
    jobs = plan_jobs([str(folder), str(mcap)], str(tmp_path / 'out'))
    assert [(j.source, j.target) for j in jobs] == [
        (str(folder), str(tmp_path / 'out' / 'a')), (str(mcap), str(tmp_path / 'out' / 'b'))]


@pytest.mark.ros
@pytest.mark.parametrize('kind', ['plain folder', 'text file'])
def test_segment_bag_and_replay_refuse_the_same_paths_alike(kind: str, tmp_path: Path,
                                                            start_node: Any,
                                                            capsys: Any) -> None:
    """One rule, one message: a plain folder is refused naming its missing metadata.yaml."""
    path = tmp_path / 'drive'
    if kind == 'plain folder':
        path.mkdir()
    else:
        path.write_text('not a bag')
    with pytest.raises(BagPathError) as caught:
        check_bag_path(path)
    message = str(caught.value)
    assert cli.main(['segment-bag', str(path), str(tmp_path / 'out')]) == 2
    assert capsys.readouterr().err.strip() == f'volmap segment-bag: {message}'
    replay = start_node([sys.executable, '-m', 'volmap_ros.ros.replay', str(path)],
                        name='replay')
    assert replay.wait(60.0) == 1
    assert f'cannot play {path}: {message}' in ' '.join(replay.log().split())
    assert 'Traceback' not in replay.log()


@pytest.mark.ros
def test_replay_plays_a_bare_mcap(sim_bag: Path, tmp_path: Path, start_node: Any) -> None:
    mcap = bare_mcap(sim_bag, tmp_path / 'drive.mcap')
    replay = start_node([sys.executable, '-m', 'volmap_ros.ros.replay', str(mcap), '--rate',
                         '50', '--linger', '0', '--no-clock'], name='replay')
    assert replay.wait(60.0) == 0, replay.log()
    assert 'published' in replay.log()


# --------------------------------------------------------------------------- presets, help

def test_an_unknown_rig_lists_the_presets(sim_bag: Path, tmp_path: Path, capsys: Any) -> None:
    with pytest.raises(ConfigError, match='config file not found: cocon') as caught:
        load_preset('cocon')
    assert all(preset in str(caught.value) for preset in PRESETS)
    assert cli.main(['segment-bag', str(sim_bag), str(tmp_path / 'out'), '--rig',
                     'cocon']) == 2
    err = capsys.readouterr().err
    assert err.startswith('volmap segment-bag: config file not found: cocon')
    assert all(preset in err for preset in PRESETS)
    assert not (tmp_path / 'out').exists()
    assert load_preset(str(preset_path('kitti'))) == load_preset('kitti')  # a file still is


def test_volmap_help_is_plain_text(capsys: Any) -> None:
    with pytest.raises(SystemExit) as done:
        cli.main(['--help'])
    assert done.value.code == 0
    text = capsys.readouterr().out
    assert 'The volmap command' in text and not RST_MARKUP.search(text)
    for name in cli.SUBCOMMANDS:
        assert name in text
