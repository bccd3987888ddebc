"""The segmenter's ROS parameters: defaults = the shipped preset, params files and ``-p``
overrides, errors that name the parameter, and a clear non-zero exit without weights."""

from __future__ import annotations

from pathlib import Path
import subprocess
import sys
from typing import Any

import pytest
import yaml

from conftest import REPO, segmenter_command
from volmap_ros.config import config_to_dict, ConfigError, flatten, load_preset
from volmap_ros.node_params import (config_from_parameters, description, parameter_defaults,
                                    plain_value, sensor_parameter_defaults)

COCOON = load_preset('cocoon')


def print_params(*ros_args: str) -> dict[str, Any]:
    """Run ``segmenter --print-params --ros-args ...``; the printed ``ros__parameters``."""
    command = [sys.executable, '-m', 'volmap_ros.segmenter_node', '--print-params']
    if ros_args:
        command += ['--ros-args', *ros_args]
    done = subprocess.run(command, cwd=REPO, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    return yaml.safe_load(done.stdout)['/**']['ros__parameters']


def run_segmenter(*command: str, timeout: float = 120) -> subprocess.CompletedProcess:
    return subprocess.run(list(command), cwd=REPO, capture_output=True, text=True,
                          timeout=timeout)


# --------------------------------------------------------------------------- without DDS

def test_parameter_names_are_the_flattened_config_with_sensor_names_first() -> None:
    defaults = parameter_defaults(COCOON)
    assert list(defaults)[0] == 'sensors.names'
    assert set(defaults) == set(flatten(config_to_dict(COCOON)))
    for name in ('grid.cell_size', 'sensors.S1.topic', 'sensors.S1.translation',
                 'model.weights', 'model.threads', 'sync.tolerance', 'sync.timeout',
                 'sync.max_age', 'output.topic', 'output.colored_topic', 'qos.profile',
                 'qos.depth', 'vehicle_frame', 'class_names'):
        assert name in defaults
        assert description(name), name
    assert defaults['output.topic'] == '/volmap/labels'
    assert defaults['vehicle_frame'] == 'base_link'


def test_unknown_sensor_has_required_fields_without_default() -> None:
    fields = sensor_parameter_defaults('S9', COCOON)
    assert fields['sensors.S9.topic'] is None and fields['sensors.S9.frame_id'] is None
    assert fields['sensors.S9.max_range'] == 80.0
    assert sensor_parameter_defaults('S2', COCOON)['sensors.S2.topic'] == '/lidar/s2/points'


def test_config_from_parameters_round_trips_and_names_bad_values() -> None:
    values = parameter_defaults(COCOON)
    assert config_from_parameters(values) == COCOON
    values['sensors.S1.translation'] = [0, 0, 1]  # integers for floats, as in a params file
    assert config_from_parameters(values).sensor('S1').translation == (0.0, 0.0, 1.0)
    with pytest.raises(ConfigError, match='grid.cell_size'):
        config_from_parameters({**values, 'grid.cell_size': 0.7})
    with pytest.raises(ConfigError, match='sensors.S9.topic is not set'):
        config_from_parameters({**values, 'sensors.names': ['S1', 'S9'],
                                **sensor_parameter_defaults('S9', COCOON)})
    assert plain_value((1, (2.0, 'a'))) == [1, [2.0, 'a']]


# --------------------------------------------------------------------------- the executable

def test_defaults_are_the_shipped_preset() -> None:
    assert print_params() == config_to_dict(COCOON)


def test_shipped_params_file_gives_the_same_settings_as_the_defaults() -> None:
    assert print_params('--params-file', str(REPO / 'config' / 'cocoon.yaml')) == (
        config_to_dict(COCOON))


def test_kitti_params_file_swaps_the_rig() -> None:
    params = print_params('--params-file', str(REPO / 'config' / 'kitti.yaml'))
    assert params == config_to_dict(load_preset('kitti'))
    assert params['sensors']['names'] == ['velodyne']


def test_overrides_and_a_params_file_of_a_new_rig(tmp_path: Path) -> None:
    rig = tmp_path / 'rig.yaml'
    rig.write_text(yaml.safe_dump({'/**': {'ros__parameters': {
        'sensors': {'names': ['front', 'rear'],
                    'front': {'topic': '/front/points', 'frame_id': 'front_lidar',
                              'vertical_angles_deg': [-1.0, 1.0], 'translation': [2, 0, 1]},
                    'rear': {'topic': '/rear/points', 'frame_id': 'rear_lidar',
                             'vertical_angles_deg': [0.0], 'rotation_rpy_deg': [0, 0, 180]}},
        'sync': {'timeout': 0.1}}}}))
    params = print_params('--params-file', str(rig), '-p', 'output.topic:=/labels',
                          '-p', 'qos.profile:=reliable', '-p', 'sync.tolerance:=0.02')
    assert params['sensors']['names'] == ['front', 'rear']
    assert params['sensors']['front']['translation'] == [2.0, 0.0, 1.0]
    assert params['sensors']['rear']['max_range'] == 80.0  # the dataclass default
    assert params['sync'] == {'tolerance': 0.02, 'timeout': 0.1, 'max_age': 1.0}
    assert params['output']['topic'] == '/labels'
    assert params['qos']['profile'] == 'reliable'
    assert params['grid'] == config_to_dict(COCOON)['grid']


def test_invalid_value_is_a_clear_error_naming_the_parameter() -> None:
    done = run_segmenter(sys.executable, '-m', 'volmap_ros.segmenter_node', '--print-params',
                         '--ros-args', '-p', 'grid.cell_size:=0.7')
    assert done.returncode == 1
    assert 'cannot start: grid.cell_size (0.7) must divide' in done.stderr
    done = run_segmenter(sys.executable, '-m', 'volmap_ros.segmenter_node', '--print-params',
                         '--ros-args', '-p', 'qos.profile:=fast')
    assert done.returncode == 1 and 'qos.profile' in done.stderr
    done = run_segmenter(sys.executable, '-m', 'volmap_ros.segmenter_node', '--print-params',
                         '--ros-args', '-p', 'sensors.names:=[S1, S9]')
    assert done.returncode == 1 and 'sensors.S9.topic is not set' in done.stderr


def test_unknown_parameter_is_reported(tmp_path: Path) -> None:
    done = run_segmenter(sys.executable, '-m', 'volmap_ros.segmenter_node', '--print-params',
                         '--ros-args', '-p', 'grid.cel_size:=0.5')
    assert done.returncode == 0
    assert 'parameter grid.cel_size is not a volmap_ros parameter' in done.stderr


def test_missing_weights_is_a_clear_error_and_a_non_zero_exit(tmp_path: Path) -> None:
    done = run_segmenter(*segmenter_command(tmp_path / 'nothing.pt'))
    assert done.returncode == 1
    assert f'cannot start: weights file not found: {tmp_path / "nothing.pt"}' in done.stderr
    assert 'Traceback' not in done.stderr


def test_corrupt_weights_is_a_clear_error(tmp_path: Path) -> None:
    corrupt = tmp_path / 'corrupt.pt'
    corrupt.write_bytes(b'not a checkpoint')
    done = run_segmenter(*segmenter_command(corrupt))
    assert done.returncode == 1
    assert 'is not a readable checkpoint' in done.stderr


def test_weights_for_other_classes_are_refused(tmp_path: Path, weights_path: Path) -> None:
    done = run_segmenter(*segmenter_command(weights_path, 'class_names:=[bg, thing]'))
    assert done.returncode == 1
    assert 'were trained for classes' in done.stderr
