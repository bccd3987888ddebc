"""The segmenter's ROS parameters: defaults = the shipped preset, params files and ``-p``
overrides, errors that name the parameter, and a clear non-zero exit without weights.

The executable's ``main`` runs in the test process (its own rclpy init and shutdown, output
captured at the file descriptors): a tenth of a second where a subprocess takes seconds.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
import yaml

from helpers import REPO, segmenter_command
from volmap_ros.config import (config_from_parameters, config_to_dict, ConfigError, description,
                               flatten, load_preset, parameter_defaults, plain_value,
                               sensor_parameter_defaults)

pytestmark = [pytest.mark.ros]

COCOON = load_preset('cocoon')


class Segmenter:
    """``segmenter`` in-process: ``run(*argv)`` -> (exit status, stdout, stderr)."""

    def __init__(self, capfd: pytest.CaptureFixture[str]) -> None:
        self.capfd = capfd

    def run(self, *argv: str) -> tuple[int, str, str]:
        from volmap_ros.ros.segmenter import main

        self.capfd.readouterr()
        code = main(['segmenter', *argv])
        out, err = self.capfd.readouterr()
        return code, out, err

    def command(self, command: list[str]) -> tuple[int, str, str]:
        """A :func:`helpers.segmenter_command` list (python -m module ...), run in-process."""
        assert command[1:3] == ['-m', 'volmap_ros.ros.segmenter'], command
        return self.run(*command[3:])

    def print_params(self, *ros_args: str) -> dict[str, Any]:
        """``segmenter --print-params --ros-args ...``: the printed ``ros__parameters``."""
        code, out, err = self.run('--print-params', *(('--ros-args', *ros_args) if ros_args
                                                      else ()))
        assert code == 0, err
        return yaml.safe_load(out)['/**']['ros__parameters']


@pytest.fixture
def segmenter(capfd: pytest.CaptureFixture[str]) -> Segmenter:
    return Segmenter(capfd)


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

def test_defaults_are_the_shipped_preset(segmenter: Segmenter) -> None:
    assert segmenter.print_params() == config_to_dict(COCOON)


def test_shipped_params_file_gives_the_same_settings_as_the_defaults(
        segmenter: Segmenter) -> None:
    assert segmenter.print_params('--params-file', str(REPO / 'config' / 'cocoon.yaml')) == (
        config_to_dict(COCOON))


def test_kitti_params_file_swaps_the_rig(segmenter: Segmenter) -> None:
    params = segmenter.print_params('--params-file', str(REPO / 'config' / 'kitti.yaml'))
    assert params == config_to_dict(load_preset('kitti'))
    assert params['sensors']['names'] == ['velodyne']


def test_overrides_and_a_params_file_of_a_new_rig(segmenter: Segmenter, tmp_path: Path) -> None:
    rig = tmp_path / 'rig.yaml'
    rig.write_text(yaml.safe_dump({'/**': {'ros__parameters': {
        'sensors': {'names': ['front', 'rear'],
                    'front': {'topic': '/front/points', 'frame_id': 'front_lidar',
                              'vertical_angles_deg': [-1.0, 1.0], 'translation': [2, 0, 1]},
                    'rear': {'topic': '/rear/points', 'frame_id': 'rear_lidar',
                             'vertical_angles_deg': [0.0], 'rotation_rpy_deg': [0, 0, 180]}},
        'sync': {'timeout': 0.1}}}}))
    params = segmenter.print_params('--params-file', str(rig), '-p', 'output.topic:=/labels',
                                    '-p', 'qos.profile:=reliable', '-p', 'sync.tolerance:=0.02')
    assert params['sensors']['names'] == ['front', 'rear']
    assert params['sensors']['front']['translation'] == [2.0, 0.0, 1.0]
    assert params['sensors']['rear']['max_range'] == 80.0  # the dataclass default
    assert params['sync'] == {'tolerance': 0.02, 'timeout': 0.1, 'max_age': 1.0}
    assert params['output']['topic'] == '/labels'
    assert params['qos']['profile'] == 'reliable'
    assert params['grid'] == config_to_dict(COCOON)['grid']


def test_invalid_value_is_a_clear_error_naming_the_parameter(segmenter: Segmenter) -> None:
    code, _out, err = segmenter.run('--print-params', '--ros-args', '-p', 'grid.cell_size:=0.7')
    assert code == 1
    assert 'cannot start: grid.cell_size (0.7) must divide' in err
    code, _out, err = segmenter.run('--print-params', '--ros-args', '-p', 'qos.profile:=fast')
    assert code == 1 and 'qos.profile' in err
    code, _out, err = segmenter.run('--print-params', '--ros-args', '-p',
                                    'sensors.names:=[S1, S9]')
    assert code == 1 and 'sensors.S9.topic is not set' in err


def test_unknown_parameter_is_reported(segmenter: Segmenter) -> None:
    code, _out, err = segmenter.run('--print-params', '--ros-args', '-p', 'grid.cel_size:=0.5')
    assert code == 0
    assert 'parameter grid.cel_size is not a volmap_ros parameter' in err


def test_missing_weights_is_a_clear_error_and_a_non_zero_exit(
        segmenter: Segmenter, tmp_path: Path) -> None:
    code, _out, err = segmenter.command(segmenter_command(tmp_path / 'nothing.pt'))
    assert code == 1
    assert f'cannot start: weights file not found: {tmp_path / "nothing.pt"}' in err
    assert 'Traceback' not in err


def test_corrupt_weights_is_a_clear_error(segmenter: Segmenter, tmp_path: Path) -> None:
    corrupt = tmp_path / 'corrupt.pt'
    corrupt.write_bytes(b'not a checkpoint')
    code, _out, err = segmenter.command(segmenter_command(corrupt))
    assert code == 1
    assert 'is not a readable checkpoint' in err


def test_weights_for_other_classes_are_refused(segmenter: Segmenter, weights_path: Path) -> None:
    command = segmenter_command(weights_path, 'class_names:=[bg, thing]')
    code, _out, err = segmenter.command(command)
    assert code == 1
    assert 'were trained for classes' in err


def test_weights_for_another_grid_are_refused(segmenter: Segmenter, weights_path: Path) -> None:
    code, _out, err = segmenter.command(segmenter_command(weights_path, 'grid.cell_size:=0.5'))
    assert code == 1
    assert 'trained with grid.cell_size = 0.4 but the configuration has 0.5' in err
