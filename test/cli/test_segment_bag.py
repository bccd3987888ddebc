"""``volmap segment-bag``: the node's pipeline and grouping over a bag, without DDS."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Callable

import numpy as np
import pytest

from helpers import BAG_FRAMES, make_pipeline
from volmap_ros.bagio import bag_topics, iter_messages, open_writer
from volmap_ros.config import load_preset
from volmap_ros.offline import segment_bag
from volmap_ros.pipeline import OUTPUT_DTYPE
from volmap_ros.pointcloud import read_points
from volmap_ros.sim.bag import read_frames
from volmap_ros.stamps import NS_PER_S, stamp_to_ns

CONFIG = load_preset('cocoon')
LABELS = '/volmap/labels'


def labels_of(bag: Path) -> dict[int, tuple[int, np.ndarray, str]]:
    """Header stamp -> (log time, points, frame_id) of every /volmap/labels message of a bag."""
    return {stamp_to_ns(m.msg.header.stamp): (m.log_time_ns, read_points(m.msg),
                                              m.msg.header.frame_id)
            for m in iter_messages(bag, [LABELS])}


def derived_bag(source: Path, out: Path, change: Callable[[Any], Any | None]) -> Path:
    """A copy of ``source`` where ``change(message)`` returns the message to write (or None)."""
    topics = bag_topics(source)
    with open_writer(out) as writer:
        for topic, (msgtype, _count) in topics.items():
            writer.add_topic(topic, msgtype)
        for message in iter_messages(source):
            msg = change(message)
            if msg is not None:
                writer.write(message.topic, message.log_time_ns, msg)
    return out


def test_every_frame_gets_labels_and_every_topic_is_copied(offline_run: Any, sim_bag: Path
                                                           ) -> None:
    out, cycles, report = offline_run
    assert report.cycles == BAG_FRAMES and report.complete == BAG_FRAMES
    assert report.problems == {} and report.skipped_topics == []
    source, result = bag_topics(sim_bag), bag_topics(out)
    assert result.pop(LABELS) == ('sensor_msgs/msg/PointCloud2', BAG_FRAMES)
    assert result == source
    labels = labels_of(out)
    frames = list(read_frames(sim_bag, CONFIG, ground_truth=False))
    assert sorted(labels) == [f.stamp_ns for f in frames]  # S1 has stamp offset 0
    for cycle in cycles:
        log_time, points, frame_id = labels[cycle.stamp_ns]
        assert frame_id == 'base_link'
        assert points.dtype.names == OUTPUT_DTYPE.names
        np.testing.assert_array_equal(points, cycle.points)
        # written when the last cloud (S5, 16 ms after S1) completed the cycle
        assert log_time == cycle.stamp_ns + 16_000_000


def test_offered_qos_is_kept(offline_run: Any) -> None:
    from rosbags.rosbag2 import Reader

    with Reader(offline_run[0]) as reader:
        qos = {c.topic: c.ext.offered_qos_profiles for c in reader.connections}
    assert qos['/tf_static'][0].durability.name == 'TRANSIENT_LOCAL'


def test_labels_equal_the_pipeline_on_the_bags_frames(offline_run: Any, sim_bag: Path,
                                                      weights_path: Path) -> None:
    pipeline = make_pipeline(weights_path)
    labels = labels_of(offline_run[0])
    for frame in read_frames(sim_bag, CONFIG, ground_truth=False):
        result = pipeline.segment_arrays({scan.sensor: scan.points for scan in frame.clouds})
        _, points, _ = labels[frame.stamp_ns]
        np.testing.assert_array_equal(points['label'], result.labels)
        np.testing.assert_array_equal(points['sensor'], result.points.sensor)
        np.testing.assert_allclose(points['confidence'], result.confidence, rtol=1e-6)


def test_missing_and_broken_sensors_give_partial_cycles_at_the_timeout(
        sim_bag: Path, weights_path: Path, tmp_path: Path) -> None:
    def change(message: Any) -> Any | None:
        if message.topic == '/lidar/s3/points':
            return None
        if message.topic == '/lidar/s2/points' and stamp_to_ns(message.msg.header.stamp) % 2:
            return message.msg
        if message.topic == '/lidar/s2/points':
            message.msg.header.frame_id = 'wrong'
        return message.msg

    bag = derived_bag(sim_bag, tmp_path / 'faulty', change)
    cycles: list[Any] = []
    report = segment_bag(bag, tmp_path / 'out', make_pipeline(weights_path),
                         on_cycle=cycles.append)
    assert report.cycles == BAG_FRAMES and report.partial == BAG_FRAMES
    assert report.missing == {'S3': BAG_FRAMES, 'S2': BAG_FRAMES}
    assert report.problems == {'wrong_frame': BAG_FRAMES}
    timeout_ns = int(CONFIG.sync.timeout * NS_PER_S)
    for cycle in cycles:
        assert cycle.result.missing_sensors == ('S2', 'S3')
        assert cycle.log_time_ns == cycle.group.first_arrival_ns + timeout_ns
    log_times = [log for log, _, _ in labels_of(tmp_path / 'out').values()]
    assert log_times == sorted(log_times)


def test_nan_points_are_filtered_as_in_the_node(sim_bag: Path, weights_path: Path,
                                                tmp_path: Path) -> None:
    def change(message: Any) -> Any:
        if message.topic == '/lidar/s1/points':
            data = message.msg.data.copy()
            data[:4] = np.frombuffer(np.float32(np.nan).tobytes(), np.uint8)  # point 0: x NaN
            message.msg.data = data
        return message.msg

    bag = derived_bag(sim_bag, tmp_path / 'nan', change)
    report = segment_bag(bag, tmp_path / 'out', make_pipeline(weights_path))
    assert report.complete == BAG_FRAMES
    assert report.problems == {'nonfinite_points': BAG_FRAMES}


def test_command_line(sim_bag: Path, weights_path: Path, offline_run: Any, tmp_path: Path,
                      capsys: pytest.CaptureFixture[str]) -> None:
    from volmap_ros import cli

    out = tmp_path / 'cli_out'
    command = ['segment-bag', str(sim_bag), str(out), '--weights', str(weights_path),
               '--threads', '1', '-p', 'model.backend:=eager', '--quiet']
    assert cli.main(command) == 0
    assert f'wrote {out}: {BAG_FRAMES} cycles ({BAG_FRAMES} complete' in capsys.readouterr().out
    expected = labels_of(offline_run[0])
    for stamp, (log_time, points, _) in labels_of(out).items():
        np.testing.assert_array_equal(points, expected[stamp][1])
        assert log_time == expected[stamp][0]
    assert cli.main(command) == 2
    assert 'exists (use --overwrite' in capsys.readouterr().err
    assert cli.main([*command[:3], '--weights', str(tmp_path / 'none.pt'), '--overwrite']) == 2
    assert 'weights file not found' in capsys.readouterr().err
    assert cli.main([*command, '--overwrite', '-p', 'sync.timout:=1']) == 2
    assert 'sync.timout: not a parameter' in capsys.readouterr().err


def test_a_bag_without_rig_topics_is_refused(sim_bag: Path, weights_path: Path,
                                             tmp_path: Path) -> None:
    from volmap_ros.config import ConfigError

    bag = derived_bag(sim_bag, tmp_path / 'tf_only',
                      lambda m: m.msg if m.topic.startswith('/tf') else None)
    with pytest.raises(ConfigError, match='none of the rig topics'):
        segment_bag(bag, tmp_path / 'out', make_pipeline(weights_path))
