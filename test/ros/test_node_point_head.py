"""The point head over real DDS: a segmenter running a checkpoint with a point head publishes,
point for point, what ``segment_bag`` writes with the same checkpoint (both load it through
``pipeline_from_config``; the head runs because the weights carry it)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
from test_node_e2e import assert_same_points, Segmenter, SYNC_TIMEOUT

from helpers import BAG_FRAMES, make_pipeline, NodeProcess, RosProbe, segmenter_command, WIDTHS

pytestmark = [pytest.mark.ros, pytest.mark.slow]


@pytest.fixture(scope='module')
def head_weights(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A deterministic random-init cocoon checkpoint with a point head."""
    import torch

    from volmap_ros.config import config_to_dict, load_preset
    from volmap_ros.model import save_checkpoint, VolMapNet, VolMapNetConfig, with_point_head

    config = load_preset('cocoon')
    torch.manual_seed(4321)
    model = with_point_head(VolMapNet(VolMapNetConfig(4, 6, WIDTHS)), seed=4321)
    path = tmp_path_factory.mktemp('weights') / 'head_cocoon.pt'
    save_checkpoint(path, model, class_names=config.class_names, rig=config_to_dict(config))
    return path


def test_the_node_with_a_point_head_publishes_segment_bags_labels(
        tmp_path: Path, head_weights: Path, sim_bag: Path, ros_probe: RosProbe,
        start_node: Any) -> None:
    from volmap_ros.offline import segment_bag

    pipeline = make_pipeline(head_weights)
    assert pipeline.engine.point_head is not None
    cycles: list[Any] = []
    segment_bag(sim_bag, tmp_path / 'labels', pipeline, on_cycle=cycles.append)
    assert cycles and all('point_head' in cycle.result.timings_ms for cycle in cycles)
    expected = {cycle.stamp_ns: cycle.points for cycle in cycles}
    process = NodeProcess(segmenter_command(head_weights, 'use_sim_time:=true',
                                            'qos.profile:=reliable',
                                            f'sync.timeout:={SYNC_TIMEOUT}'),
                          tmp_path / 'segmenter.log')
    try:
        segmenter = Segmenter(ros_probe, process)
        collected, _log = segmenter.replay(start_node, sim_bag, BAG_FRAMES)
        for sub in segmenter.subs:
            ros_probe.node.destroy_subscription(sub)
    finally:
        status = process.stop()
    assert status == 0, process.log()
    stamps = collected.by_stamp()
    assert sorted(stamps) == sorted(expected), process.log()
    for stamp, [(_arrival, msg)] in stamps.items():
        assert_same_points(msg, expected[stamp])
