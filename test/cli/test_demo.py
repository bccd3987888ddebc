"""``volmap demo`` in miniature: simulate, segment through segment_bag, score, leave the files."""

import json

import pytest

from volmap_ros import cli
from volmap_ros.bagio import bag_topics
from volmap_ros.model import shipped_weights_path

pytestmark = [pytest.mark.slow]


def test_tiny_demo_leaves_bag_png_and_scores(tmp_path, capsys):
    out = tmp_path / 'demo'
    code = cli.main(['demo', '--out', str(out), '--frames', '4', '--threads', '1', '--quiet',
                     '--backend', 'eager'])
    assert code == 0
    printed = capsys.readouterr().out
    assert 'IoU %' in printed and 'latency per cycle, median ms' in printed
    topics = bag_topics(out / 'drive_labelled')
    assert topics['/volmap/labels'][1] == 4
    assert '/lidar/s1/points' in topics and '/volmap/ground_truth/S1' in topics
    assert (out / 'bev.png').read_bytes()[:4] == b'\x89PNG'
    document = json.loads((out / 'demo.json').read_text())
    assert document['frames'] == 4 and document['points'] > 10_000
    assert document['weights'] == str(shipped_weights_path('cocoon'))
    assert document['iou']['car'] > 0.5  # the shipped weights on a held-out seed
    # Running again replaces the demo's own outputs.
    assert cli.main(['demo', '--out', str(out), '--frames', '2', '--threads', '1', '--quiet',
                     '--backend', 'eager']) == 0
    assert bag_topics(out / 'drive_labelled')['/volmap/labels'][1] == 2
