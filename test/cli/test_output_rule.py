"""The one output rule (issue 22): no command's output is, contains or lies inside any of its
inputs (through symlinks too), or lies in a bag; refused in one line, exit 2, before any work,
and every input is left byte for byte as it was."""

from __future__ import annotations

import hashlib
import os
from pathlib import Path
import shutil

import pytest

from volmap_ros.bagio import check_paths
from volmap_ros.cli import main as volmap
from volmap_ros.cli.train import check_train_arguments
from volmap_ros.config import load_preset
from volmap_ros.errors import OutputError
from volmap_ros.sim.bag import write_sim_bag
from volmap_ros.sim.scene import SceneConfig
from volmap_ros.sim.sequence import Simulator


@pytest.fixture(scope='module')
def small_bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A real two-frame KITTI-rig bag (a folder with metadata.yaml and one .mcap)."""
    config = load_preset('kitti')
    path = tmp_path_factory.mktemp('rule') / 'e2'
    write_sim_bag(path, config, Simulator(config, SceneConfig(density=0.2), seed=1).frames(2))
    return path


def fingerprint(path: Path) -> dict[str, str]:
    """Relative path -> sha256 of every file below ``path`` (or of ``path`` itself)."""
    files = [path] if path.is_file() else sorted(p for p in path.rglob('*') if p.is_file())
    return {str(f.relative_to(path.parent)): hashlib.sha256(f.read_bytes()).hexdigest()
            for f in files}


def refused(capsys: pytest.CaptureFixture, argv: list[str], match: str,
            *kept: Path) -> str:
    """``volmap argv`` exits 2 with one stderr line naming ``match``; ``kept`` unchanged."""
    before = [fingerprint(path) for path in kept]
    assert volmap([*argv, '-q']) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert err[0].startswith(f'volmap {argv[0]}: ') and match in err[0], err[0]
    assert [fingerprint(path) for path in kept] == before
    return err[0]


@pytest.fixture
def bag(small_bag: Path, tmp_path: Path) -> Path:
    """A fresh copy of the small bag for a test that might (on old code) destroy it."""
    return Path(shutil.copytree(small_bag, tmp_path / 'e2'))


# --------------------------------------------------------------------------- the rule itself

def test_rule_names_each_relation(tmp_path):
    source = tmp_path / 'in'
    source.mkdir()
    cases = {'is that path': source, 'lies inside it': source / 'x.json',
             'contains it': tmp_path}
    for relation, output in cases.items():
        with pytest.raises(OutputError, match=f'--json {output}: would overwrite the input '
                                              f'IN {source}: the output {relation}'):
            check_paths([('--json', output)], [('IN', source)])
    check_paths([('--json', tmp_path / 'in2' / 'x.json')], [('IN', source)])


def test_rule_follows_symlinks(tmp_path):
    source = tmp_path / 'data'
    source.mkdir()
    (tmp_path / 'link').symlink_to(source)
    with pytest.raises(OutputError, match='the output lies inside it'):
        check_paths([('OUT', tmp_path / 'link' / 'out')], [('IN', source)])
    with pytest.raises(OutputError, match='the output is that path'):
        check_paths([('OUT', source)], [('IN', tmp_path / 'link')])


def test_rule_refuses_a_file_of_any_bag_and_two_equal_outputs(small_bag, tmp_path):
    with pytest.raises(OutputError, match=f'lies inside the bag {small_bag}'):
        check_paths([('--json', small_bag / 'metadata.yaml')], [])
    bare = Path(shutil.copy(next(small_bag.glob('*.mcap')), tmp_path / 'drive.mcap'))
    with pytest.raises(OutputError, match='is a bag file'):
        check_paths([('--json', bare)], [])
    with pytest.raises(OutputError, match='is also the output --json'):
        check_paths([('--json', tmp_path / 'a'), ('--bev', tmp_path / '.' / 'a')], [])


# --------------------------------------------------------------------------- evaluate

@pytest.mark.parametrize('option', ['--json', '--bev', '--confusion-png', '--iou-by-range-png'])
def test_evaluate_output_never_in_its_bag(bag, capsys, option):
    mcap = next(bag.glob('*.mcap'))
    for target in (mcap, bag / 'metadata.yaml', bag / 'new.png'):
        refused(capsys, ['evaluate', '--data', f'bag:{bag}', '--max-frames', '1', option,
                         str(target)], 'would overwrite the input --data bag:', bag)


def test_evaluate_symlinked_and_clashing_outputs(bag, tmp_path, capsys):
    link = tmp_path / 'link'
    link.symlink_to(bag)
    refused(capsys, ['evaluate', '--data', f'bag:{bag}', '--json', str(link / 'r.json')],
            'the output lies inside it', bag)
    refused(capsys, ['evaluate', '--data', f'bag:{link}', '--json', str(bag / 'r.json')],
            'the output lies inside it', bag)
    numbers = tmp_path / 'r.json'
    numbers.write_text('{}')
    refused(capsys, ['evaluate', '--data', f'bag:{bag}', '--json', str(numbers),
                     '--iou-by-range-png', str(tmp_path / 'r.png')],
            'is also the output --json', numbers)


def test_evaluate_output_never_its_weights(bag, tmp_path, capsys):
    weights = tmp_path / 'w.pt'
    weights.write_bytes(b'weights')
    refused(capsys, ['evaluate', '--data', f'bag:{bag}', '--weights', str(weights),
                     '--json', str(weights)], 'input --weights', weights)


# --------------------------------------------------------------------------- segment-bag

def test_segment_bag_single(bag, tmp_path, capsys):
    refused(capsys, ['segment-bag', str(bag), str(bag), '--overwrite'], 'is that path', bag)
    refused(capsys, ['segment-bag', str(bag), str(bag / 'inner')], 'lies inside it', bag)
    refused(capsys, ['segment-bag', str(bag), str(tmp_path), '--overwrite'], 'contains it',
            bag)
    link = tmp_path / 'link'
    link.symlink_to(bag)
    refused(capsys, ['segment-bag', str(bag), str(link), '--overwrite'], 'is that path', bag)
    out = tmp_path / 'out'
    out.mkdir()
    weights = out / 'model.pt'
    weights.write_bytes(b'weights')
    refused(capsys, ['segment-bag', str(bag), str(out), '--overwrite', '--weights',
                     str(weights)], 'input --weights', weights)


def test_segment_bag_many_checks_every_output_against_every_input(
        small_bag, tmp_path, capsys, monkeypatch):
    """``volmap segment-bag q/d1 q/lab/d1 q/lab --overwrite``: q/lab/d1 is an input."""
    shutil.copytree(small_bag, tmp_path / 'q' / 'd1')
    shutil.copytree(small_bag, tmp_path / 'q' / 'lab' / 'd1')
    monkeypatch.chdir(tmp_path)
    line = refused(capsys, ['segment-bag', 'q/d1', 'q/lab/d1', 'q/lab', '--overwrite', '--rig',
                            'kitti'], 'would overwrite the input IN q/lab/d1', tmp_path / 'q')
    assert line.startswith('volmap segment-bag: OUT q/lab')


def test_segment_bag_many_output_inside_another_bag(small_bag, tmp_path, capsys):
    one, two = (Path(shutil.copytree(small_bag, tmp_path / name)) for name in ('a', 'b'))
    refused(capsys, ['segment-bag', str(one), str(two), str(one / 'labelled')],
            'lies inside it', one, two)


# --------------------------------------------------------------------------- the others

def test_simulate(bag, tmp_path, capsys):
    refused(capsys, ['simulate', '--rig', 'kitti', '--frames', '1', '--out', str(bag / 'sub')],
            'lies inside the bag', bag)
    out = tmp_path / 'out'
    out.mkdir()
    rig = out / 'rig.yaml'
    shutil.copy(Path(__file__).resolve().parents[2] / 'config' / 'kitti.yaml', rig)
    refused(capsys, ['simulate', '--rig', str(rig), '--frames', '1', '--out', str(out),
                     '--overwrite'], 'input --rig', rig)


def train_args(*argv: str):
    """The parsed options of ``volmap train argv``."""
    import argparse

    from volmap_ros.cli import train as command
    parser = argparse.ArgumentParser()
    command.add_arguments(parser)
    return parser.parse_args(list(argv))


def test_train_never_overwrites_what_it_starts_from(tmp_path, capsys):
    run = tmp_path / 'T'
    run.mkdir()
    model = run / 'model.pt'
    model.write_bytes(b'checkpoint')
    refused(capsys, ['train', '--data', 'toy:1:2', '--epochs', '1', '--widths', '2,2,2,2',
                     '--init', str(model), '--output', str(run)],
            f'--output {model}: would overwrite the input --init', model)
    for name in ('best.pt', 'last.pt'):
        shutil.copy(model, run / name)
        with pytest.raises(OutputError, match='input --init'):
            check_train_arguments(train_args('--data', 'toy:1:2', '--init', str(run / name),
                                             '--output', str(run)))
    (run / 'train_frames.npz').write_bytes(b'frames')
    with pytest.raises(OutputError, match='input --data cache:'):
        check_train_arguments(train_args('--data', f'cache:{run}/train_frames.npz',
                                         '--output', str(run)))
    with pytest.raises(OutputError, match='input --resume'):
        check_train_arguments(train_args('--data', 'toy:1:2', '--resume', str(model),
                                         '--output', str(run)))
    # Resuming a run in its own folder continues (and replaces) its last.pt by design.
    check_train_arguments(train_args('--data', 'toy:1:2', '--resume', str(run / 'last.pt'),
                                     '--output', str(run)))
    check_train_arguments(train_args('--data', f'cache:{run}/train_frames.npz', '--no-cache',
                                     '--output', str(run)))


def test_train_library_refuses_init_among_its_checkpoints(tmp_path):
    from volmap_ros.data.toy import toy_frames
    from volmap_ros.learning.training import train, TrainingError, TrainOptions

    config = load_preset('cocoon')
    with pytest.raises(TrainingError, match='overwrite the checkpoint it starts from'):
        train(config, toy_frames(config, 1, 0), [],
              TrainOptions(output=str(tmp_path), init=str(tmp_path / 'model.pt')))


def test_compare(bag, tmp_path, capsys):
    refused(capsys, ['compare', '--data', f'bag:{bag}', '--json', str(bag / 'c.json')],
            'input --data bag:', bag)
    weights = tmp_path / 'w.pt'
    weights.write_bytes(b'weights')
    refused(capsys, ['compare', '--checkpoint', f'mine={weights}', '--markdown', str(weights)],
            'input --checkpoint', weights)


def test_bench(tmp_path, capsys):
    peers = tmp_path / 'peers.json'
    peers.write_text('{"kitti": {"squeezeseg": 10}}')
    refused(capsys, ['bench', '--presets', 'kitti', '--peers', str(peers), '--json',
                     str(peers)], 'input --peers', peers)
    weights = tmp_path / 'w.pt'
    weights.write_bytes(b'weights')
    refused(capsys, ['bench', '--presets', 'kitti', '--weights', str(weights), '--json',
                     str(tmp_path / '.' / 'w.pt')], 'input --weights', weights)


def test_demo(bag, tmp_path, capsys):
    refused(capsys, ['demo', '--out', str(bag / 'demo')], 'lies inside the bag', bag)
    out = tmp_path / 'demo'
    old = Path(shutil.copytree(bag, out / 'drive'))
    weights = old / 'model.pt'
    weights.write_bytes(b'weights')
    refused(capsys, ['demo', '--out', str(out), '--weights', str(weights)], 'input --weights',
            old)
    assert os.path.exists(weights)


def test_sim_vs_real(tmp_path, capsys):
    scans = tmp_path / 'kitti'
    (scans / 'velodyne').mkdir(parents=True)
    refused(capsys, ['sim-vs-real', '--real', f'kitti:{scans}:0-3', '--json',
                     str(scans / 'stats.json')], 'input --real kitti:', scans)
    refused(capsys, ['sim-vs-real', '--real', f'tracking:{scans}:0001', '--json',
                     str(scans)], 'the output is that path', scans)
