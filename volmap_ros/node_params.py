"""ROS parameters of the segmenter <-> :class:`volmap_ros.config.VolMapConfig`.

The parameter names are the dotted names of ``flatten(config_to_dict(config))``; their defaults
come from the shipped cocoon preset. ``sensors.names`` is declared first, then each listed
sensor's fields, with the preset's values where the preset has a sensor of that name and the
dataclass defaults (or nothing, for ``topic``, ``frame_id`` and ``vertical_angles_deg``)
otherwise. All parameters are read-only: the node does not reconfigure at run time.

Parameters are declared with dynamic typing so that ``translation: [0, 0, 1]`` in a params file
(integers for floats) is accepted; :func:`volmap_ros.config.config_from_dict` then checks every
value and its error names the parameter.
"""

from __future__ import annotations

import dataclasses
from typing import Any, Mapping

from volmap_ros.config import (config_from_dict, config_to_dict, ConfigError, flatten,
                               sensor_field_defaults, SensorConfig, unflatten, VolMapConfig)

SENSOR_FIELDS = tuple(f.name for f in dataclasses.fields(SensorConfig) if f.name != 'name')
"""Per-sensor parameter leaves, in declaration order (``sensors.<name>.<field>``)."""

DESCRIPTIONS = {
    'vehicle_frame': 'frame of the output cloud and of the extrinsics (REP 103)',
    'class_names': 'label i of the output is class_names[i]; 255 = outside the ROI',
    'grid.x_min': 'ROI start along x, metres (vehicle frame)',
    'grid.x_max': 'ROI end along x, metres',
    'grid.y_min': 'ROI start along y, metres',
    'grid.y_max': 'ROI end along y, metres',
    'grid.cell_size': 'cell edge, metres (must divide the ROI)',
    'grid.channels': 'volume channels C (layers are binned into them)',
    'grid.azimuth_fov_deg': 'points outside +-fov/2 around +x are outside the ROI',
    'grid.intensity_max': 'intensity that maps to 1.0 in the volume',
    'model.preset': 'preset whose shipped weights are used when model.weights is empty',
    'model.weights': 'checkpoint path; empty: the weights shipped in the package',
    'model.threads': 'inference threads (PyTorch, ONNX Runtime, OpenVINO); 0: all cores',
    'model.backend': 'inference engine: auto | eager | onnxruntime | openvino | openvino-bf16',
    'sync.tolerance': "s; clouds within this of a group's first cloud are one cycle",
    'sync.timeout': 's on the node clock; run with the clouds that came this long after the first',
    'sync.max_age': 's; clouds older than this behind the newest are dropped',
    'output.topic': 'labelled PointCloud2',
    'output.colored_topic': 'colourised copy (rgb field), computed only while subscribed',
    'output.slow_cycle_ms': 'diagnostics WARN above this latency',
    'output.log_period': 's between throttled status logs',
    'qos.profile': 'input QoS: sensor_data (best effort) | reliable',
    'qos.depth': 'input history depth',
    'sensors.names': "the rig's sensors, in order (the output sensor field indexes it)",
    'topic': 'PointCloud2 input topic',
    'frame_id': 'expected header.frame_id; clouds of another frame are dropped',
    'vertical_angles_deg': 'layer elevations, ascending (ring 0 lowest)',
    'translation': 'sensor -> vehicle translation [x, y, z], metres',
    'rotation_rpy_deg': 'sensor -> vehicle rotation [roll, pitch, yaw], degrees',
    'horizontal_fov_deg': 'horizontal field of view (simulator)',
    'horizontal_resolution_deg': 'azimuth step (simulator)',
    'min_range': 'metres (simulator)',
    'max_range': 'metres (simulator)',
    'range_noise_std': 'metres (simulator)',
    'dropout': 'fraction of lost returns (simulator)',
    'stamp_offset': 's; header stamp offset of this sensor (simulator)',
}


def description(name: str) -> str:
    """Human description of a dotted parameter name (per-sensor fields by their leaf)."""
    if name in DESCRIPTIONS:
        return DESCRIPTIONS[name]
    return DESCRIPTIONS.get(name.rsplit('.', 1)[-1], '')


def parameter_defaults(config: VolMapConfig) -> dict[str, Any]:
    """Dotted parameter name -> default value (lists for tuples), ``sensors.names`` first."""
    flat = flatten(config_to_dict(config))
    ordered = {'sensors.names': flat.pop('sensors.names')}
    ordered.update(flat)
    return ordered


def sensor_parameter_defaults(name: str, defaults: VolMapConfig) -> dict[str, Any]:
    """``sensors.<name>.<field>`` -> default (None: required, no default) for one sensor."""
    if name in defaults.sensor_names:
        section = config_to_dict(defaults)['sensors'][name]
    else:
        section = sensor_field_defaults()
    return {f'sensors.{name}.{leaf}': section.get(leaf) for leaf in SENSOR_FIELDS}


def plain_value(value: Any) -> Any:
    """A value read from rclpy (``array.array`` for some arrays) -> plain Python (lists)."""
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    if isinstance(value, (list, tuple)):
        return [plain_value(v) for v in value]
    try:
        return [plain_value(v) for v in value.tolist()]
    except AttributeError:
        return list(value)


def config_from_parameters(values: Mapping[str, Any]) -> VolMapConfig:
    """Dotted parameter values -> a validated VolMapConfig.

    None marks a parameter that was declared without a default and never set. Raises
    ConfigError naming the parameter.
    """
    missing = [name for name, value in values.items() if value is None]
    if missing:
        raise ConfigError(f'parameter {missing[0]} is not set (a sensor that is not in the '
                          f'default rig needs topic, frame_id and vertical_angles_deg)')
    return config_from_dict(unflatten({name: plain_value(v) for name, v in values.items()}))


def declare_config(node: Any, defaults: VolMapConfig) -> tuple[VolMapConfig, list[str]]:
    """Declare every parameter of the vocabulary on ``node`` and build the config from them.

    Returns (config, unknown) where ``unknown`` lists the parameter overrides given to the node
    (params file, ``-p``) that are not part of the vocabulary: probably a typo, reported by the
    caller. Raises ConfigError for an invalid or missing value.
    """
    from rcl_interfaces.msg import ParameterDescriptor

    def declare(name: str, default: Any) -> Any:
        descriptor = ParameterDescriptor(name=name, description=description(name),
                                         read_only=True, dynamic_typing=True)
        return plain_value(node.declare_parameter(name, default, descriptor).value)

    values: dict[str, Any] = {}
    base = parameter_defaults(defaults)
    names = declare('sensors.names', base.pop('sensors.names'))
    values['sensors.names'] = names
    if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
        raise ConfigError(f'sensors.names: expected a list of strings, got {names!r}')
    for name in names:
        for param, default in sensor_parameter_defaults(name, defaults).items():
            values[param] = declare(param, default)
    for param, default in base.items():
        if not param.startswith('sensors.'):
            values[param] = declare(param, default)
    overrides = getattr(node, '_parameter_overrides', {}) or {}
    declared = set(values) | {'use_sim_time'}
    unknown = sorted(name for name in overrides if name not in declared)
    return config_from_parameters(values), unknown
