"""One grouping rule: the node, ``volmap segment-bag`` and the frames that training and
evaluation read from a bag form the same cycles.

test_node_e2e checks that the node publishes exactly the cycles of ``segment_bag`` (same stamps,
same labelled points); here ``segment_bag`` and :func:`volmap_ros.sim.bag.read_frames` are held
against each other on the same bag, so all three agree.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from helpers import make_pipeline
from volmap_ros.config import load_preset
from volmap_ros.data import open_source
from volmap_ros.sim.bag import read_frames


def cycle_keys(cycles: list[Any]) -> list[list[tuple[str, int]]]:
    return [sorted(cycle.group.stamps_ns.items()) for cycle in cycles]


def frame_keys(frames: list[Any]) -> list[list[tuple[str, int]]]:
    return [sorted((scan.sensor, scan.stamp_ns) for scan in frame.clouds if scan is not None)
            for frame in frames]


def test_segment_bag_and_training_frames_are_the_same_cycles(
        sim_bag: Path, offline_run: Any) -> None:
    _out, cycles, _report = offline_run
    config = load_preset('cocoon')
    frames = list(read_frames(sim_bag, config))
    assert len(frames) == len(cycles) > 0
    assert frame_keys(frames) == cycle_keys(cycles)
    assert [f.num_points for f in frames] == [len(c.points) for c in cycles]
    # The bag source of training reads the same frames, with one label per point.
    labelled = list(open_source(f'bag:{sim_bag}', config))
    assert [len(f) for f in labelled] == [len(c.points) for c in cycles]


def test_a_silent_sensor_gives_the_same_partial_cycles(
        sim_bag: Path, weights_path: Path) -> None:
    """S3 on a topic that the bag does not have: both run every cycle at its timeout."""
    from volmap_ros.bagio import iter_messages
    from volmap_ros.offline import BagSegmenter

    silent = 'sensors.S3.topic:=/lidar/s3/silent'
    pipeline = make_pipeline(weights_path, silent)
    segmenter = BagSegmenter(pipeline)
    cycles = []
    topics = [s.topic for s in pipeline.config.sensors if s.name != 'S3']
    for message in iter_messages(sim_bag, topics):
        cycles += segmenter.feed(message.topic, message.log_time_ns, message.msg)
    cycles += segmenter.finish()
    frames = list(read_frames(sim_bag, pipeline.config, ground_truth=False))
    assert cycles and all(cycle.group.missing == ('S3',) for cycle in cycles)
    assert frame_keys(frames) == cycle_keys(cycles)
