"""The pipeline object: clouds in, fused points + labels + confidences + stage times out."""

import numpy as np
import pytest
import torch

from volmap_ros.config import apply_overrides, load_preset
from volmap_ros.model import save_checkpoint, VolMapNet, VolMapNetConfig, WeightsError
from volmap_ros.pipeline import OUTPUT_DTYPE, output_points, STAGES, VolMapPipeline
from volmap_ros.pointcloud import rosbags_cloud
from volmap_ros.volume import OUTSIDE_ROI, UNLABELLED

CONFIG = load_preset('cocoon')


def small_model(seed=0, **overrides):
    torch.manual_seed(seed)
    fields = {'in_channels': 4, 'num_classes': 6, 'widths': (4, 8, 8, 16)}
    fields.update(overrides)
    return VolMapNet(VolMapNetConfig(**fields)).eval()


def sensor_cloud(rng, n, spread=25.0):
    cloud = np.zeros(n, [('x', '<f4'), ('y', '<f4'), ('z', '<f4'), ('intensity', '<f4'),
                         ('ring', '<u2')])
    cloud['x'] = rng.uniform(0.5, spread, n)
    cloud['y'] = rng.uniform(-spread, spread, n)
    cloud['z'] = rng.uniform(-0.5, 1.5, n)
    cloud['intensity'] = rng.uniform(0, 1, n)
    cloud['ring'] = rng.integers(0, 4, n)
    return cloud


def test_segment_labels_every_point_from_its_cell():
    rng = np.random.default_rng(1)
    model = small_model()
    pipeline = VolMapPipeline.from_model(CONFIG, model, backend='eager')
    clouds = {name: sensor_cloud(rng, 500) for name in CONFIG.sensor_names}
    clouds['S3'] = None
    result = pipeline.segment_arrays(clouds)
    assert result.missing_sensors == ('S3',)
    assert len(result.points) == 2000
    assert set(result.timings_ms) == set(STAGES)
    inside = result.cell_index != OUTSIDE_ROI
    assert inside.any() and (~inside).any()
    assert (result.labels[~inside] == UNLABELLED).all()
    assert (result.confidence[~inside] == 0).all()
    assert (result.labels[inside] < 6).all()
    assert ((result.confidence[inside] > 1 / 6 - 1e-6) & (result.confidence[inside] <= 1)).all()
    # Independent check: the network's argmax at each point's cell.
    volume = pipeline.encoder.encode(result.points).volume.copy()
    with torch.no_grad():
        logits = model(torch.from_numpy(volume)[None])[0].reshape(6, -1)
    expected = logits.argmax(0).numpy()[result.cell_index[inside]]
    np.testing.assert_array_equal(result.labels[inside], expected)


def test_messages_and_output_points():
    from rosbags.typesys import get_typestore, Stores
    typestore = get_typestore(Stores.ROS2_JAZZY)
    Header = typestore.types['std_msgs/msg/Header']
    Time = typestore.types['builtin_interfaces/msg/Time']
    rng = np.random.default_rng(2)
    pipeline = VolMapPipeline.from_model(CONFIG, small_model(), backend='eager')
    arrays = {name: sensor_cloud(rng, 100) for name in CONFIG.sensor_names}
    messages = {name: rosbags_cloud(cloud, Header(stamp=Time(sec=1, nanosec=0), frame_id=name),
                                    typestore) for name, cloud in arrays.items()}
    from_messages = pipeline.segment_messages(messages)
    from_arrays = pipeline.segment_arrays(arrays)
    np.testing.assert_array_equal(from_messages.labels, from_arrays.labels)
    out = output_points(from_messages)
    assert out.dtype == OUTPUT_DTYPE
    assert out['sensor'].tolist() == sorted(out['sensor'].tolist())
    np.testing.assert_array_equal(out['label'], from_messages.labels)


def test_empty_cycle():
    pipeline = VolMapPipeline.from_model(CONFIG, small_model(), backend='eager')
    result = pipeline.segment({})
    assert len(result.points) == 0 and result.labels.shape == (0,)
    assert result.missing_sensors == CONFIG.sensor_names


def test_from_config_checks_weights(tmp_path):
    with pytest.raises(WeightsError, match='not found'):
        VolMapPipeline.from_config(CONFIG, weights=str(tmp_path / 'missing.pt'))
    wrong = tmp_path / 'wrong_channels.pt'
    save_checkpoint(wrong, small_model(in_channels=10), class_names=CONFIG.class_names, rig={})
    with pytest.raises(WeightsError, match='grid.channels'):
        VolMapPipeline.from_config(CONFIG, weights=str(wrong))
    names = tmp_path / 'wrong_names.pt'
    save_checkpoint(names, small_model(), class_names=('a', 'b', 'c', 'd', 'e', 'f'), rig={})
    with pytest.raises(WeightsError, match='class_names'):
        VolMapPipeline.from_config(CONFIG, weights=str(names))
    good = tmp_path / 'good.pt'
    save_checkpoint(good, small_model(), class_names=CONFIG.class_names, rig={})
    fp32 = apply_overrides(CONFIG, ['model.precision:=fp32'])  # no precision measurement
    assert VolMapPipeline.from_config(fp32, weights=str(good)).engine is not None


def test_unknown_sensor_name():
    pipeline = VolMapPipeline.from_model(CONFIG, small_model(), backend='eager')
    with pytest.raises(KeyError, match='S9'):
        pipeline.transform('S9', sensor_cloud(np.random.default_rng(0), 3))


@pytest.mark.parametrize('sensor_index', [0, 3])
def test_output_points_in_blocks_are_the_fields_written_plainly(sensor_index):
    """output_points writes OUTPUT_CHUNK points at a time into an array.array (and leaves a
    sensor index of 0 to the zero fill): the same bytes as assigning each field at once."""
    from volmap_ros.fusion import Points
    from volmap_ros.pipeline import OUTPUT_CHUNK, SegmentationResult

    rng = np.random.default_rng(sensor_index)
    n = OUTPUT_CHUNK + 123
    points = Points(np.asfortranarray(rng.normal(size=(n, 3)).astype(np.float32)),
                    rng.random(n).astype(np.float32), rng.integers(0, 64, n).astype(np.uint16),
                    np.full(n, sensor_index, np.uint8), np.full(n, 64, np.uint16))
    labels = rng.integers(0, 256, n).astype(np.uint8)
    confidence = rng.random(n).astype(np.float32)
    result = SegmentationResult(points, labels, confidence, np.zeros(n, np.int64),
                                np.zeros(4, np.uint8))
    expected = np.zeros(n, OUTPUT_DTYPE)
    for name, column in (('x', points.xyz[:, 0]), ('y', points.xyz[:, 1]),
                         ('z', points.xyz[:, 2]), ('intensity', points.intensity),
                         ('label', labels), ('confidence', confidence),
                         ('sensor', points.sensor), ('ring', points.ring)):
        expected[name] = column
    out = output_points(result)
    assert out.dtype == OUTPUT_DTYPE and out.tobytes() == expected.tobytes()
