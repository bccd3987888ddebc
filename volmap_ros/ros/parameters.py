"""ROS parameters of the segmenter: declaring the vocabulary of :mod:`volmap_ros.config` on a node.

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

from typing import Any

from volmap_ros.config import (config_from_parameters, ConfigError, description,
                               parameter_defaults, plain_value, sensor_parameter_defaults,
                               VolMapConfig)

NODE_OPTIONS = {'automatically_declare_parameters_from_overrides': True}
"""Keyword arguments of the node for :func:`declare_config`: rclpy then declares every override
(params file, ``-p``) on creation, so that they can be listed through the public API and the
ones outside the vocabulary reported."""
RCLPY_PARAMETERS = ('use_sim_time', 'start_type_description_service')
"""Parameters that rclpy itself declares on every node."""


def declare_config(node: Any, defaults: VolMapConfig) -> tuple[VolMapConfig, list[str]]:
    """Declare every parameter of the vocabulary on ``node`` and build the config from them.

    ``node`` must have been created with :data:`NODE_OPTIONS`. Returns (config, unknown) where
    ``unknown`` lists the parameter overrides given to the node (params file, ``-p``) that are
    not part of the vocabulary: probably a typo, reported by the caller (and left undeclared).
    Raises ConfigError for an invalid or missing value.
    """
    from rcl_interfaces.msg import ParameterDescriptor

    # Overrides were declared on creation (NODE_OPTIONS), untyped and without descriptors; they
    # are declared again below with their descriptors, and keep their values.
    overrides = [name for name in node.list_parameters([], 0).names
                 if name not in RCLPY_PARAMETERS]
    for name in overrides:
        node.undeclare_parameter(name)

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
    unknown = sorted(name for name in overrides if name not in values)
    return config_from_parameters(values), unknown
