"""The oracles of ``volmap evaluate --oracle``: each peer's layout painted with its own true
targets (the ceiling that its range image or its sampled points set), and the refusals that
pair an oracle with the wrong model."""

import json

import numpy as np
import pytest

from volmap_ros import cli
from volmap_ros.config import load_preset
from volmap_ros.data.sources import open_source
from volmap_ros.data.toy import toy_frames
from volmap_ros.learning.evaluation import PositionOracle, scored_truth
from volmap_ros.peers.pointnet2 import PointNet2, PointNet2Config
from volmap_ros.peers.squeezeseg import SqueezeSeg, SqueezeSegConfig
from volmap_ros.volume import UNLABELLED


@pytest.fixture(scope='module')
def cocoon_frame():
    """The cocoon preset and one simulated frame (the toy boxes are not in the rings' bands)."""
    config = load_preset('cocoon')
    return config, next(iter(open_source('sim:7:1', config)))


def test_the_range_image_oracle_gives_each_point_its_pixels_nearest_label(cocoon_frame) -> None:
    config, frame = cocoon_frame
    net = SqueezeSeg(SqueezeSegConfig.for_rig(config, squeeze_width=2))
    result = PositionOracle(config, net).segment_labelled(frame)
    projected = net.project(frame.points)
    targets = net.position_targets(projected, frame.labels)
    covered = projected.point_index >= 0
    np.testing.assert_array_equal(result.labels[covered],
                                  targets[projected.point_index[covered]])
    assert (result.labels[~covered] == UNLABELLED).all()
    truth = scored_truth(frame, result)
    scored = truth < len(config.class_names)
    # a pixel takes the class of its nearest point: its other points may differ, but rarely
    assert 0.99 < np.mean(result.labels[scored] == truth[scored]) < 1.0


def test_the_sampling_oracle_is_right_on_every_sampled_point() -> None:
    config = load_preset('kitti')
    frame = toy_frames(config, 1, seed=4)[0]
    net = PointNet2(PointNet2Config.for_rig(config, num_points=1024,
                                            npoints=(256, 64, 16, 4)))
    result = PositionOracle(config, net).segment_labelled(frame)
    sampled = net.project(frame.points).source
    np.testing.assert_array_equal(result.labels[sampled], frame.labels[sampled])


def test_evaluate_prints_the_ceiling_of_a_peers_layout(tmp_path, capsys) -> None:
    out = tmp_path / 'ceiling.json'
    assert cli.main(['evaluate', '--preset', 'kitti', '--model', 'squeezeseg', '--oracle',
                     'positions', '--data', 'toy:3:1', '--json', str(out)]) == 0
    printed = capsys.readouterr().out
    assert 'oracle:positions of ' in printed and 'squeezeseg_kitti.pt' in printed
    document = json.loads(out.read_text())
    assert document['iou']['car'] > 0.8


def test_an_oracle_refuses_the_other_models_layout(capsys) -> None:
    assert cli.main(['evaluate', '--preset', 'cocoon', '--oracle', 'positions',
                     '--data', 'toy:3:1']) != 0
    assert '--oracle positions needs' in capsys.readouterr().err
    assert cli.main(['evaluate', '--preset', 'cocoon', '--model', 'squeezeseg', '--oracle',
                     'cell', '--data', 'toy:3:1']) != 0
    assert 'use --oracle positions' in capsys.readouterr().err
