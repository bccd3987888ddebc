"""Training the point head: ``--point-head joint`` trains all, ``frozen`` the head alone on
``--init`` weights (the backbone and its BatchNorm statistics unchanged); the oracle."""

from __future__ import annotations

import numpy as np
import torch

from volmap_ros import cli
from volmap_ros.config import load_preset
from volmap_ros.data.toy import toy_frames
from volmap_ros.learning.evaluation import CellOracle, scored_truth
from volmap_ros.model import load_checkpoint
from volmap_ros.volume import cell_labels, VolumeEncoder

TRAIN = ['train', '--preset', 'cocoon', '--data', 'toy:1:4', '--epochs', '1', '--batch-size',
         '2', '--optimizer', 'adam', '--lr', '2e-3', '--widths', '4,4,8,8', '--threads', '1',
         '--no-cache', '--quiet']


def states(path) -> dict[str, torch.Tensor]:
    return load_checkpoint(path)['state_dict']


def test_joint_then_frozen_training(tmp_path) -> None:
    plain, joint, frozen = (tmp_path / name for name in ('plain', 'joint', 'frozen'))
    assert cli.main([*TRAIN, '--output', str(plain)]) == 0
    assert cli.main([*TRAIN, '--point-head', 'joint', '--init', str(plain / 'model.pt'),
                     '--val', 'toy:2:1', '--output', str(joint)]) == 0
    checkpoint = load_checkpoint(joint / 'model.pt')
    assert checkpoint['model_config']['point_hidden'] == 16
    start, trained = states(plain / 'model.pt'), states(joint / 'model.pt')
    assert any(not torch.equal(start[k], trained[k]) for k in start)  # joint: all train
    assert np.isfinite(checkpoint['extra']['training']['last']['loss'])
    assert cli.main([*TRAIN, '--point-head', 'frozen', '--init', str(joint / 'model.pt'),
                     '--point-loss-weight', '2', '--output', str(frozen)]) == 0
    after = states(frozen / 'model.pt')
    backbone = [k for k in trained if not k.startswith('point_head.')]
    assert any('running_mean' in k for k in backbone)
    assert all(torch.equal(trained[k], after[k]) for k in backbone)  # BatchNorm stats too
    assert any(not torch.equal(trained[k], after[k]) for k in trained if k not in backbone)


def test_frozen_needs_init_weights(tmp_path, capsys) -> None:
    assert cli.main([*TRAIN, '--point-head', 'frozen', '--output', str(tmp_path / 'f')]) != 0
    assert '--init' in capsys.readouterr().err


def test_the_cell_oracle_paints_each_cell_with_its_true_majority() -> None:
    config = load_preset('cocoon')
    frame = toy_frames(config, 1, seed=3)[0]
    result = CellOracle(config).segment_labelled(frame)
    encoder = VolumeEncoder(config.grid)
    cell = encoder.cell_index(frame.points.xyz)
    majority = cell_labels(cell, frame.labels, encoder.num_cells, len(config.class_names))
    inside = cell >= 0
    np.testing.assert_array_equal(result.labels[inside], majority[cell[inside]])
    truth = scored_truth(frame, result)
    assert np.mean(result.labels[truth < 6] == truth[truth < 6]) > 0.9
