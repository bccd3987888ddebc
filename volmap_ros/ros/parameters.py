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

import re
from typing import Any, Mapping, Sequence

from volmap_ros.config import (config_from_parameters, ConfigError, description,
                               parameter_defaults, parse_parameter_value, plain_value,
                               sensor_parameter_defaults, VolMapConfig)
from volmap_ros.errors import clip_text

NODE_OPTIONS = {'automatically_declare_parameters_from_overrides': True}
"""Keyword arguments of the node for :func:`declare_config`: rclpy then declares every override
(params file, ``-p``) on creation, so that they can be listed through the public API and the
ones outside the vocabulary reported."""
RCLPY_PARAMETERS = ('use_sim_time', 'start_type_description_service')
SENSOR_NAME = re.compile(r'[A-Za-z][A-Za-z0-9_]*')
"""A sensor name: part of its parameter names (``sensors.<name>.topic``)."""
"""Parameters that rclpy itself declares on every node."""


def command_line_overrides(argv: Sequence[str], node_name: str) -> dict[str, str]:
    """``-p NAME:=VALUE`` (and ``--param``) of the ``--ros-args`` in ``argv`` -> {NAME: VALUE}
    text, for this node (``node_name:NAME:=VALUE``) or all nodes; later ones win."""
    overrides: dict[str, str] = {}
    in_ros_args = False
    items = list(argv)
    for index, item in enumerate(items):
        if item == '--ros-args':
            in_ros_args = True
        elif item == '--':
            in_ros_args = False
        elif in_ros_args and item in ('-p', '--param') and index + 1 < len(items):
            name, sep, value = items[index + 1].partition(':=')
            if not sep:
                continue
            target, colon, leaf = name.rpartition(':')
            if colon and target.lstrip('/') != node_name:
                continue
            overrides[leaf if colon else name] = value
    return overrides


def declare_config(node: Any, defaults: VolMapConfig,
                   command_overrides: Mapping[str, str] | None = None
                   ) -> tuple[VolMapConfig, list[str]]:
    """Declare every parameter of the vocabulary on ``node`` and build the config from them.

    ``node`` must have been created with :data:`NODE_OPTIONS`. Returns (config, unknown) where
    ``unknown`` lists the parameter overrides given to the node (params file, ``-p``) that are
    not part of the vocabulary: probably a typo, reported by the caller (and left undeclared).
    ``command_overrides`` are the command line's ``-p`` texts (:func:`command_line_overrides`):
    each is parsed and checked like a params-file value, so that a wrong type fails even where
    rcl quietly kept a params file's value of another type. Raises ConfigError for an invalid or
    missing value.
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
        raise ConfigError(f'sensors.names: expected a list of strings, got {clip_text(names)}')
    if len(set(names)) != len(names):
        raise ConfigError(f'sensors.names: duplicate names in {clip_text(names)}')
    for name in names:
        if not SENSOR_NAME.fullmatch(name):
            raise ConfigError(f'sensors.names: {clip_text(name)} is not a valid sensor name (a '
                              'letter, then letters, digits or _)')
    for name in names:
        for param, default in sensor_parameter_defaults(name, defaults).items():
            values[param] = declare(param, default)
    for param, default in base.items():
        if not param.startswith('sensors.'):
            values[param] = declare(param, default)
    unknown = sorted(name for name in overrides if name not in values)
    for name, text in (command_overrides or {}).items():
        if name in values:
            given = parse_parameter_value(name, text)
            if given != values[name]:
                values[name] = given  # the node kept another value: check what was asked
    return config_from_parameters(values), unknown
