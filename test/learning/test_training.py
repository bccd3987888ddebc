"""Smoke-sized training: the loss falls, checkpoints round-trip, resume continues; data sources."""

import numpy as np
import pytest
import torch

from helpers import small_train_options as small_options
from volmap_ros import cli
from volmap_ros.config import config_to_dict, load_preset
from volmap_ros.data.augment import Augmentation, NO_AUGMENTATION
from volmap_ros.data.cache import load_frames, save_frames
from volmap_ros.data.dataset import class_cell_counts, encode_frame, VolumeDataset
from volmap_ros.data.frames import DataSourceError, parse_ids, select_sensors
from volmap_ros.data.labelled import LabelledCloudBag
from volmap_ros.data.sim import simulation_rig
from volmap_ros.data.sources import open_source, SourceOptions
from volmap_ros.data.toy import toy_frames
from volmap_ros.learning.distributed import DistContext
from volmap_ros.learning.training import (checkpoint_extra, EpochProgress, resume_state,
                                          RunState, set_up, train, TrainingError)
from volmap_ros.model import load_checkpoint, load_model, save_checkpoint
from volmap_ros.volume import UNLABELLED, VolumeEncoder


@pytest.fixture(scope='module')
def cocoon():
    return load_preset('cocoon')


@pytest.fixture(scope='module')
def frames(cocoon):
    return toy_frames(cocoon, 24, seed=0, ground_points=1500)


def test_loss_falls_and_checkpoint_round_trips(tmp_path, cocoon, frames):
    result = train(cocoon, frames, frames[:4], small_options(tmp_path))
    losses = [h['loss'] for h in result.history]
    assert len(losses) == 4
    assert losses[-1] < 0.7 * losses[0], losses
    for path in (result.last_path, result.best_path, result.export_path):
        assert path.is_file()
    model, checkpoint = load_model(result.export_path)
    assert checkpoint['class_names'] == list(cocoon.class_names)
    assert checkpoint['rig'] == config_to_dict(cocoon)
    assert list(checkpoint['model_config']['widths']) == [8, 12, 16, 24]
    training = checkpoint['extra']['training']
    assert training['options']['optimizer'] == 'adam'
    assert len(training['class_weights']) == len(cocoon.class_names)
    # The exported weights give the same logits as the model train() returned.
    volume = torch.from_numpy(encode_frame(VolumeEncoder(cocoon.grid), frames[0], 6).volume)
    with torch.no_grad():
        np.testing.assert_allclose(model(volume[None]).numpy(),
                                   result.model(volume[None]).numpy(), atol=1e-5)
    # The shipped-style file holds no optimizer state and is small.
    assert 'optimizer' not in checkpoint['extra']
    assert result.export_path.stat().st_size < result.last_path.stat().st_size


def test_resume_continues_where_it_stopped(tmp_path, cocoon, frames):
    first = train(cocoon, frames, [], small_options(tmp_path, epochs=3, stop_after=2))
    assert [h['epoch'] for h in first.history] == [0, 1]
    resumed = train(cocoon, frames, [], small_options(tmp_path, epochs=3,
                                                      resume=str(first.last_path)))
    assert [h['epoch'] for h in resumed.history] == [0, 1, 2]
    state = load_checkpoint(resumed.last_path)['extra']
    assert state['epoch'] == 2 and 'optimizer' in state
    # A straight three-epoch run with the same seed ends at the same weights.
    straight = train(cocoon, frames, [], small_options(tmp_path / 'b', epochs=3))
    a = load_checkpoint(resumed.last_path)['state_dict']
    b = load_checkpoint(straight.last_path)['state_dict']
    for name in a:
        torch.testing.assert_close(a[name], b[name], atol=1e-4, rtol=1e-3)
    with pytest.raises(TrainingError, match='widths'):
        train(cocoon, frames, [], small_options(tmp_path, epochs=4, widths=(8, 8, 8, 8),
                                                resume=str(first.last_path)))


def test_sgd_as_in_the_paper_runs(tmp_path, cocoon, frames):
    result = train(cocoon, frames[:8], [], small_options(tmp_path, epochs=1, optimizer='sgd',
                                                         lr=1e-4))
    assert np.isfinite(result.history[0]['loss'])


def test_augmentation_keeps_ground_truth_aligned(cocoon, frames):
    frame = frames[0]
    rng = np.random.default_rng(0)
    augmented = Augmentation(rotate_deg=30, mirror_p=1.0, drop_sensor_p=1.0)(frame, rng)
    assert len(augmented.labels) == len(augmented.points) < len(frame.points)
    # Map each augmented point back: undo mirror and rotation, find it in the original.
    kept = np.isin(frame.points.sensor, np.unique(augmented.points.sensor))
    original = frame.points.xyz[kept]
    xy = augmented.points.xyz[:, :2].astype(np.float64) * [1.0, -1.0]
    radius_a = np.hypot(*xy.T)
    radius_o = np.hypot(*original[:, :2].astype(np.float64).T)
    np.testing.assert_allclose(radius_a, radius_o, atol=1e-3)
    np.testing.assert_array_equal(augmented.labels, frame.labels[kept])
    angle = np.arctan2(xy[:, 1], xy[:, 0]) - np.arctan2(original[:, 1], original[:, 0])
    angle = (angle + np.pi) % (2 * np.pi) - np.pi
    assert np.ptp(angle[radius_o > 1]) < 1e-3 and abs(angle[0]) <= np.radians(30)
    # Without augmentation the frame is unchanged.
    same = NO_AUGMENTATION(frame, rng)
    np.testing.assert_array_equal(same.points.xyz, frame.points.xyz)


def test_intensity_augmentation_and_simulated_rig(cocoon, frames):
    frame = frames[0]
    rng = np.random.default_rng(1)
    augmented = Augmentation(0, 0, 0, 0, 0, intensity_log_scale=1.0)(frame, rng)
    ratio = augmented.points.intensity / frame.points.intensity
    assert np.ptp(ratio) < 1e-5 and np.exp(-1) <= ratio[0] <= np.e  # one frame-wide factor
    np.testing.assert_array_equal(augmented.points.xyz, frame.points.xyz)
    # The KITTI rig is simulated over its front view only; the cocoon as it is.
    kitti = load_preset('kitti')
    assert simulation_rig(kitti).sensors[0].horizontal_fov_deg == 98.0
    assert simulation_rig(cocoon) is cocoon


def test_dataset_targets_and_class_counts(cocoon, frames):
    dataset = VolumeDataset(frames[:3], cocoon, Augmentation(), seed=1)
    volume, target = dataset[0]
    assert volume.shape == (4, 150, 100) and target.shape == (150, 100)
    assert target.dtype == torch.int64
    occupied = volume.amax(dim=0) > 0
    assert ((target != UNLABELLED) == occupied).all()  # every point of a toy frame is labelled
    again_volume, _ = dataset[0]
    torch.testing.assert_close(volume, again_volume)  # same epoch and index: same augmentation
    dataset.set_epoch(1)
    assert not torch.equal(dataset[0][0], volume)
    counts = class_cell_counts(frames[:3], cocoon)
    assert counts[0] > 10 * counts[1] > 0


def test_sources_and_cache_round_trip(tmp_path, cocoon, frames):
    assert parse_ids('1000-1002,7') == [1000, 1001, 1002, 7]
    with pytest.raises(DataSourceError, match='x1'):
        parse_ids('x1')
    with pytest.raises(DataSourceError, match='unknown kind'):
        open_source('nope:1', cocoon)
    with pytest.raises(DataSourceError, match='one-LiDAR rig'):
        open_source('kitti:/nowhere', cocoon)
    with pytest.raises(DataSourceError, match='does not exist'):
        open_source(f'bag:{tmp_path / "missing"}', cocoon)
    path = tmp_path / 'frames.npz'
    save_frames(path, frames[:3])
    loaded = load_frames(path)
    assert [f.name for f in loaded] == [f.name for f in frames[:3]]
    np.testing.assert_array_equal(loaded[2].points.xyz, frames[2].points.xyz)
    np.testing.assert_array_equal(loaded[2].labels, frames[2].labels)
    assert len(list(open_source(f'cache:{path}', cocoon))) == 3
    # Sensor selection keeps those sensors' points, re-indexed.
    sub = select_sensors(frames[0], cocoon, ['S1', 'S5'])
    assert set(np.unique(sub.points.sensor)) == {0, 1}
    assert len(sub) == np.isin(frames[0].points.sensor, [0, 4]).sum()


def test_labelled_pointcloud_bag_source(tmp_path, cocoon, frames):
    """A bag carrying a /volmap/labels-style cloud (x, y, z, intensity, label, ring, sensor)."""
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import get_typestore, Stores

    from volmap_ros.pointcloud import rosbags_cloud

    store = get_typestore(Stores.ROS2_JAZZY)
    header_cls = store.types['std_msgs/msg/Header']
    time_cls = store.types['builtin_interfaces/msg/Time']
    cloud_type = 'sensor_msgs/msg/PointCloud2'
    bag = tmp_path / 'labelled'
    dtype = np.dtype([('x', '<f4'), ('y', '<f4'), ('z', '<f4'), ('intensity', '<f4'),
                      ('label', 'u1'), ('ring', '<u2'), ('sensor', 'u1')])
    with Writer(bag, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        connection = writer.add_connection('/volmap/labels', cloud_type, typestore=store)
        for number, frame in enumerate(frames[:2]):
            cloud = np.zeros(len(frame), dtype)
            for axis, column in zip('xyz', frame.points.xyz.T):
                cloud[axis] = column
            cloud['intensity'] = frame.points.intensity
            cloud['label'] = frame.labels
            cloud['ring'] = frame.points.ring
            cloud['sensor'] = frame.points.sensor
            header = header_cls(stamp=time_cls(sec=number, nanosec=0), frame_id='base_link')
            msg = rosbags_cloud(cloud, header, store)
            writer.write(connection, number * 10**8,
                         store.serialize_cdr(msg, cloud_type))
    read = list(open_source(f'labelled:{bag}', cocoon))
    assert len(read) == 2
    np.testing.assert_array_equal(read[1].labels, frames[1].labels)
    np.testing.assert_allclose(read[1].points.xyz, frames[1].points.xyz)
    np.testing.assert_array_equal(read[1].points.ring, frames[1].points.ring)
    with pytest.raises(DataSourceError, match='no topic /other'):
        list(LabelledCloudBag(cocoon, [bag], topic='/other'))
    with pytest.raises(DataSourceError, match="no 'cls' field"):
        list(LabelledCloudBag(cocoon, [bag], label_field='cls'))


def test_train_command_line(tmp_path, capsys):
    out = tmp_path / 'cli'
    code = cli.main(['train', '--data', 'toy:1:12', '--val', 'toy:2:2', '--epochs', '2',
                     '--batch-size', '4', '--optimizer', 'adam', '--lr', '2e-3', '--widths',
                     '8,8,16,16', '--output', str(out), '--quiet', '--threads', '1'])
    assert code == 0
    assert (out / 'model.pt').is_file() and (out / 'train_frames.npz').is_file()
    assert 'weights' in capsys.readouterr().out
    # Resume from the command line picks up after epoch 1.
    code = cli.main(['train', '--data', 'toy:1:12', '--epochs', '3', '--batch-size', '4',
                     '--optimizer', 'adam', '--widths', '8,8,16,16', '--output', str(out),
                     '--resume', str(out / 'last.pt'), '--quiet', '--threads', '1'])
    assert code == 0
    assert load_checkpoint(out / 'last.pt')['extra']['epoch'] == 2


def test_simulated_source_feeds_training(tmp_path, cocoon):
    frames = list(open_source('sim:1000-1001:2', cocoon, SourceOptions(workers=1)))
    assert len(frames) == 4
    for frame in frames:
        assert len(frame) > 1000 and frame.labels.shape == (len(frame),)
        assert np.all(np.diff(frame.points.sensor.astype(int)) >= 0)
    result = train(cocoon, frames, [], small_options(tmp_path, epochs=1, batch_size=2))
    assert np.isfinite(result.history[0]['loss'])


def test_simulated_bag_source_matches_the_simulator(tmp_path, cocoon):
    from volmap_ros.data.frames import frame_from_scans
    from volmap_ros.sim import Simulator
    from volmap_ros.sim.bag import write_sim_bag

    sim_frames = list(Simulator(cocoon, None, seed=1003).frames(2))
    write_sim_bag(tmp_path / 'drive', cocoon, sim_frames)
    direct = [frame_from_scans(cocoon, f) for f in sim_frames]
    read = list(open_source(f'bag:{tmp_path / "drive"}', cocoon))
    assert len(read) == 2
    for a, b in zip(direct, read):
        np.testing.assert_array_equal(a.labels, b.labels)
        np.testing.assert_allclose(a.points.xyz, b.points.xyz, atol=1e-5)
    # A folder of bags expands to its bags.
    assert len(list(open_source(f'bag:{tmp_path}', cocoon))) == 2


@pytest.mark.parametrize('mid_epoch', [True, False])
def test_resume_restores_the_run_state(tmp_path, cocoon, frames, mid_epoch):
    """A last.pt written from a run's state gives the same state, weights, optimiser and RNG
    back; mid-epoch the epoch goes on at its step, else the next epoch begins."""
    options = small_options(tmp_path, epochs=3)
    run = set_up(cocoon, frames, options, {}, DistContext())
    with torch.no_grad():
        for parameter in run.network.parameters():
            parameter.add_(torch.randn_like(parameter))
    run.network(torch.zeros(1, cocoon.grid.channels, 150, 100)).sum().backward()
    run.optimizer.step()  # an optimiser state to save
    step = 1 if mid_epoch else run.steps
    running = EpochProgress(len(cocoon.class_names), [0.5], 8, 2.0) if mid_epoch else None
    saved = RunState(run.counts * 2, run.weights / 2, history=[{'epoch': 0, 'loss': 1.0}],
                     epoch=1, step=step, best_metric=[0.25, -1.0], elapsed_before=12.0)
    path = tmp_path / 'state.pt'
    save_checkpoint(path, run.network, class_names=cocoon.class_names,
                    rig=config_to_dict(cocoon), extra=checkpoint_extra(run, saved, running))
    draw = torch.rand(3)

    again = set_up(cocoon, frames, small_options(tmp_path, epochs=3, resume=str(path)), {},
                   DistContext())
    state = resume_state(again, load_checkpoint(path))
    assert (state.epoch, state.step) == ((1, 1) if mid_epoch else (2, 0))
    assert state.history == saved.history and state.best_metric == saved.best_metric
    assert state.elapsed_before >= 12.0
    np.testing.assert_array_equal(state.counts, saved.counts)
    np.testing.assert_allclose(state.weights, saved.weights, rtol=1e-6)
    if mid_epoch:
        assert state.epoch_progress.to_dict() == running.to_dict()
    else:
        assert state.epoch_progress is None
    for name, tensor in run.network.state_dict().items():
        assert torch.equal(again.network.state_dict()[name], tensor), name
    optimizer, restored = run.optimizer.state_dict(), again.optimizer.state_dict()
    assert restored['param_groups'] == optimizer['param_groups']
    for index, moments in optimizer['state'].items():
        for name, tensor in moments.items():
            assert torch.equal(restored['state'][index][name], tensor), name
    assert torch.equal(torch.rand(3), draw)  # the RNG where it was saved
    # Another batch means other steps per epoch: the sampler position would not fit.
    other = set_up(cocoon, frames, small_options(tmp_path, batch_size=4, resume=str(path)), {},
                   DistContext())
    with pytest.raises(TrainingError, match='steps per epoch'):
        resume_state(other, load_checkpoint(path))


def test_every_augmentation_field_has_its_flag():
    import argparse
    import dataclasses

    from volmap_ros.cli.train import add_arguments, AUGMENTATION_FLAGS, options_from_args

    fields = [f.name for f in dataclasses.fields(Augmentation)]
    assert list(AUGMENTATION_FLAGS) == fields
    parser = argparse.ArgumentParser()
    add_arguments(parser)
    values = {name: 0.01 * (number + 1) for number, name in enumerate(fields)}
    argv = ['--data', 'toy:1', '--threads', '0']
    for name, (flag, _) in AUGMENTATION_FLAGS.items():
        argv += [flag, str(values[name])]
    augmentation = options_from_args(parser.parse_args(argv)).augmentation
    assert dataclasses.asdict(augmentation) == values
