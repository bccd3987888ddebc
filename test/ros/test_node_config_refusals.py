"""The last ways in of issue 22 at start-up and on arrival: a params file nested 5,000 levels
deep (or holding a value PyYAML cannot build) ends in one ``cannot start`` line, never a
traceback; an output topic that is one of the node's own inputs is refused; finite points
farther than the sensor's ``range_limit`` (up to 3.4e38 m) are dropped and counted."""

from __future__ import annotations


import numpy as np
import pytest

from volmap_ros.arrivals import admit_cloud
from volmap_ros.config import apply_overrides, ConfigError, load_config, load_preset
from volmap_ros.pipeline import VolMapPipeline

DEPTH = 5_000


@pytest.fixture(scope='module')
def params_files(tmp_path_factory: pytest.TempPathFactory) -> dict[str, str]:
    folder = tmp_path_factory.mktemp('deep')
    head = '/**:\n  ros__parameters:\n'
    texts = {
        'deep_list': f'{head}    a: {"[" * DEPTH}{"]" * DEPTH}\n',
        'deep_map': head + ''.join('  ' * (i + 2) + f'k{i}:\n' for i in range(DEPTH))
        + '  ' * (DEPTH + 2) + '1\n',
        'bad_date': f'{head}    a: 2020-13-45\n',
    }
    paths = {}
    for name, text in texts.items():
        paths[name] = folder / f'{name}.yaml'
        paths[name].write_text(text)
    return {name: str(path) for name, path in paths.items()}


@pytest.mark.ros
@pytest.mark.parametrize('name, match', [('deep_list', 'nested too deeply'),
                                         ('deep_map', 'nested too deeply'),
                                         ('bad_date', 'month must be in 1..12')])
def test_any_params_file_fails_in_one_line(params_files, capfd, name, match):
    from test_node_startup_faults import start

    status, lines = start(capfd, '--params-file', params_files[name])
    assert status == 1, lines[-5:]
    assert len(lines) == 1 and 'cannot start' in lines[0] and match in lines[0], lines[-5:]


def test_config_files_nested_too_deep_are_config_errors(params_files):
    for name in ('deep_list', 'deep_map', 'bad_date'):
        with pytest.raises(ConfigError, match='not valid YAML'):
            load_config(params_files[name])
    with pytest.raises(ConfigError, match='not a YAML value'):
        apply_overrides(load_preset('cocoon'), [f'sync.timeout:={"[" * DEPTH}'])


@pytest.mark.parametrize('assignment, sensor', [
    ('output.topic:=/lidar/s1/points', 'S1'),
    ('output.topic:=lidar/s2/points', 'S2'),          # relative: the same topic at the root
    ('output.colored_topic:=/lidar/s5/points', 'S5'),
])
def test_output_onto_an_input_is_refused(assignment, sensor):
    with pytest.raises(ConfigError, match=f'sensors.{sensor}.topic') as error:
        apply_overrides(load_preset('cocoon'), [assignment])
    assert assignment.split(':=')[0] in str(error.value)


@pytest.mark.ros
def test_node_refuses_output_onto_its_input(capfd):
    from test_node_startup_faults import start

    status, lines = start(capfd, '-p', 'output.topic:=/lidar/s1/points')
    assert status == 1 and len(lines) == 1, lines
    assert 'cannot start' in lines[0] and 'own input' in lines[0], lines


@pytest.fixture(scope='module')
def pipeline(weights_path):
    # the point stages are under test, not the network: eager, no OpenVINO compile or precision
    # measurement for an engine these tests never run
    config = apply_overrides(load_preset('cocoon'), [f'model.weights:={weights_path}',
                                                     'pipeline.kernels:=numpy',
                                                     'model.backend:=eager',
                                                     'sensors.S2.range_limit:=100'])
    return VolMapPipeline.from_config(config)


def far_cloud() -> tuple[np.ndarray, int]:
    """(N,) x/y/z float32 cloud: near points, and finite ones up to 3.4e38 m; the far count."""
    rng = np.random.default_rng(0)
    cloud = np.zeros(400, [('x', '<f4'), ('y', '<f4'), ('z', '<f4')])
    cloud['x'] = rng.uniform(-20.0, 20.0, 400)
    cloud['y'] = rng.uniform(-20.0, 20.0, 400)
    far = np.array([0, 7, 99, 250, 399])
    cloud['x'][far] = [3.4e38, -1e30, 150.0, 1e6, 101.0]
    cloud['z'][far[:2]] = [-3.4e38, 2e38]
    return cloud, len(far)


def test_far_points_are_dropped_and_counted(pipeline):
    cloud, far = far_cloud()
    s2 = pipeline.config.sensor('S2')
    result = pipeline.transform('S2', cloud)
    assert result.dropped_far == far and result.dropped_nonfinite == 0
    assert len(result.points) == len(cloud) - far
    offsets = result.points.xyz.astype(np.float64) - np.asarray(s2.translation)
    assert np.sqrt((offsets ** 2).sum(axis=1)).max() <= s2.range_limit
    near = pipeline.transform('S2', cloud[np.abs(cloud['x']) < 100])
    assert near.dropped_far == 0 and len(near.points) == len(cloud) - far


@pytest.mark.ros
def test_admission_counts_far_points(pipeline):
    from std_msgs.msg import Header

    from volmap_ros.pointcloud import rclpy_cloud

    cloud, far = far_cloud()
    msg = rclpy_cloud(cloud, Header(frame_id=pipeline.config.sensor('S2').frame_id))
    admission = admit_cloud(pipeline, 'S2', msg)
    assert admission.item is not None and len(admission.item.points) == len(cloud) - far
    assert admission.counts == {'far_points': far}
    ((kind, text),) = admission.problems
    assert kind == 'far_points' and 'sensors.S2.range_limit 100 m' in text


def test_default_range_limit_keeps_a_real_rig_range():
    """250 m by default: beyond any automotive LiDAR's returns (HDL-64E: 120 m)."""
    for preset in ('cocoon', 'kitti'):
        assert all(s.range_limit == 250.0 for s in load_preset(preset).sensors)
