"""Simulated bags: written with rosbags, read back with rosbags and with mcap + mcap-ros2."""

from __future__ import annotations

from pathlib import Path

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
import numpy as np
import pytest
import yaml

from volmap_ros import cli
from volmap_ros.bagio import bag_topics, iter_messages, open_writer, POINTCLOUD2
from volmap_ros.config import load_preset
from volmap_ros.mcap_check import BagFormatError
from volmap_ros.sim import SceneConfig, Simulator
from volmap_ros.sim.bag import (BOXES_TOPIC, cloud_message, ground_truth_message,
                                ground_truth_topic, read_frames, TF_STATIC_TOPIC, TF_TOPIC,
                                write_sim_bag)

FRAMES = 8
SEED = 4
DATATYPES = {1: 'i1', 2: 'u1', 3: 'i2', 4: 'u2', 5: 'i4', 6: 'u4', 7: 'f4', 8: 'f8'}


@pytest.fixture(scope='module')
def config():
    return load_preset('cocoon')


@pytest.fixture(scope='module')
def recorded(config, tmp_path_factory):
    frames = list(Simulator(config, SceneConfig(density=0.6), seed=SEED).frames(FRAMES))
    path = tmp_path_factory.mktemp('bags') / 'drive'
    assert write_sim_bag(path, config, frames) == (FRAMES, sum(f.num_points for f in frames))
    return path, frames


def decode_cloud(msg) -> np.ndarray:
    """An independent PointCloud2 decoder (no volmap_ros code) for mcap-ros2 messages."""
    dtype = np.dtype({'names': [f.name for f in msg.fields],
                      'formats': ['<' + DATATYPES[f.datatype] for f in msg.fields],
                      'offsets': [f.offset for f in msg.fields], 'itemsize': msg.point_step})
    assert not msg.is_bigendian and msg.height == 1
    assert msg.row_step == msg.width * msg.point_step
    return np.frombuffer(bytes(msg.data), dtype=dtype, count=msg.width)


def test_topics_and_counts(recorded, config):
    path, _ = recorded
    topics = bag_topics(path)
    for sensor in config.sensors:
        assert topics[sensor.topic] == (POINTCLOUD2, FRAMES)
        assert topics[ground_truth_topic(sensor.name)] == (POINTCLOUD2, FRAMES)
    assert topics[BOXES_TOPIC] == ('visualization_msgs/msg/MarkerArray', FRAMES)
    assert topics[TF_STATIC_TOPIC] == ('tf2_msgs/msg/TFMessage', 1)
    assert topics[TF_TOPIC] == ('tf2_msgs/msg/TFMessage', FRAMES)
    assert len(topics) == 2 * len(config.sensors) + 3


def test_metadata_is_rosbag2_mcap_and_latches_tf_static(recorded):
    path, _ = recorded
    info = yaml.safe_load((path / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert info['storage_identifier'] == 'mcap' and info['version'] == 9
    assert info['relative_file_paths'] == ['drive.mcap']
    qos = {t['topic_metadata']['name']: t['topic_metadata']['offered_qos_profiles']
           for t in info['topics_with_message_count']}
    assert qos[TF_STATIC_TOPIC][0]['durability'] == 'transient_local'
    assert qos[TF_STATIC_TOPIC][0]['reliability'] == 'reliable'
    assert qos[TF_STATIC_TOPIC][0]['depth'] == 1
    assert qos['/lidar/s1/points'][0]['durability'] == 'volatile'


def test_rosbags_frames_match_the_simulation(recorded, config):
    path, frames = recorded
    read = list(read_frames(path, config))
    assert len(read) == FRAMES
    for sim_frame, bag_frame in zip(frames, read):
        assert bag_frame.stamp_ns == sim_frame.stamp_ns
        for sim_cloud, bag_cloud in zip(sim_frame.clouds, bag_frame.clouds):
            assert bag_cloud.stamp_ns == sim_cloud.stamp_ns
            assert bag_cloud.frame_id == sim_cloud.frame_id
            for name in sim_cloud.points.dtype.names:
                np.testing.assert_array_equal(bag_cloud.points[name], sim_cloud.points[name])
            np.testing.assert_array_equal(bag_cloud.labels, sim_cloud.labels)
            np.testing.assert_array_equal(bag_cloud.instances, sim_cloud.instances)
        boxes, expected = bag_frame.boxes, sim_frame.boxes
        assert boxes.shape == expected.shape
        np.testing.assert_array_equal(boxes['class_id'], expected['class_id'])
        np.testing.assert_array_equal(boxes['instance'], expected['instance'])
        np.testing.assert_allclose(boxes['center'], expected['center'], atol=1e-5)
        np.testing.assert_allclose(boxes['size'], expected['size'], atol=1e-5)
        np.testing.assert_allclose(np.cos(boxes['yaw'] - expected['yaw']), 1.0, atol=1e-6)


def test_mcap_reader_sees_the_same_bag(recorded, config):
    path, frames = recorded
    clouds: dict[tuple[str, int], np.ndarray] = {}
    truths: dict[tuple[str, int], np.ndarray] = {}
    log_times: dict[str, list[int]] = {}
    with open(path / 'drive.mcap', 'rb') as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        counts = {summary.channels[cid].topic: n
                  for cid, n in summary.statistics.channel_message_counts.items()}
        assert sum(counts.values()) == FRAMES * (2 * len(config.sensors) + 2) + 1
        for schema, channel, message, msg in reader.iter_decoded_messages():
            log_times.setdefault(channel.topic, []).append(message.log_time)
            if schema.name == 'sensor_msgs/msg/PointCloud2':
                stamp = msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec
                assert stamp == message.log_time
                target = truths if channel.topic.startswith('/volmap/') else clouds
                target[(channel.topic, stamp)] = (msg.header.frame_id, decode_cloud(msg))
            elif channel.topic == TF_STATIC_TOPIC:
                assert 'transient_local' in channel.metadata['offered_qos_profiles']
                children = [t.child_frame_id for t in msg.transforms]
                assert children == [s.frame_id for s in config.sensors]
                s1 = msg.transforms[0].transform
                assert (s1.translation.x, s1.translation.y) == config.sensors[0].translation[:2]
                assert s1.rotation.z == pytest.approx(np.sin(np.deg2rad(45) / 2))
    for sensor in config.sensors:
        assert log_times[sensor.topic] == sorted(log_times[sensor.topic])
        assert len(log_times[sensor.topic]) == FRAMES
    for frame in frames:
        for sensor, cloud in zip(config.sensors, frame.clouds):
            frame_id, points = clouds[(sensor.topic, cloud.stamp_ns)]
            gt_frame_id, gt = truths[(ground_truth_topic(sensor.name), cloud.stamp_ns)]
            assert frame_id == gt_frame_id == sensor.frame_id
            assert points.dtype.names == ('x', 'y', 'z', 'intensity', 'ring', 'time')
            assert gt.dtype.names == ('label', 'instance')
            assert points.shape == gt.shape == (len(cloud),)
            for name in points.dtype.names:
                np.testing.assert_array_equal(points[name], cloud.points[name])
            np.testing.assert_array_equal(gt['label'], cloud.labels)
            np.testing.assert_array_equal(gt['instance'], cloud.instances)


def test_same_seed_same_bag(config, tmp_path):
    def record(folder: str) -> Path:
        sim = Simulator(config, SceneConfig(density=0.5), seed=12)
        write_sim_bag(tmp_path / folder / 'drive', config, sim.frames(3))
        return tmp_path / folder / 'drive'

    a, b = record('a'), record('b')
    assert (a / 'drive.mcap').read_bytes() == (b / 'drive.mcap').read_bytes()
    assert (a / 'metadata.yaml').read_text() == (b / 'metadata.yaml').read_text()


def test_compressed_bags_read_back(config, tmp_path):
    frames = list(Simulator(config, SceneConfig(density=0.5), seed=2).frames(2))
    write_sim_bag(tmp_path / 'z', config, frames, compress=True)
    read = list(read_frames(tmp_path / 'z', config))
    np.testing.assert_array_equal(read[1].clouds[3].labels, frames[1].clouds[3].labels)


def test_helpers_name_what_is_wrong(recorded, config, tmp_path):
    path, frames = recorded
    with pytest.raises(BagFormatError, match='/no/such/topic'):
        list(iter_messages(path, ['/no/such/topic']))
    with pytest.raises(FileExistsError):
        open_writer(path)
    messages = list(iter_messages(path, [TF_TOPIC]))
    assert [m.log_time_ns for m in messages] == [f.stamp_ns for f in frames]
    # Ground truth that does not line up with its cloud is refused.
    cloud = frames[0].clouds[0]
    sensor = config.sensors[0]
    with open_writer(tmp_path / 'bad') as bag:
        for topic in (sensor.topic, ground_truth_topic(sensor.name)):
            bag.add_topic(topic, POINTCLOUD2)
        bag.write(sensor.topic, cloud.stamp_ns,
                  cloud_message(cloud.points, cloud.stamp_ns, cloud.frame_id))
        bag.write(ground_truth_topic(sensor.name), cloud.stamp_ns, ground_truth_message(
            cloud.labels[:-1], cloud.instances[:-1], cloud.stamp_ns, cloud.frame_id))
    with pytest.raises(BagFormatError, match='labels for'):
        list(read_frames(tmp_path / 'bad', config))
    # Missing sensors are None in their frame.
    (frame,) = read_frames(tmp_path / 'bad', config, ground_truth=False)
    assert frame.clouds[0] is not None and frame.clouds[1:] == [None] * 4
    assert frame.clouds[0].labels is None and frame.boxes is None


def test_simulate_command(tmp_path, capsys):
    out = tmp_path / 'cli'
    assert cli.main(['simulate', '--frames', '3', '--seed', '1', '--out', str(out),
                     '--quiet', '--stats']) == 0
    printed = capsys.readouterr().out
    assert 'wrote' in printed and '3 frames' in printed and 'points/frame' in printed
    assert 'range histogram' in printed
    assert bag_topics(out)['/lidar/s5/points'][1] == 3
    assert cli.main(['simulate', '--frames', '1', '--out', str(out), '--quiet']) == 2
    assert 'exists' in capsys.readouterr().err
    assert cli.main(['simulate', '--frames', '1', '--out', str(out), '--overwrite', '--quiet',
                     '--density', '2']) == 2
    assert 'density' in capsys.readouterr().err
