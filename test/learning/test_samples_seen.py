"""Budgets on record (issue #24): every checkpoint of ``volmap train`` counts the training
samples its weights have seen, its ``--init`` chain included, exactly across a mid-epoch
``--resume``; ``volmap compare`` and ``volmap evaluate`` print them; the shipped weights hold
what ``tools/backfill_samples_seen.py`` works out from their records."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path
import sys

import pytest
import torch

from helpers import sigterm_in_training
from volmap_ros import cli
from volmap_ros.config import config_to_dict, load_preset
from volmap_ros.data.toy import toy_frames
from volmap_ros.learning import training
from volmap_ros.learning.comparison import Contender, samples_columns
from volmap_ros.learning.training import SAMPLES_COUNTED, SamplesSeen, train, TrainOptions
from volmap_ros.model import load_checkpoint, save_checkpoint, VolMapNet, VolMapNetConfig

FRAMES, BATCH, EPOCHS = 8, 4, 2
REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope='module')
def cocoon():
    return load_preset('cocoon')


@pytest.fixture(scope='module')
def frames(cocoon):
    return toy_frames(cocoon, FRAMES, seed=0, ground_points=300)


def options(tmp_path, name, **overrides):
    values = {'epochs': EPOCHS, 'batch_size': BATCH, 'optimizer': 'adam', 'lr': 2e-3,
              'widths': (4, 4, 4, 4), 'output': str(tmp_path / name), 'progress': False,
              'seed': 2, 'threads': 1}
    values.update(overrides)
    return TrainOptions(**values)


def budget(path):
    """The budget fields of a checkpoint's ``extra.training``."""
    recorded = load_checkpoint(path)['extra']['training']
    return {k: recorded.get(k) for k in ('samples_seen', 'samples_trained', 'samples_seen_exact',
                                         'init_samples_seen', 'init_checkpoint')}


def _checkpoint(path, cocoon, training_extra):
    torch.manual_seed(0)
    model = VolMapNet(VolMapNetConfig(in_channels=cocoon.grid.channels, widths=(4, 4, 4, 4)))
    save_checkpoint(path, model.eval(), class_names=cocoon.class_names,
                    rig=config_to_dict(cocoon), extra={'training': training_extra})
    return path


def test_a_run_counts_epochs_times_frames_and_model_pt_stops_at_the_chosen_epoch(
        tmp_path, cocoon, frames, monkeypatch):
    # Epoch 0 validates best, so model.pt holds epoch 0's weights and last.pt both epochs'.
    scores = iter([0.5, 0.1])
    monkeypatch.setattr(training, 'validate',
                        lambda *_: {'val_miou_objects': next(scores), 'val_iou': {}})
    result = train(cocoon, frames, frames[:1], options(tmp_path, 'run'))
    assert [h['samples'] for h in result.history] == [FRAMES] * EPOCHS
    last = budget(result.last_path)
    assert last['samples_seen'] == last['samples_trained'] == EPOCHS * FRAMES
    assert last['samples_seen_exact'] and last['init_checkpoint'] is None
    assert budget(result.export_path)['samples_seen'] == FRAMES  # the chosen epoch 0
    seen = SamplesSeen.of(load_checkpoint(result.last_path))
    assert (seen.text(), seen.source) == (f'{EPOCHS * FRAMES}', SAMPLES_COUNTED)


def test_init_adds_its_samples_and_resume_mid_epoch_counts_as_unbroken(
        tmp_path, cocoon, frames, monkeypatch):
    start = str(_checkpoint(tmp_path / 'start.pt', cocoon, {'samples_seen': 100}))
    straight = train(cocoon, frames, [], options(tmp_path, 'straight', init=start))
    expected = budget(straight.last_path)
    assert expected['init_samples_seen'] == 100
    assert expected['samples_seen'] == 100 + EPOCHS * FRAMES
    assert expected['samples_trained'] == EPOCHS * FRAMES
    assert expected['init_checkpoint']['path'] == start
    assert expected['init_checkpoint']['name'] == 'start.pt'

    restore_after_step = sigterm_in_training(monkeypatch, epoch=1, step=1)
    stopped = train(cocoon, frames, [], options(tmp_path, 'stopped', init=start))
    assert stopped.interrupted == 'SIGTERM'
    # Mid-epoch: the first epoch and the one batch of the second.
    assert budget(stopped.last_path)['samples_trained'] == FRAMES + BATCH
    mid_epoch = load_checkpoint(stopped.last_path)
    restore_after_step()
    resumed = train(cocoon, frames, [], options(tmp_path, 'stopped', init=start,
                                                resume=str(stopped.last_path)))
    assert budget(resumed.last_path) == expected
    assert budget(resumed.export_path)['samples_seen'] == budget(straight.export_path)[
        'samples_seen']
    # A last.pt from before the count: its history and the epoch in flight give it back; its
    # --init's count is not on record, so the total is unknown.
    older = mid_epoch
    del older['extra']['samples_done']
    for epoch in older['extra']['history']:
        del epoch['samples']
    older['extra']['training'] = {k: v for k, v in older['extra']['training'].items()
                                  if not k.startswith(('samples', 'init_'))}
    torch.save(older, tmp_path / 'older_last.pt')
    again = train(cocoon, frames, [], options(tmp_path, 'again', init=start,
                                              resume=str(tmp_path / 'older_last.pt')))
    recorded = budget(again.last_path)
    assert recorded['samples_trained'] == EPOCHS * FRAMES and recorded['samples_seen'] is None
    assert recorded['init_checkpoint']['path'] == start


def test_an_init_without_the_field_makes_the_count_unknown(tmp_path, cocoon, frames):
    older = tmp_path / 'older.pt'
    save_checkpoint(older, VolMapNet(VolMapNetConfig(in_channels=cocoon.grid.channels,
                                                     widths=(4, 4, 4, 4))),
                    class_names=cocoon.class_names, rig=config_to_dict(cocoon))
    result = train(cocoon, frames, [], options(tmp_path, 'run', epochs=1, init=str(older)))
    recorded = budget(result.last_path)
    assert recorded['samples_seen'] is None and recorded['samples_trained'] == FRAMES
    assert SamplesSeen.of(load_checkpoint(result.last_path)).text() == 'unknown'
    assert SamplesSeen.of(load_checkpoint(older)).text() == 'unknown'


def row_of(table, model):
    """The first row of ``model`` in a printed or Markdown table (the accuracy table's)."""
    return next(line for line in table.splitlines()
                if line.replace('|', ' ').split()[:1] == [model])


def test_compare_and_evaluate_print_the_samples_seen(tmp_path, cocoon, capsys):
    counted = _checkpoint(tmp_path / 'counted.pt', cocoon, {'samples_seen': 12345})
    bound = _checkpoint(tmp_path / 'bound.pt', cocoon, {'samples_seen': 4000,
                                                        'samples_seen_exact': False})
    older = _checkpoint(tmp_path / 'older.pt', cocoon, {})
    out_json, out_md = tmp_path / 'cmp.json', tmp_path / 'cmp.md'
    assert cli.main(['compare', '--preset', 'cocoon', '--checkpoint', f'a={counted}',
                     '--checkpoint', f'b={bound}', '--checkpoint', f'c={older}',
                     '--data', 'toy:1:1', '--engines', 'eager', '--cycles', '1',
                     '--warmup', '0', '--timing-frames', '1', '--threads', '1',
                     '--pause-ms', '0', '--json', str(out_json),
                     '--markdown', str(out_md)]) == 0
    printed = capsys.readouterr().out
    rows = {r['model']: r for r in json.loads(out_json.read_text())['accuracy']['toy:1:1']}
    assert rows['a']['samples_seen'] == 12345 and rows['a']['samples_ratio_to_volmap'] == 1.0
    assert rows['b']['samples_seen'] == 4000 and not rows['b']['samples_seen_exact']
    assert rows['b']['samples_ratio_bound'] == '<='
    assert rows['c']['samples_seen'] is None and rows['c']['samples_ratio_to_volmap'] is None
    markdown = out_md.read_text()
    assert '| mIoU objects | samples seen | vs VolMap |' in markdown
    for text in (markdown, printed):
        assert '12,345' in row_of(text, 'a') and '1.00x' in row_of(text, 'a')
        assert '<= 4,000' in row_of(text, 'b') and '<= 0.32x' in row_of(text, 'b')
        assert 'unknown' in row_of(text, 'c')
        assert row_of(text, 'geometric').rstrip(' |').endswith('n/a')

    assert cli.main(['evaluate', '--preset', 'cocoon', '--weights', str(counted), '--data',
                     'toy:1:1', '--threads', '1', '--backend', 'eager',
                     '--json', str(tmp_path / 'e.json')]) == 0
    assert 'training samples seen: 12,345' in capsys.readouterr().out
    assert json.loads((tmp_path / 'e.json').read_text())['samples_seen'] == 12345
    assert cli.main(['evaluate', '--preset', 'cocoon', '--weights', str(older), '--data',
                     'toy:1:1', '--threads', '1', '--backend', 'eager']) == 0
    assert 'training samples seen: unknown' in capsys.readouterr().out


def test_the_ratio_to_volmap_says_which_way_a_bound_goes():
    rows = samples_columns([
        Contender('v', 'volmap', None, samples=SamplesSeen(2000, exact=False)),
        Contender('p', 'squeezeseg', None, samples=SamplesSeen(1000)),
        Contender('q', 'squeezeseg', None, samples=SamplesSeen(500, exact=False)),
        Contender('old', 'squeezeseg', None)])
    ratios = [(rows[n]['samples_ratio_to_volmap'], rows[n]['samples_ratio_bound'])
              for n in ('v', 'p', 'q', 'old')]
    assert ratios == [(1.0, '~'), (0.5, '>='), (0.25, '~'), (None, '')]


def _backfill_tool(monkeypatch):
    spec = importlib.util.spec_from_file_location(
        'backfill_samples_seen', REPO / 'tools' / 'backfill_samples_seen.py')
    module = importlib.util.module_from_spec(spec)
    monkeypatch.setitem(sys.modules, spec.name, module)  # its dataclasses look it up
    spec.loader.exec_module(module)
    return module


def test_the_shipped_weights_hold_their_backfilled_budget(capsys, monkeypatch):
    tool = _backfill_tool(monkeypatch)
    # One process drops an epoch's last short batch once it has two full ones.
    frames = (421, 437, 271, 12, 16)
    assert [tool.epoch_samples(f, 8) for f in frames] == [416, 432, 264, 12, 16]
    assert tool.main(['--weights', str(REPO / 'volmap_ros' / 'weights'), '--check']) == 0
    assert capsys.readouterr().out.count('(already recorded)') == len(tool.SHIPPED)
    for name in tool.SHIPPED:
        seen = SamplesSeen.of(load_checkpoint(REPO / 'volmap_ros' / 'weights' / name))
        assert seen.count and seen.source.startswith('backfilled from ')
    # the files shipped since training counted carry the run's own exact count
    for path in sorted((REPO / 'volmap_ros' / 'weights').glob('*.pt')):
        if path.name not in tool.SHIPPED:
            seen = SamplesSeen.of(load_checkpoint(path))
            assert seen.count and seen.exact and seen.source == 'counted by volmap train', path


@pytest.mark.parametrize('minutes, mid_epoch_saves', [(1e-9, [1, 1]), (60.0, [])])
def test_checkpoint_minutes_saves_mid_epoch_when_the_time_has_passed(
        tmp_path, cocoon, frames, monkeypatch, minutes, mid_epoch_saves):
    # 8 frames in batches of 4: 2 steps an epoch; the epoch's last step is saved with the
    # validation, so a clock that is always due saves after step 1 of each epoch, an hour never.
    saves = []
    real_save = training._save

    def spy(run, path, extra):
        if path == run.last_path and 0 < extra.get('step', 0) < extra['steps_per_epoch']:
            saves.append(extra['step'])
        real_save(run, path, extra)

    monkeypatch.setattr(training, '_save', spy)
    result = train(cocoon, frames, frames[:1],
                   options(tmp_path, f'minutes{minutes}', checkpoint_minutes=minutes))
    assert saves == mid_epoch_saves
    assert budget(result.last_path)['samples_seen'] == EPOCHS * FRAMES
