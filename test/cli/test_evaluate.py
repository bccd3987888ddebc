"""Evaluation: IoU on raw points through the pipeline, ablation, JSON form, the BEV picture."""

import json

import numpy as np
import pytest
import torch

from volmap_ros import cli
from volmap_ros.config import config_to_dict, load_preset
from volmap_ros.data.frames import LabelledFrame, select_sensors
from volmap_ros.data.toy import toy_frames
from volmap_ros.learning.evaluation import (ablation_table, evaluate_model, scored_truth,
                                            segment_frame)
from volmap_ros.model import save_checkpoint, VolMapNet, VolMapNetConfig
from volmap_ros.pipeline import VolMapPipeline
from volmap_ros.viz import bev_comparison, class_palette
from volmap_ros.volume import UNLABELLED


class OracleNet(VolMapNet):
    """A 'network' that returns fixed logits: class ``target`` everywhere, or a given map."""

    def __init__(self, cell_classes: np.ndarray, shape: tuple[int, int], channels: int = 4):
        super().__init__(VolMapNetConfig(in_channels=channels, widths=(4, 4, 4, 4)))
        self.cell_classes = torch.from_numpy(cell_classes.astype(np.int64)).reshape(shape)

    def forward(self, x):
        logits = torch.nn.functional.one_hot(self.cell_classes, 6).permute(2, 0, 1).float()
        return (10 * logits)[None].expand(x.shape[0], -1, -1, -1)


@pytest.fixture(scope='module')
def cocoon():
    return load_preset('cocoon')


def perfect_cells(config, frame):
    """The true majority class of every cell (background where empty)."""
    from volmap_ros.volume import cell_labels, VolumeEncoder
    encoder = VolumeEncoder(config.grid)
    cells = cell_labels(encoder.cell_index(frame.points.xyz), frame.labels, encoder.num_cells, 6)
    return np.where(cells == UNLABELLED, 0, cells)


def test_iou_on_raw_points_matches_a_hand_count(cocoon):
    frame = toy_frames(cocoon, 1, seed=5, ground_points=500)[0]
    model = OracleNet(perfect_cells(cocoon, frame), (150, 100)).eval()
    result = evaluate_model(model, cocoon, [frame])[cocoon.sensor_names]
    # Hand count: each point takes its cell's majority class; IoU per class from the points.
    predicted = perfect_cells(cocoon, frame)[
        np.floor((frame.points.xyz[:, 0] + 30) / 0.4).astype(int) * 100
        + np.floor((frame.points.xyz[:, 1] + 20) / 0.4).astype(int)]
    for cls in (0, 1, 3):
        truth, pred = frame.labels == cls, predicted == cls
        expected = (truth & pred).sum() / (truth | pred).sum()
        assert result.confusion.iou()[cls] == pytest.approx(expected)
    assert result.confusion.points == len(frame)
    assert result.frames == 1
    document = result.to_dict(cocoon.class_names)
    assert set(document) >= {'iou', 'miou', 'points', 'frames'}
    assert document['iou']['van'] is None            # absent from truth and prediction
    assert 0.9 < document['iou']['car'] <= 1.0       # a fraction, not a percentage
    json.dumps(document, allow_nan=False)


def test_points_outside_the_roi_are_not_counted(cocoon):
    frame = toy_frames(cocoon, 1, seed=6, ground_points=300)[0]
    far = frame.points.select(np.arange(10))
    far.xyz = far.xyz + np.array([100.0, 0.0, 0.0], np.float32)
    from volmap_ros.data.frames import sort_by_sensor
    from volmap_ros.fusion import fuse
    points, labels = sort_by_sensor(fuse([frame.points, far]),
                                    np.concatenate([frame.labels, np.full(10, 1, np.uint8)]))
    joined = LabelledFrame(points, labels)
    model = OracleNet(np.zeros(15000), (150, 100)).eval()
    pipeline = VolMapPipeline.from_model(cocoon, model, 'eager')
    result = segment_frame(pipeline, joined)
    truth = scored_truth(joined, result)
    assert (truth[result.cell_index < 0] == UNLABELLED).sum() == 10
    evaluation = evaluate_model(model, cocoon, [joined])[cocoon.sensor_names]
    assert evaluation.confusion.points == len(frame)


def test_sensor_ablation_counts_only_the_used_sensors(cocoon):
    frames = toy_frames(cocoon, 2, seed=7, ground_points=300)
    model = OracleNet(np.zeros(15000), (150, 100)).eval()
    sets = [cocoon.sensor_names, ('S5',), ('S1',), ('S1', 'S5')]
    results = evaluate_model(model, cocoon, frames, sensor_sets=sets)
    for names in sets[1:]:
        expected = sum(len(select_sensors(f, cocoon, names)) for f in frames)
        assert results[names].confusion.points == expected
    table = ablation_table(results, cocoon.class_names)
    assert 'S1 + S5' in table and 'car' in table


def test_bev_picture(cocoon, tmp_path):
    frame = toy_frames(cocoon, 1, seed=8, ground_points=300)[0]
    image = bev_comparison(frame.points.xyz, frame.labels, frame.labels, cocoon.grid,
                           cocoon.class_names, title='test')
    assert image.size[0] > 2 * 480 and image.size[1] > 680  # ROI + 4 m margins, axes
    pixels = np.asarray(image)
    car_colour = class_palette(cocoon.class_names)[1]
    assert (pixels == car_colour).all(axis=2).sum() > 100


def test_evaluate_command_json_and_png(cocoon, tmp_path, capsys):
    torch.manual_seed(0)
    model = VolMapNet(VolMapNetConfig(in_channels=4, num_classes=6, widths=(4, 8, 8, 8)))
    weights = tmp_path / 'w.pt'
    save_checkpoint(weights, model, class_names=cocoon.class_names, rig=config_to_dict(cocoon))
    out_json, out_png = tmp_path / 'r.json', tmp_path / 'bev.png'
    code = cli.main(['evaluate', '--weights', str(weights), '--data', 'toy:3:2', '--ablation',
                     '--json', str(out_json), '--bev', str(out_png), '--bev-frame', '1',
                     '--threads', '1'])
    assert code == 0
    printed = capsys.readouterr().out
    assert 'truth \\ pred' in printed and 'sensor ablation' in printed
    document = json.loads(out_json.read_text())
    assert set(document['iou']) == set(cocoon.class_names)
    assert document['frames'] == 2 and document['points'] > 0
    assert all(v is None or 0.0 <= v <= 1.0 for v in document['iou'].values())
    assert set(document['ablation']) == {'S1+S2+S3+S4+S5', 'S5', 'S1', 'S1+S5'}
    assert out_png.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    code = cli.main(['evaluate', '--weights', str(weights), '--data', 'toy:3:1', '--sensors',
                     'S1,S5', '--json', str(out_json), '--threads', '1'])
    assert code == 0
    assert json.loads(out_json.read_text())['sensors'] == ['S1', 'S5']
    capsys.readouterr()
    assert cli.main(['evaluate', '--weights', str(weights), '--data', 'toy:3:1', '--sensors',
                     'S9']) == 2
    assert "volmap evaluate: no sensor named 'S9'" in capsys.readouterr().err


def test_kitti_sources_imply_the_kitti_preset():
    import argparse

    from volmap_ros.cli.common import resolve_preset

    def preset(specs, given=None):
        return resolve_preset(argparse.Namespace(preset=given), specs)

    assert preset(['kitti-tracking:x', 'semantickitti:y']) == 'kitti'
    assert preset(['kitti:x', 'sim:1-2']) == 'cocoon'
    assert preset(['sim:1-2']) == 'cocoon'
    assert preset(['kitti:x'], given='cocoon') == 'cocoon'


def test_evaluate_scores_the_sources_one_after_another(cocoon):
    from volmap_ros.learning.evaluation import (evaluate, EvaluateOptions, evaluate_frames,
                                                sensor_pipelines)

    options = EvaluateOptions(data=('toy:3:2', 'toy:4:1'), model='geometric', ablation=True,
                              bev_frame=2, by_range=True)
    report = evaluate(cocoon, options)
    assert report.weights == 'geometric' and report.main_set == cocoon.sensor_names
    assert list(report.results) == [cocoon.sensor_names, ('S5',), ('S1',), ('S1', 'S5')]
    assert report.main.frames == 3 and report.damage == []
    # The same counts as each source alone, added up; the BEV frame numbers run on.
    pipelines = sensor_pipelines(cocoon, None, [cocoon.sensor_names], 'eager')
    first, second = (evaluate_frames(pipelines, toy_frames(cocoon, count, seed=seed),
                                     cocoon)[cocoon.sensor_names]
                     for seed, count in ((3, 2), (4, 1)))
    np.testing.assert_array_equal(report.main.confusion.matrix,
                                  first.confusion.matrix + second.confusion.matrix)
    frame, result = report.bev
    np.testing.assert_array_equal(frame.points.xyz, toy_frames(cocoon, 1, seed=4)[0].points.xyz)
    assert len(result.labels) == len(frame)
    in_bins = sum(sum(b['points'].values()) for b in report.by_range.to_dict())
    assert in_bins == report.main.confusion.points
    document = report.document()
    assert document['frames'] == 3 and document['data'] == ['toy:3:2', 'toy:4:1']
    assert set(document['ablation']) == {'S1+S2+S3+S4+S5', 'S5', 'S1', 'S1+S5'}
    assert 'iou_by_range' in document and document['weights'] == 'geometric'


def test_compare_scores_with_the_evaluation_loop(cocoon):
    from volmap_ros.learning.comparison import Contender, score

    frames = toy_frames(cocoon, 2, seed=9, ground_points=300)
    model = OracleNet(perfect_cells(cocoon, frames[0]), (150, 100)).eval()
    scores = score([Contender('oracle', 'volmap', model)], {'toy': frames}, cocoon)
    alone = evaluate_model(model, cocoon, frames)[cocoon.sensor_names]
    np.testing.assert_array_equal(scores['toy']['oracle'].confusion.matrix,
                                  alone.confusion.matrix)
    assert scores['toy']['oracle'].frames == 2


def test_a_range_class_the_rig_does_not_have(tmp_path, capsys):
    code = cli.main(['evaluate', '--model', 'geometric', '--data', 'toy:3:1',
                     '--iou-by-range-png', str(tmp_path / 'r.png'), '--range-class', 'tank'])
    assert code == 2
    assert "volmap evaluate: --range-class 'tank' is not a class of" in capsys.readouterr().err
