"""Leftovers cleaned (issue 22): the staging folder of a killed run is removed by the next run on
the same output (and said so), temporary files go when a write fails, and a damaged bag's error
suggests ``--salvage`` only to the commands that have it."""

from __future__ import annotations

import logging
import os
from pathlib import Path
import shutil
import subprocess
import sys

import pytest

from helpers import file_size_limit, PIPELINE_PARAMS, REPO
from volmap_ros.atomic import replacing
from volmap_ros.bagio import bag_files, open_writer, STAGING_PREFIX, typestore
from volmap_ros.cli import main as volmap
from volmap_ros.config import load_preset
from volmap_ros.sim.bag import write_sim_bag
from volmap_ros.sim.scene import SceneConfig
from volmap_ros.sim.sequence import Simulator

KILLED_WRITER = ('import os, sys\n'
                 'from volmap_ros.bagio import open_writer\n'
                 'writer = open_writer(sys.argv[1])\n'
                 'writer.add_topic("/t", "std_msgs/msg/String")\n'
                 'os._exit(9)  # as SIGKILL: no cleanup runs\n')


def write_tiny_bag(path: Path) -> None:
    with open_writer(path, overwrite=True) as writer:
        writer.add_topic('/t', 'std_msgs/msg/String')
        writer.write('/t', 1, typestore().types['std_msgs/msg/String'](data='x'))


def staging_folders(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.startswith(STAGING_PREFIX))


def test_a_killed_runs_staging_folder_is_removed_by_the_next_run(tmp_path, caplog):
    out = tmp_path / 'drive'
    done = subprocess.run([sys.executable, '-c', KILLED_WRITER, str(out)], cwd=REPO,
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 9, done.stderr
    (leftover,) = staging_folders(tmp_path)
    assert leftover.startswith(f'{STAGING_PREFIX}drive-')
    # A live writer's folder (this process) and another bag's folder are not touched.
    alive = tmp_path / f'{STAGING_PREFIX}drive-{os.getpid()}-abcdefgh'
    other = tmp_path / f'{STAGING_PREFIX}drive-1-{leftover.rsplit("-", 2)[1]}-abcdefgh'
    alive.mkdir()
    other.mkdir()
    with caplog.at_level(logging.WARNING, logger='volmap_ros.bagio'):
        write_tiny_bag(out)
    assert staging_folders(tmp_path) == sorted([alive.name, other.name])
    lines = [r.getMessage() for r in caplog.records if leftover in r.getMessage()]
    assert len(lines) == 1 and 'is gone' in lines[0], caplog.text
    assert (out / 'metadata.yaml').is_file()


def test_replacing_removes_the_temporary_file_on_failure(tmp_path):
    target = tmp_path / 'result.json'
    target.write_text('old')
    with pytest.raises(OSError):
        with replacing(target, tmp_path / 'result.json.tmp') as temporary:
            temporary.write_text('half')
            raise OSError(28, 'No space left on device')
    assert sorted(p.name for p in tmp_path.iterdir()) == ['result.json']
    assert target.read_text() == 'old'


def test_train_on_a_full_disk_leaves_no_temporary_file(tmp_path, capsys):
    """A file size limit (what a full disk does to the frame cache): one line, exit 2, and no
    ``train_frames.npz.tmp.npz``."""
    run = tmp_path / 'T'
    with file_size_limit(4000):
        code = volmap(['train', '--data', 'toy:1:2', '--epochs', '1', '--widths', '2,2,2,2',
                       '--output', str(run), '-q'])
    err = capsys.readouterr().err
    assert code == 2, err
    assert 'Traceback' not in err and err.strip().count('\n') == 0, err
    assert not [p.name for p in run.iterdir() if 'tmp' in p.name]


@pytest.fixture(scope='module')
def damaged_bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A two-frame KITTI-rig bag with one flipped byte in its data (a sparse flat scene: the
    HDL-64E's rays cost over a second a frame over terrain and clutter)."""
    config = load_preset('kitti')
    path = tmp_path_factory.mktemp('damaged') / 'bag'
    scene = SceneConfig(density=0.2, terrain=False, clutter=False)
    write_sim_bag(path, config, Simulator(config, scene, seed=1).frames(2))
    (mcap,) = bag_files(path)
    data = bytearray(mcap.read_bytes())
    data[len(data) // 3] ^= 0xFF
    mcap.write_bytes(bytes(data))
    return path


def one_error_line(capsys: pytest.CaptureFixture, argv: list[str]) -> str:
    assert volmap([*argv, '-q']) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f'volmap {argv[0]}: '), err
    return err[0]


def test_salvage_is_suggested_only_where_the_command_has_it(damaged_bag, tmp_path, capsys):
    line = one_error_line(capsys, ['train', '--data', f'bag:{damaged_bag}', '--preset', 'kitti',
                                   '--epochs', '1', '--output', str(tmp_path / 'T')])
    assert 'CRC mismatch' in line and '--salvage' not in line, line
    line = one_error_line(capsys, ['evaluate', '--data', f'bag:{damaged_bag}', '--preset',
                                   'kitti', '--model', 'geometric'])
    assert 'CRC mismatch' in line and line.endswith('(--salvage reads what is left)'), line
    line = one_error_line(capsys, ['segment-bag', str(damaged_bag), str(tmp_path / 'out'),
                                   '--rig', 'kitti', *PIPELINE_PARAMS])
    assert line.endswith('(--salvage reads what is left)'), line
    shutil.rmtree(tmp_path / 'T', ignore_errors=True)
