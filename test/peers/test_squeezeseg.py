"""The SqueezeSeg peer: the range image of a real KITTI scan, each point's class back from its
own pixel for any point count, the nearest point per pixel, the network's shapes with and
without its CRF, and the config's round trip."""

import dataclasses
import json

import numpy as np
import pytest
import torch

from helpers import REAL_DATA
from volmap_ros.config import load_preset
from volmap_ros.data.sources import default_real_data, open_source
from volmap_ros.fusion import Points
from volmap_ros.peers.squeezeseg import (RangeImage, SqueezeSeg, SqueezeSegConfig,
                                         SqueezeSegConfigError)

TINY = {'squeeze_width': 2}
"""Every layer at 1/8 of the published widths: the tests check shapes and wiring, not skill."""


def kitti_object_dir():
    for root in (default_real_data(), REAL_DATA):
        path = root / 'kitti_object' / 'training'
        if (path / 'velodyne' / '000000.bin').is_file():
            return path
    pytest.skip(f'real KITTI data not found (expected kitti_object/training in '
                f'{default_real_data()} or {REAL_DATA}, i.e. ../shared/data/real beside the '
                'repository, or $VOLMAP_REAL_DATA)')


@pytest.fixture
def one_thread():
    """One torch thread: two threads on the loaded 2-core machine are several times slower."""
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)


@pytest.fixture(scope='module')
def kitti():
    """The kitti preset, its SqueezeSeg (tiny widths) and real KITTI object frame 000001."""
    config = load_preset('kitti')
    frame = next(iter(open_source(f'kitti:{kitti_object_dir()}:1', config)))
    net = SqueezeSeg(SqueezeSegConfig.for_rig(config, **TINY)).eval()
    return config, net, frame


def expected_pixels(points: Points) -> tuple[np.ndarray, np.ndarray]:
    """The paper's KITTI image written out independently: the front 90 degrees about the
    LiDAR (1.73 m above base_link) in 512 columns, left edge first, row = 63 - laser; -> pixel
    (N,) (-1 outside) and a mask of points too close to a column edge to call in float64."""
    x = points.xyz[:, 0].astype(np.float64)
    y = points.xyz[:, 1].astype(np.float64)
    azimuth = np.degrees(np.arctan2(y, x))
    position = (45.0 - azimuth) * 512 / 90.0
    col = np.floor(position).astype(np.int64)
    inside = (col >= 0) & (col < 512)
    pixel = np.where(inside, (63 - points.ring.astype(np.int64)) * 512 + col, -1)
    edge = np.abs(position - np.round(position)) < 1e-6
    return pixel, edge


def test_kitti_image_shape_and_nearest_point_per_pixel(kitti):
    _config, net, frame = kitti
    image = net.project(frame.points)
    assert isinstance(image, RangeImage)
    assert image.inputs.shape == (5, 64, 512) and image.inputs.dtype == np.float32
    assert image.point_index.shape == (len(frame.points),)
    assert image.point_index.dtype == np.int64
    pixel, edge = expected_pixels(frame.points)
    sure = ~edge
    np.testing.assert_array_equal(image.point_index[sure], pixel[sure])
    covered = image.point_index >= 0
    assert 25_000 < covered.sum() < len(frame.points)   # the front quarter of a 115k scan

    # Each occupied pixel shows its nearest point; the others are all zero.
    flat = image.inputs.reshape(5, -1)
    xyz = frame.points.xyz.astype(np.float64) - np.array([0.0, 0.0, 1.73])
    distance = np.linalg.norm(xyz, axis=1)
    nearest = np.full(64 * 512, np.inf)
    np.minimum.at(nearest, image.point_index[covered], distance[covered])
    occupied = np.isfinite(nearest)
    np.testing.assert_allclose(flat[4, occupied], nearest[occupied], rtol=1e-6)
    assert not flat[:, ~occupied].any()
    kept = image.kept[occupied]
    assert np.all(image.point_index[kept] == np.flatnonzero(occupied))
    np.testing.assert_array_equal(flat[0:3, occupied], frame.points.xyz[kept].T)
    np.testing.assert_array_equal(flat[3, occupied], frame.points.intensity[kept])

    # Targets: the kept point's label, 255 for an empty pixel.
    target = net.position_targets(image, frame.labels)
    assert target.shape == (64 * 512,) and target.dtype == np.int64
    np.testing.assert_array_equal(target[occupied], frame.labels[kept])
    assert np.all(target[~occupied] == 255)
    assert (target[occupied] != 255).sum() > 1000


@pytest.mark.parametrize('count', ['all', 0, 1, 'subsample'])
def test_every_point_gets_its_own_pixels_class(kitti, count):
    _config, net, frame = kitti
    rng = np.random.default_rng(13)
    n = len(frame.points)
    if count == 'all':
        index = np.arange(n)
    elif count == 'subsample':
        index = rng.permutation(n)[:5000]   # shuffled: no reliance on the scan order
    else:
        covered = np.flatnonzero(expected_pixels(frame.points)[0] >= 0)
        index = covered[:count]
    points = frame.points.select(index)
    image = net.project(points)
    assert image.point_index.shape == (len(index),)
    logits = rng.normal(size=(6, 64 * 512)).astype(np.float32)
    pixel_class = logits.argmax(axis=0)
    labels, confidence = net.backproject(image, logits)
    assert labels.shape == confidence.shape == (len(index),)
    assert labels.dtype == np.uint8 and confidence.dtype == np.float32
    pixel, edge = expected_pixels(points)
    sure = ~edge
    inside = sure & (pixel >= 0)
    np.testing.assert_array_equal(labels[inside], pixel_class[pixel[inside]])
    assert np.all(labels[sure & (pixel < 0)] == 255)
    assert np.all(confidence[labels == 255] == 0)
    assert np.all((confidence[labels != 255] > 1 / 6) & (confidence[labels != 255] <= 1))
    if count == 1:
        assert labels[0] != 255


def test_forward_batch_of_two_with_and_without_crf(kitti, one_thread):
    config, net, frame = kitti
    inputs = torch.from_numpy(np.stack([net.project(frame.points).inputs,
                                        net.project(frame.points.select(slice(0, 20000))).inputs
                                        ]))
    torch.manual_seed(0)
    with_crf = SqueezeSeg(SqueezeSegConfig.for_rig(config, **TINY)).eval()
    without = SqueezeSeg(SqueezeSegConfig.for_rig(config, crf=False, **TINY)).eval()
    assert without.load_state_dict(with_crf.state_dict(), strict=False).unexpected_keys == [
        'crf.angular_compat', 'crf.bilateral_compat']
    with torch.no_grad():
        on = with_crf(inputs)
        off = without(inputs)
        assert on.shape == off.shape == (2, 6, 64 * 512)
        assert torch.isfinite(on).all()
        assert not torch.allclose(on, off)           # the CRF changes the logits ...
        strip = inputs[..., 256:288]                 # (on a 32-column strip from here on)
        with_crf.crf.angular_compat.zero_()
        with_crf.crf.bilateral_compat.zero_()
        torch.testing.assert_close(with_crf(strip), without(strip))  # ... by its messages only
    # Trainable end to end, the CRF's compatibilities included.
    with_crf.train()
    with_crf.crf.bilateral_compat.data.fill_(0.1)
    with_crf(strip).logsumexp(1).mean().backward()
    assert with_crf.crf.bilateral_compat.grad.abs().sum() > 0
    assert with_crf.conv1.weight.grad.abs().sum() > 0


def test_the_same_weights_without_the_crf(tmp_path, one_thread):
    from volmap_ros.config import config_to_dict
    from volmap_ros.model import load_checkpoint, save_checkpoint, WeightsError
    from volmap_ros.peers import network_with_options

    config = load_preset('cocoon')
    torch.manual_seed(0)
    net = SqueezeSeg(SqueezeSegConfig.for_rig(config, **TINY)).eval()
    save_checkpoint(tmp_path / 'sq.pt', net, class_names=config.class_names,
                    rig=config_to_dict(config))
    checkpoint = load_checkpoint(tmp_path / 'sq.pt')
    without = network_with_options(checkpoint, {'crf': False}, 'sq.pt')
    assert without.crf is None and not without.training
    assert set(net.state_dict()) - set(without.state_dict()) == {
        'crf.angular_compat', 'crf.bilateral_compat'}
    inputs = torch.randn(1, 5, 20, 32)
    with torch.no_grad():
        off = without(inputs)
        net.crf = None  # the stored network with its CRF taken out
        torch.testing.assert_close(off, net(inputs), rtol=0, atol=0)
    with pytest.raises(WeightsError, match="unknown config field.*'crf_off'"):
        network_with_options(checkpoint, {'crf_off': True}, 'sq.pt')


def test_published_widths():
    net = SqueezeSeg(SqueezeSegConfig())
    assert net.conv1.out_channels == net.conv1_skip.out_channels == 64
    assert net.conv1.stride == (1, 2) and net.pool.stride == (1, 2)
    fires = [getattr(net, f'fire{i}') for i in range(2, 10)]
    assert [f.squeeze.out_channels for f in fires] == [16, 16, 32, 32, 48, 48, 64, 64]
    assert [f.expand3x3.out_channels for f in fires] == [64, 64, 128, 128, 192, 192, 256, 256]
    deconvs = [getattr(net, f'fire_deconv{i}') for i in range(10, 14)]
    assert [d.squeeze.out_channels for d in deconvs] == [64, 32, 16, 16]
    assert [d.expand1x1.out_channels for d in deconvs] == [128, 64, 32, 32]
    assert net.crf.iterations == 3 and net.drop.p == 0.5


def test_config_round_trip_and_presets():
    for preset, shape in (('kitti', (64, 512)), ('cocoon', (20, 576))):
        config = SqueezeSegConfig.for_rig(load_preset(preset))
        assert (config.rows, config.cols) == shape
        assert SqueezeSegConfig(**dataclasses.asdict(config)) == config
        assert SqueezeSegConfig(**json.loads(json.dumps(dataclasses.asdict(config)))) == config
    cocoon = SqueezeSegConfig.for_rig(load_preset('cocoon'))
    assert cocoon.band_rows == (4,) * 5 and cocoon.band_fov_deg == (145.0,) * 5
    with pytest.raises(SqueezeSegConfigError, match='squeezeseg.cols'):
        SqueezeSegConfig(cols=500)
    with pytest.raises(SqueezeSegConfigError, match='squeezeseg.crf_theta_a'):
        SqueezeSegConfig(num_classes=4)
    with pytest.raises(SqueezeSegConfigError, match='squeezeseg.widths'):
        SqueezeSegConfig.for_rig(load_preset('kitti'), widths=3)


def test_cocoon_bands_follow_each_sensor():
    config = load_preset('cocoon')
    net = SqueezeSeg(SqueezeSegConfig.for_rig(config, **TINY))
    # One point 10 m out along each sensor's axis (0.1 degrees to its right), on its top laser:
    # the column right of the middle of the sensor's band, its first row.
    xyz, sensors = [], []
    for index, sensor in enumerate(config.sensors):
        yaw = np.radians(sensor.rotation_rpy_deg[2] - 0.1)
        xyz.append(np.asarray(sensor.translation) + 10 * np.array([np.cos(yaw), np.sin(yaw), 0]))
        sensors.append(index)
    n = len(xyz)
    points = Points(np.asarray(xyz, np.float32), np.zeros(n, np.float32),
                    np.full(n, 3, np.uint16), np.asarray(sensors, np.uint8),
                    np.full(n, 4, np.uint16))
    image = net.project(points)
    assert image.inputs.shape == (5, 20, 576)
    np.testing.assert_array_equal(image.point_index, np.arange(5) * 4 * 576 + 288)
    np.testing.assert_allclose(image.inputs[4].reshape(-1)[image.point_index], 10, rtol=1e-5)
    empty = net.project(Points.empty())
    assert empty.point_index.shape == (0,) and not empty.inputs.any()
    labels, confidence = net.backproject(empty, np.zeros((6, 20 * 576), np.float32))
    assert labels.shape == confidence.shape == (0,)


@pytest.mark.parametrize('preset', ['cocoon', 'kitti'])
def test_shipped_squeezeseg_weights_describe_themselves(preset):
    from volmap_ros.model import shipped_weights_path
    from volmap_ros.peers import load_network

    path = shipped_weights_path(preset, 'squeezeseg')
    if not path.is_file():
        pytest.skip(f'no shipped SqueezeSeg weights at {path}')
    assert path.stat().st_size < 5e6
    model, checkpoint = load_network(path)
    config = load_preset(preset)
    assert isinstance(model, SqueezeSeg) and checkpoint['model_config']['kind'] == 'squeezeseg'
    assert model.config == SqueezeSegConfig.for_rig(config)   # the preset's image and widths
    assert checkpoint['class_names'] == list(config.class_names)
    assert 'optimizer' not in checkpoint['extra']
    sources = checkpoint['extra']['training']['sources']
    assert sources['preset'] == preset
    for spec in sources['train'] + sources['val']:
        # Never the held-out seeds, never the evaluation-only real frames (KITTI object
        # 000000-000002, SemanticKITTI, SqueezeSeg's); kitti_object_more is the cross-drive
        # split's training and validation.
        assert not spec.startswith(('semantickitti', 'squeezeseg:')), spec
        assert not spec.startswith('kitti:') or '/kitti_object_more/' in spec, spec
        if spec.startswith('sim:'):
            assert max(int(s) for s in spec.split(':')[1].replace('-', ',').split(',')) < 9000
