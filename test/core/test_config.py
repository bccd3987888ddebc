"""The rig configuration: shipped presets load, round-trip, and bad YAML names the key."""

import dataclasses

import pytest
import yaml

from helpers import REPO
from volmap_ros import config as cfg


def write(tmp_path, params):
    path = tmp_path / 'rig.yaml'
    path.write_text(yaml.safe_dump({'/**': {'ros__parameters': params}}))
    return path


def cocoon_params():
    return cfg.config_to_dict(cfg.load_config(REPO / 'config' / 'cocoon.yaml'))


def test_cocoon_preset_is_the_papers_setting():
    config = cfg.load_config(REPO / 'config' / 'cocoon.yaml')
    assert config.sensor_names == ('S1', 'S2', 'S3', 'S4', 'S5')
    assert config.grid.shape == (4, 150, 100)
    assert (config.grid.x_min, config.grid.x_max) == (-30.0, 30.0)
    assert (config.grid.y_min, config.grid.y_max) == (-20.0, 20.0)
    assert config.grid.cell_size == 0.4
    assert config.vehicle_frame == 'base_link'
    assert config.class_names == ('background', 'car', 'van', 'truck', 'pedestrian', 'cyclist')
    for sensor in config.sensors:
        assert sensor.vertical_angles_deg == (-1.6, -0.8, 0.0, 0.8)
        assert sensor.horizontal_fov_deg == 145.0
        assert sensor.horizontal_resolution_deg == 0.25
    # S1 front-left, S5 front-right, as in the paper's ablation.
    s1, s5 = config.sensor('S1'), config.sensor('S5')
    assert s1.translation[0] > 0 and s1.translation[1] > 0
    assert s5.translation[0] > 0 and s5.translation[1] < 0


def test_kitti_preset_is_the_papers_shape():
    config = cfg.load_config(REPO / 'config' / 'kitti.yaml')
    assert config.grid.shape == (10, 160, 112)
    (velodyne,) = config.sensors
    assert velodyne.layers == 64
    assert velodyne.vertical_angles_deg[0] == pytest.approx(-24.8)
    assert velodyne.vertical_angles_deg[-1] == pytest.approx(2.0)
    assert velodyne.translation[2] == pytest.approx(1.73)
    assert config.grid.azimuth_fov_deg == 90.0


@pytest.mark.parametrize('preset', cfg.PRESETS)
def test_presets_round_trip_through_dict_and_flat_parameters(preset):
    config = cfg.load_preset(preset)
    nested = cfg.config_to_dict(config)
    assert cfg.config_from_dict(nested) == config
    flat = cfg.flatten(nested)
    assert 'grid.cell_size' in flat
    assert f'sensors.{config.sensor_names[0]}.topic' in flat
    assert cfg.config_from_dict(cfg.unflatten(flat)) == config


def test_bare_sections_without_ros_parameters_wrapper(tmp_path):
    path = tmp_path / 'bare.yaml'
    path.write_text(yaml.safe_dump(cocoon_params()))
    assert cfg.load_config(path) == cfg.load_preset('cocoon')


def test_integers_are_accepted_for_floats(tmp_path):
    params = cocoon_params()
    params['grid']['x_max'] = 30
    assert cfg.load_config(write(tmp_path, params)).grid.x_max == 30.0


@pytest.mark.parametrize('mutate, key', [
    (lambda p: p['grid'].pop('cell_size') and p['grid'].update(cell_size='big'),
     'grid.cell_size'),
    (lambda p: p['sensors']['S3'].pop('topic'), 'sensors.S3.topic'),
    (lambda p: p['sensors'].pop('S2'), 'sensors.S2'),
    (lambda p: p['sensors']['S1'].update(translation=[1.0, 2.0]), 'sensors.S1.translation'),
    (lambda p: p['sensors']['S1'].update(vertical_angles_deg=[0.8, -1.6]),
     'sensors.S1.vertical_angles_deg'),
    (lambda p: p['grid'].update(x_min=10.0, x_max=-10.0), 'grid.x_max'),
    (lambda p: p['grid'].update(cell_size=0.7), 'grid.cell_size'),
    (lambda p: p['grid'].update(channels=0), 'grid.channels'),
    (lambda p: p['grid'].update(channels=4.5), 'grid.channels'),
    (lambda p: p['sync'].update(timeout='soon'), 'sync.timeout'),
    (lambda p: p['grid'].update(colour='red'), 'grid.colour'),
    (lambda p: p.update(class_names=['background']), 'class_names'),
    (lambda p: p['sensors']['S4'].update(topic='/lidar/s1/points'), 'share a topic'),
    (lambda p: p['sensors']['S1'].update(dropout=1.5), 'sensors.S1.dropout'),
    (lambda p: p['model'].update(backend='gpu'), 'model.backend'),
    (lambda p: p.pop('sensors'), 'sensors'),
])
def test_bad_yaml_names_the_key(tmp_path, mutate, key):
    params = cocoon_params()
    mutate(params)
    with pytest.raises(cfg.ConfigError, match=key.replace('.', r'\.').replace('[', r'\[')):
        cfg.load_config(write(tmp_path, params))


def test_unparseable_and_missing_files(tmp_path):
    bad = tmp_path / 'bad.yaml'
    bad.write_text('grid: [unclosed')
    with pytest.raises(cfg.ConfigError, match='not valid YAML'):
        cfg.load_config(bad)
    with pytest.raises(cfg.ConfigError, match='not found'):
        cfg.load_config(tmp_path / 'nope.yaml')


def test_sensor_ablation_subset():
    config = cfg.load_preset('cocoon').with_sensors(['S1', 'S5'])
    assert config.sensor_names == ('S1', 'S5')
    with pytest.raises(cfg.ConfigError, match='S9'):
        cfg.load_preset('cocoon').with_sensors(['S9'])


@pytest.mark.parametrize('preset', ['cocoon', 'kitti'])
def test_presets_override_only_the_rig(preset):
    """One source for each default: the node, sync, output and QoS settings of a shipped preset
    are the dataclass defaults; a preset overrides the rig (sensors, grid, model.preset)."""
    config = cfg.load_preset(preset)
    assert config.sync == cfg.SyncConfig()
    assert config.output == cfg.OutputConfig()
    assert config.qos == cfg.QosConfig()
    # The preset's own: which shipped weights, and (kitti) the ground filter its card reports.
    assert dataclasses.replace(config.model, preset='cocoon', ground_filter=0.0) == (
        cfg.ModelConfig())
    assert config.class_names == cfg.DEFAULT_CLASS_NAMES


def test_every_parameter_is_described_once_in_its_dataclass_field():
    """The field's ``param`` description is the ROS descriptor's text (``description``) for
    every parameter of both presets and of a sensor the presets do not have, and every field of
    every section is such a parameter (a new field without a description fails here)."""
    fields = cfg.parameter_fields()
    for section, cls in cfg.SECTIONS.items():
        assert {f'{section}.{f.name}' for f in dataclasses.fields(cls)} <= set(fields)
    assert set(cfg.SENSOR_FIELDS) <= set(fields)
    for name, field in fields.items():
        assert field.metadata['description'], name
    names = list(cfg.sensor_parameter_defaults('front', cfg.load_preset('cocoon')))
    for preset in cfg.PRESETS:
        names += cfg.parameter_defaults(cfg.load_preset(preset))
    for name in names:
        leaf = name.rsplit('.', 1)[-1] if name.startswith('sensors.') else name
        key = 'sensors.names' if name == 'sensors.names' else leaf
        assert cfg.description(name) == fields[key].metadata['description'], name
