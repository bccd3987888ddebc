"""What the launch files compute from their arguments, called from their ``$(eval)``.

``ros2 launch`` turns an exception raised here into one line
(``Caught exception in launch ...: rig 'cocon': ...``) and a non-zero exit, so that a bad
``rig`` stops the launch instead of launch_ros dropping the file with a warning and the node
running on the cocoon defaults. Imported in the launch process: no rclpy, nothing heavy.

    $(eval 'volmap_ros.ros.launch_args.rig_file(\\'$(var rig)\\')'
           'volmap_ros, volmap_ros.ros.launch_args')
"""

from __future__ import annotations

from pathlib import Path

import yaml

from volmap_ros.config import (ConfigError, flatten, load_preset, parameters_section, preset_path,
                               PRESETS, sensor_parameter_defaults)


def rig_path(rig: str) -> Path:
    """The params file of ``rig``: a shipped preset (``cocoon``, ``kitti``) or an existing file.

    Raises ConfigError naming the presets when ``rig`` is neither.
    """
    path = preset_path(rig)
    if not path.is_file():
        raise ConfigError(f'rig {rig!r}: neither a preset ({", ".join(PRESETS)}) nor a params '
                          f'file (no such file: {path.absolute()})')
    return path


def rig_file(rig: str) -> str:
    """:func:`rig_path` as the string a ``<param from=...>`` takes."""
    return str(rig_path(rig))


def input_topics(rig: str) -> str:
    """The topics the segmenter subscribes to under ``rig``, space-separated.

    As the node reads its parameters: ``sensors.names`` and each sensor's ``topic`` from the
    rig's file, the cocoon preset's where the file sets none (a params file may be partial).
    """
    path = rig_path(rig)
    try:
        document = yaml.safe_load(path.read_text())
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as error:
        raise ConfigError(f'rig {rig!r}: {path} cannot be read as YAML ({error})') from None
    values = flatten(parameters_section(document, str(path)))
    defaults = load_preset('cocoon')
    names = values.get('sensors.names', list(defaults.sensor_names))
    topics = []
    for name in names:
        key = f'sensors.{name}.topic'
        topic = values.get(key, sensor_parameter_defaults(name, defaults)[key])
        if topic is None:
            raise ConfigError(f'rig {rig!r}: {path} sets no {key}')
        topics.append(str(topic))
    return ' '.join(topics)


def overrides_file(overrides: str, rig_params: str) -> str:
    """The ``overrides`` params file, or ``rig_params`` (loading it again changes nothing)
    where ``overrides`` is empty; ConfigError if ``overrides`` names no file."""
    if not overrides:
        return rig_params
    if not Path(overrides).is_file():
        raise ConfigError(f'overrides {overrides!r}: no such file')
    return overrides
