"""Rig, grid and node configuration: YAML sections -> dataclasses -> dotted ROS parameters.

One vocabulary serves all three. A shipped preset such as ``config/cocoon.yaml`` is a ROS 2
parameters file (``/**: ros__parameters: ...``); its nested sections are the dataclasses below,
and the dotted path of each leaf (``grid.cell_size``, ``sensors.S1.topic``) is the name of the
matching ROS parameter of the segmenter node.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
import math
import os
from pathlib import Path
import re
import sys
import typing
from typing import Any, Mapping, Sequence

import yaml

from volmap_ros.errors import clip_text, VolmapError

DEFAULT_CLASS_NAMES = ('background', 'car', 'van', 'truck', 'pedestrian', 'cyclist')
PRESETS = ('cocoon', 'kitti')
BACKENDS = ('auto', 'eager', 'onnxruntime', 'openvino', 'openvino-bf16')
PRECISIONS = ('auto', 'fp32', 'bf16', 'int8')
"""``model.precision``: applies to the OpenVINO engine (volmap_ros/precision.py); the
backend ``openvino-bf16`` is an alias of ``openvino`` with precision ``bf16``."""
ROS_PARAMETERS_KEY = 'ros__parameters'


class ConfigError(VolmapError, ValueError):
    """A configuration value is missing, of the wrong type or impossible; names the key."""


def param(default: Any = dataclasses.MISSING, description: str = '') -> Any:
    """A dataclass field that is a ROS parameter, with its one description.

    The description is the parameter's ROS descriptor text (:data:`DESCRIPTIONS`) and its line
    in the parameter table of docs/node.md (``tools/param_table.py`` writes it); without
    ``default`` the field is required.
    """
    return field(default=default, metadata={'description': description})


@dataclass(frozen=True)
class SensorConfig:
    """One LiDAR: how it is mounted, what it publishes and how it scans.

    The pose is the static extrinsic sensor -> vehicle: a point ``p_s`` in the sensor frame is
    ``R @ p_s + t`` in the vehicle frame, with ``R`` from roll, pitch, yaw (degrees, applied as
    Rz(yaw) @ Ry(pitch) @ Rx(roll), REP 103) and ``t`` = ``translation`` (metres).
    """

    name: str  # not a parameter of its own: the entry in sensors.names
    topic: str = param(description='PointCloud2 input topic')
    frame_id: str = param(
        description='expected header.frame_id; clouds of another frame are dropped')
    vertical_angles_deg: tuple[float, ...] = param(
        description='layer elevations, ascending (ring 0 lowest)')
    translation: tuple[float, ...] = param(
        (0.0, 0.0, 0.0), 'sensor -> vehicle translation [x, y, z], metres')
    rotation_rpy_deg: tuple[float, ...] = param(
        (0.0, 0.0, 0.0), 'sensor -> vehicle rotation [roll, pitch, yaw], degrees')
    # The scan pattern below is what the simulator casts; the pipeline reads only the layers.
    horizontal_fov_deg: float = param(360.0, 'horizontal field of view (simulator)')
    horizontal_resolution_deg: float = param(0.25, 'azimuth step (simulator)')
    min_range: float = param(0.3, 'metres (simulator)')
    max_range: float = param(80.0, 'metres (simulator)')
    range_noise_std: float = param(0.02, 'metres (simulator)')
    dropout: float = param(0.0, 'fraction of lost returns (simulator)')
    stamp_offset: float = param(0.0, 's; header stamp offset of this sensor (simulator)')
    range_limit: float = param(
        250.0, 'm; points farther than this from the sensor are dropped and counted (far_points)'
        ' like NaN points: a finite float up to 3.4e38 is no LiDAR return')

    @property
    def layers(self) -> int:
        """Number of layers (rings); ring 0 is the lowest vertical angle."""
        return len(self.vertical_angles_deg)


@dataclass(frozen=True)
class GridConfig:
    """The bird's-eye-view region of interest in the vehicle frame and its cells.

    Rows (H) run along x from ``x_min``, columns (W) along y from ``y_min``. Points whose azimuth
    ``atan2(y, x)`` is outside +-``azimuth_fov_deg`` / 2 are outside the ROI (KITTI's front view).
    """

    x_min: float = param(-30.0, 'ROI start along x, metres (vehicle frame)')
    x_max: float = param(30.0, 'ROI end along x, metres')
    y_min: float = param(-20.0, 'ROI start along y, metres')
    y_max: float = param(20.0, 'ROI end along y, metres')
    cell_size: float = param(0.4, 'cell edge, metres (must divide the ROI)')
    channels: int = param(4, 'volume channels C (layers are binned into them)')
    azimuth_fov_deg: float = param(360.0, 'points outside +-fov/2 around +x are outside the ROI')
    intensity_max: float = param(1.0, 'intensity that maps to 1.0 in the volume')

    @property
    def rows(self) -> int:
        """H: number of cells along x."""
        return int(round((self.x_max - self.x_min) / self.cell_size))

    @property
    def cols(self) -> int:
        """W: number of cells along y."""
        return int(round((self.y_max - self.y_min) / self.cell_size))

    @property
    def shape(self) -> tuple[int, int, int]:
        """(C, H, W) of the volume tensor."""
        return (self.channels, self.rows, self.cols)


@dataclass(frozen=True)
class ModelConfig:
    """Which network and weights the pipeline runs, and how.

    The network's shape (widths, classes) comes from the checkpoint itself. ``backend`` is one
    of BACKENDS (``auto`` picks the fastest available, see ``volmap bench``; ``eager`` always
    works), ``precision`` one of PRECISIONS (:mod:`volmap_ros.precision`); the rig check
    compares cell size, ROI and channels.
    """

    preset: str = param('cocoon',
                        'preset whose shipped weights are used when model.weights is empty')
    weights: str = param('', 'checkpoint path; empty: the weights shipped in the package')
    threads: int = param(0, 'inference threads (PyTorch, ONNX Runtime, OpenVINO); 0: all cores')
    backend: str = param(
        'auto', 'inference engine: auto | eager | onnxruntime | openvino | openvino-bf16')
    precision: str = param(
        'auto', 'OpenVINO precision: auto (fastest within the tolerance of fp32 on the check '
        'frames) | fp32 | bf16 | int8')
    check_rig: bool = param(
        True, 'refuse weights trained on another grid (false: run them anyway)')
    # The network paints a whole 0.4 m cell with one class, so without the filter the road
    # under a car's edge is car. The local ground: the lowest point within GROUND_WINDOW_M.
    ground_filter: float = param(0.0, 'm; labelled points lower than this above the local ground '
                                 'become background (0: off)')
    # Weights with a point head always run it; true refuses weights without one.
    point_head: bool = param(False, 'require a point head (labels per point, not per cell) in '
                             'the weights; weights with one run it either way')


@dataclass(frozen=True)
class SyncConfig:
    """Grouping of the sensor clouds into one cycle (seconds, on the node's clock)."""

    tolerance: float = param(0.04, "s; clouds within this of a group's first cloud are one cycle")
    timeout: float = param(
        0.06, 's on the node clock; run with the clouds that came this long after the first')
    max_age: float = param(1.0, 's; clouds older than this behind the newest are dropped')


@dataclass(frozen=True)
class OutputConfig:
    """Published topics: labelled cloud, its colourised copy and the diagnostics."""

    topic: str = param('/volmap/labels', 'labelled PointCloud2')
    colored_topic: str = param(
        '/volmap/labels_rgb', 'colourised copy (rgb field), computed only while subscribed')
    slow_cycle_ms: float = param(50.0, 'diagnostics WARN above this latency')
    log_period: float = param(5.0, 's between throttled status logs')


@dataclass(frozen=True)
class QosConfig:
    """Input QoS: ``sensor_data`` (best effort, volatile) or ``reliable``; history depth."""

    profile: str = param('sensor_data', 'input QoS: sensor_data (best effort) | reliable')
    depth: int = param(5, 'input history depth')


KERNELS = ('auto', 'numba', 'numpy')
"""Values of ``pipeline.kernels``."""


@dataclass(frozen=True)
class PipelineConfig:
    """How the point stages run (decode, volume, back-projection, ground filter, output).

    The numba kernels (volmap_ros/kernels.py) give the same bytes as the numpy stages, which
    stay the reference; ``numba`` when numba does not import falls back to numpy with a
    warning.
    """

    kernels: str = param('auto', 'point stages: auto (numba if installed) | numba | numpy')


@dataclass(frozen=True)
class VolMapConfig:
    """Everything the pipeline and the segmenter node need."""

    sensors: tuple[SensorConfig, ...] = param(
        description="the rig's sensors, in order (the output sensor field indexes it)")
    vehicle_frame: str = param(
        'base_link', 'frame of the output cloud and of the extrinsics (REP 103)')
    class_names: tuple[str, ...] = param(
        DEFAULT_CLASS_NAMES, 'label i of the output is class_names[i]; 255 = outside the ROI')
    grid: GridConfig = field(default_factory=GridConfig)
    model: ModelConfig = field(default_factory=ModelConfig)
    sync: SyncConfig = field(default_factory=SyncConfig)
    output: OutputConfig = field(default_factory=OutputConfig)
    qos: QosConfig = field(default_factory=QosConfig)
    pipeline: PipelineConfig = field(default_factory=PipelineConfig)

    @property
    def sensor_names(self) -> tuple[str, ...]:
        return tuple(s.name for s in self.sensors)

    def sensor(self, name: str) -> SensorConfig:
        for sensor in self.sensors:
            if sensor.name == name:
                return sensor
        raise ConfigError(f'no sensor named {name!r}; the rig has {list(self.sensor_names)}')

    def with_sensors(self, names: typing.Sequence[str]) -> 'VolMapConfig':
        """The same rig with only the named sensors (the sensor ablation)."""
        return dataclasses.replace(self, sensors=tuple(self.sensor(n) for n in names))


SECTIONS = {'grid': GridConfig, 'model': ModelConfig, 'sync': SyncConfig,
            'output': OutputConfig, 'qos': QosConfig, 'pipeline': PipelineConfig}
"""The config's sections: ``<section>.<field>`` parameters, in the order of the presets."""


# --------------------------------------------------------------------------- parsing

def _coerce(value: Any, annotation: Any, key: str) -> Any:
    """Check and convert one YAML leaf to the dataclass field's type."""
    origin = typing.get_origin(annotation)
    if origin is tuple:
        (item_type, *_rest) = typing.get_args(annotation)
        if not isinstance(value, (list, tuple)):
            raise ConfigError(f'{key}: expected a list, got {type(value).__name__} {value!r}')
        return tuple(_coerce(v, item_type, f'{key}[{i}]') for i, v in enumerate(value))
    if annotation is bool:
        if not isinstance(value, bool):
            raise ConfigError(f'{key}: expected true or false, got {type(value).__name__} '
                              f'{value!r}')
        return value
    if annotation is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f'{key}: expected a number, got {type(value).__name__} {value!r}')
        if not math.isfinite(value):
            raise ConfigError(f'{key}: expected a finite number, got {value!r}')
        return float(value)
    if annotation is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f'{key}: expected an integer, got {type(value).__name__} {value!r}')
        return value
    if annotation is str:
        if not isinstance(value, str):
            raise ConfigError(f'{key}: expected a string, got {type(value).__name__} {value!r}')
        return value
    raise TypeError(f'unsupported annotation {annotation!r} for {key}')


def _build(cls: type, data: Mapping[str, Any], prefix: str, extra: Mapping[str, Any] = ()):
    """Make dataclass ``cls`` from ``data``; unknown keys and missing fields name the key."""
    if not isinstance(data, Mapping):
        raise ConfigError(f'{prefix.rstrip(".")}: expected a section (mapping), got {data!r}')
    hints = typing.get_type_hints(cls)
    names = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(data) - names)
    if unknown:
        raise ConfigError(f'unknown key {prefix}{unknown[0]}; allowed: {sorted(names)}')
    kwargs = dict(extra)
    for f in dataclasses.fields(cls):
        if f.name in kwargs:
            continue
        key = prefix + f.name
        if f.name in data:
            kwargs[f.name] = _coerce(data[f.name], hints[f.name], key)
        elif f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
            raise ConfigError(f'missing key {key}')
    return cls(**kwargs)


MAX_GRID_CELLS = 1 << 22
"""At most this many cells H * W (4 M: a 0.05 m grid over 100 m x 100 m)."""
_NAME = re.compile(r'[A-Za-z][A-Za-z0-9_]*')
_TOPIC_TOKEN = re.compile(r'[A-Za-z_][A-Za-z0-9_]*')


def check_topic_name(key: str, topic: str) -> None:
    """ConfigError unless ``topic`` is a valid ROS 2 topic name (rcl's rules, without
    substitutions): tokens of letters, digits and underscores not starting with a digit,
    separated by single slashes, an optional leading ``/`` or ``~/``, no trailing slash."""
    if topic.startswith('~/'):
        body = topic[2:]
    else:
        body = topic[1:] if topic.startswith('/') else topic
    tokens = body.split('/')
    if not body or not all(_TOPIC_TOKEN.fullmatch(token) for token in tokens):
        raise ConfigError(f'{key}: {clip_text(topic)} is not a valid ROS topic name (tokens '
                          'of letters, digits and _ not starting with a digit, separated by /)')


def _bounded(key: str, value: float, low: float, high: float, *, low_open: bool = False,
             unit: str = '') -> None:
    """ConfigError naming ``key`` unless ``low <= value <= high`` (``low < value`` if
    ``low_open``)."""
    if (value <= low if low_open else value < low) or value > high:
        bracket = '(' if low_open else '['
        raise ConfigError(f'{key}: must be in {bracket}{low:g}, {high:g}]{unit}, got {value!r}')


def _validate_sensor(s: SensorConfig, key: str) -> None:
    if not _NAME.fullmatch(s.name):
        raise ConfigError(f'sensors.names: {clip_text(s.name)} is not a valid sensor name '
                          '(a letter, then letters, digits or _; it is part of parameter names)')
    check_topic_name(f'{key}.topic', s.topic)
    for index, angle in enumerate(s.vertical_angles_deg):
        _bounded(f'{key}.vertical_angles_deg[{index}]', angle, -90.0, 90.0, unit=' degrees')
    for index, value in enumerate(s.translation):
        _bounded(f'{key}.translation[{index}]', value, -1000.0, 1000.0, unit=' m')
    for index, value in enumerate(s.rotation_rpy_deg):
        _bounded(f'{key}.rotation_rpy_deg[{index}]', value, -360.0, 360.0, unit=' degrees')
    _bounded(f'{key}.horizontal_resolution_deg', s.horizontal_resolution_deg, 0.001, 360.0)
    _bounded(f'{key}.max_range', s.max_range, 0.0, 10000.0, low_open=True, unit=' m')
    _bounded(f'{key}.range_noise_std', s.range_noise_std, 0.0, 10.0, unit=' m')
    _bounded(f'{key}.stamp_offset', s.stamp_offset, -1.0, 1.0, unit=' s')
    _bounded(f'{key}.range_limit', s.range_limit, 0.0, 100000.0, low_open=True, unit=' m')
    if s.layers > 1024:
        raise ConfigError(f'{key}.vertical_angles_deg: at most 1024 layers, got {s.layers}')
    if s.layers == 0:
        raise ConfigError(f'{key}.vertical_angles_deg: needs at least one layer')
    if list(s.vertical_angles_deg) != sorted(s.vertical_angles_deg):
        raise ConfigError(f'{key}.vertical_angles_deg: must be ascending (ring 0 lowest)')
    if len(s.translation) != 3:
        raise ConfigError(f'{key}.translation: expected 3 values [x, y, z], got {s.translation}')
    if len(s.rotation_rpy_deg) != 3:
        raise ConfigError(f'{key}.rotation_rpy_deg: expected 3 values, got {s.rotation_rpy_deg}')
    if not 0.0 < s.horizontal_fov_deg <= 360.0:
        raise ConfigError(f'{key}.horizontal_fov_deg: must be in (0, 360], got '
                          f'{s.horizontal_fov_deg}')
    if s.horizontal_resolution_deg <= 0.0:
        raise ConfigError(f'{key}.horizontal_resolution_deg: must be > 0')
    if not 0.0 <= s.min_range < s.max_range:
        raise ConfigError(f'{key}: need 0 <= min_range < max_range, got {s.min_range}, '
                          f'{s.max_range}')
    if s.range_noise_std < 0.0:
        raise ConfigError(f'{key}.range_noise_std: must be >= 0')
    if not 0.0 <= s.dropout < 1.0:
        raise ConfigError(f'{key}.dropout: must be in [0, 1), got {s.dropout}')
    for attr in ('topic', 'frame_id'):
        if not getattr(s, attr):
            raise ConfigError(f'{key}.{attr}: must not be empty')


def _validate(config: VolMapConfig) -> None:
    g = config.grid
    if g.cell_size <= 0.0:
        raise ConfigError(f'grid.cell_size: must be > 0, got {g.cell_size}')
    if g.x_max <= g.x_min:
        raise ConfigError(f'grid.x_max ({g.x_max}) must be greater than grid.x_min ({g.x_min})')
    if g.y_max <= g.y_min:
        raise ConfigError(f'grid.y_max ({g.y_max}) must be greater than grid.y_min ({g.y_min})')
    for axis, extent in (('x', g.x_max - g.x_min), ('y', g.y_max - g.y_min)):
        cells = extent / g.cell_size
        if abs(cells - round(cells)) > 1e-6 or round(cells) < 1:
            raise ConfigError(f'grid.cell_size ({g.cell_size}) must divide the {axis} extent '
                              f'({extent} m) into whole cells')
    if g.rows * g.cols > MAX_GRID_CELLS:
        raise ConfigError(f'grid.cell_size ({g.cell_size}) gives {g.rows} x {g.cols} cells, more '
                          f'than {MAX_GRID_CELLS}')
    if not 1 <= g.channels <= 64:
        raise ConfigError(f'grid.channels: must be in [1, 64], got {g.channels}')
    if not 0.0 < g.azimuth_fov_deg <= 360.0:
        raise ConfigError(f'grid.azimuth_fov_deg: must be in (0, 360], got {g.azimuth_fov_deg}')
    if g.intensity_max <= 0.0:
        raise ConfigError(f'grid.intensity_max: must be > 0, got {g.intensity_max}')
    if len(config.class_names) < 2:
        raise ConfigError('class_names: need background plus at least one class')
    if len(set(config.class_names)) != len(config.class_names):
        raise ConfigError(f'class_names: duplicate names in {list(config.class_names)}')
    if len(config.class_names) > 255:
        raise ConfigError('class_names: at most 255 classes (label is uint8, 255 = unlabelled)')
    if not config.sensors:
        raise ConfigError('sensors.names: the rig needs at least one sensor')
    if len(config.sensors) > 255:
        raise ConfigError('sensors.names: at most 255 sensors (sensor index is uint8)')
    if config.model.preset not in PRESETS:
        raise ConfigError(f'model.preset: must be one of {PRESETS}, got {config.model.preset!r}')
    if config.model.backend not in BACKENDS:
        raise ConfigError(f'model.backend: must be one of {", ".join(BACKENDS)}, got '
                          f'{config.model.backend!r}')
    if config.model.precision not in PRECISIONS:
        raise ConfigError(f'model.precision: must be one of {", ".join(PRECISIONS)}, got '
                          f'{config.model.precision!r}')
    if not 0.0 <= config.model.ground_filter <= 5.0:
        raise ConfigError(f'model.ground_filter: must be in [0, 5] m (0 = off), got '
                          f'{config.model.ground_filter}')
    if not 0 <= config.model.threads <= 1024:
        raise ConfigError(f'model.threads: must be in [0, 1024] (0 = all cores), got '
                          f'{config.model.threads}')
    s = config.sync
    _bounded('sync.max_age', s.max_age, 0.0, 60.0, low_open=True, unit=' s')
    _bounded('sync.tolerance', s.tolerance, 0.0, min(1.0, s.max_age), low_open=True,
             unit=' s (and <= sync.max_age)')
    _bounded('sync.timeout', s.timeout, 0.0, min(10.0, s.max_age), low_open=True,
             unit=' s (and <= sync.max_age)')
    o = config.output
    check_topic_name('output.topic', o.topic)
    check_topic_name('output.colored_topic', o.colored_topic)
    if o.topic == o.colored_topic:
        raise ConfigError(f'output.colored_topic: must differ from output.topic ({o.topic})')
    _bounded('output.slow_cycle_ms', o.slow_cycle_ms, 0.0, 60000.0, low_open=True, unit=' ms')
    _bounded('output.log_period', o.log_period, 0.0, 3600.0, low_open=True, unit=' s')
    if not config.vehicle_frame:
        raise ConfigError('vehicle_frame: must not be empty')
    if config.qos.profile not in ('sensor_data', 'reliable'):
        raise ConfigError(f'qos.profile: must be sensor_data or reliable, got '
                          f'{config.qos.profile!r}')
    if not 1 <= config.qos.depth <= 1000:
        raise ConfigError(f'qos.depth: must be in [1, 1000], got {config.qos.depth}')
    if config.pipeline.kernels not in KERNELS:
        raise ConfigError(f'pipeline.kernels: must be one of {" | ".join(KERNELS)}, got '
                          f'{config.pipeline.kernels!r}')
    topics = [sensor.topic for sensor in config.sensors]
    if len(set(topics)) != len(topics):
        raise ConfigError(f'sensors: two sensors share a topic in {topics}')
    inputs = {_absolute_topic(sensor.topic): sensor.name for sensor in config.sensors}
    for key in ('output.topic', 'output.colored_topic'):
        topic = getattr(o, key.split('.')[1])
        name = inputs.get(_absolute_topic(topic))
        if name is not None:
            raise ConfigError(f'{key}: {topic} is the input of sensor {name} '
                              f'(sensors.{name}.topic): the node would publish onto its own '
                              'input')
    for sensor in config.sensors:
        _validate_sensor(sensor, f'sensors.{sensor.name}')


def _absolute_topic(topic: str) -> str:
    """A topic name as it resolves in the root namespace (``points`` is ``/points``)."""
    return topic if topic.startswith(('/', '~')) else f'/{topic}'


def config_from_dict(data: Mapping[str, Any]) -> VolMapConfig:
    """Build and validate a config from the nested ``ros__parameters`` mapping."""
    if not isinstance(data, Mapping):
        raise ConfigError(f'expected a mapping of sections, got {type(data).__name__}')
    sensors_section = data.get('sensors')
    if sensors_section is None:
        raise ConfigError('missing key sensors')
    if not isinstance(sensors_section, Mapping):
        raise ConfigError('sensors: expected a section with names and one section per sensor')
    if 'names' not in sensors_section:
        raise ConfigError('missing key sensors.names')
    names = _coerce(sensors_section['names'], tuple[str, ...], 'sensors.names')
    if len(set(names)) != len(names):
        raise ConfigError(f'sensors.names: duplicate names in {list(names)}')
    unknown = sorted(set(sensors_section) - set(names) - {'names'})
    if unknown:
        raise ConfigError(f'sensors.{unknown[0]}: section for a sensor not in sensors.names')
    sensors = []
    for name in names:
        if name not in sensors_section:
            raise ConfigError(f'missing key sensors.{name} (listed in sensors.names)')
        sensors.append(_build(SensorConfig, sensors_section[name], f'sensors.{name}.',
                              extra={'name': name}))
    kwargs: dict[str, Any] = {'sensors': tuple(sensors)}
    for key, value in data.items():
        if key == 'sensors':
            continue
        if key in SECTIONS:
            kwargs[key] = _build(SECTIONS[key], value, f'{key}.')
        elif key == 'vehicle_frame':
            kwargs[key] = _coerce(value, str, key)
        elif key == 'class_names':
            kwargs[key] = _coerce(value, tuple[str, ...], key)
        else:
            raise ConfigError(f'unknown key {key}; allowed: class_names, vehicle_frame, '
                              f'sensors, {", ".join(SECTIONS)}')
    config = VolMapConfig(**kwargs)
    _validate(config)
    return config


def parameters_section(document: Any, source: str = '<yaml>') -> Mapping[str, Any]:
    """The ``ros__parameters`` mapping of a ROS 2 parameters file (or the document itself)."""
    if not isinstance(document, Mapping):
        raise ConfigError(f'{source}: expected a YAML mapping at the top level')
    if ROS_PARAMETERS_KEY in document:
        return document[ROS_PARAMETERS_KEY]
    if len(document) == 1:
        (node_section,) = document.values()
        if isinstance(node_section, Mapping) and ROS_PARAMETERS_KEY in node_section:
            return node_section[ROS_PARAMETERS_KEY]
    return document


def parse_yaml(text: str, source: str) -> Any:
    """``yaml.safe_load(text)``, every way it can fail as one ConfigError naming ``source``:
    bad syntax, a value PyYAML cannot build (the date 2020-13-45), nesting deeper than Python's
    recursion limit (PyYAML composes recursively: ~300 levels)."""
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ConfigError(f'{source}: not valid YAML: {" ".join(str(exc).split())}') from None
    except RecursionError:
        raise ConfigError(f'{source}: not valid YAML: nested too deeply') from None
    except (ValueError, TypeError, OverflowError) as exc:
        raise ConfigError(f'{source}: not valid YAML: a value cannot be read: '
                          f'{clip_text(str(exc))}') from None


def load_config(path: str | os.PathLike) -> VolMapConfig:
    """Load a rig YAML (a ROS 2 parameters file or the bare sections)."""
    path = Path(path)
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise ConfigError(f'config file not found: {path}') from None
    document = parse_yaml(text, str(path))
    try:
        return config_from_dict(parameters_section(document, str(path)))
    except ConfigError as exc:
        raise ConfigError(f'{path}: {exc}') from None


def config_dir() -> Path:
    """The folder of the shipped presets.

    The source tree's ``config/`` when running from a checkout, else the installed
    ``share/volmap_ros/config`` found through the ament index or beside the Python prefix.
    """
    source_tree = Path(__file__).resolve().parent.parent / 'config'
    if (source_tree / 'cocoon.yaml').exists():
        return source_tree
    candidates = [Path(sys.prefix) / 'share' / 'volmap_ros' / 'config']
    try:
        from ament_index_python.packages import get_package_share_directory
        candidates.insert(0, Path(get_package_share_directory('volmap_ros')) / 'config')
    except (ImportError, LookupError, ValueError):
        pass
    for candidate in candidates:
        if (candidate / 'cocoon.yaml').exists():
            return candidate
    raise ConfigError(f'shipped presets not found; looked in {source_tree} and '
                      f'{[str(c) for c in candidates]}')


def preset_path(name: str) -> Path:
    """Path of a shipped preset (``cocoon`` or ``kitti``), or ``name`` itself if it is a file."""
    if name in PRESETS:
        return config_dir() / f'{name}.yaml'
    return Path(name)


def load_preset(name: str = 'cocoon') -> VolMapConfig:
    """Load a shipped preset by name (``cocoon``, ``kitti``) or a YAML path; a name that is
    neither is a ConfigError that lists the presets."""
    path = preset_path(name)
    if name not in PRESETS and not path.exists():
        raise ConfigError(f'config file not found: {name}; the presets are '
                          f'{", ".join(PRESETS)}')
    return load_config(path)


# --------------------------------------------------------------------------- ROS parameters

def config_to_dict(config: VolMapConfig) -> dict[str, Any]:
    """The nested ``ros__parameters`` mapping of ``config`` (lists for tuples)."""

    def plain(value: Any) -> Any:
        return list(value) if isinstance(value, tuple) else value

    def section(obj: Any, skip: tuple[str, ...] = ()) -> dict[str, Any]:
        return {f.name: plain(getattr(obj, f.name)) for f in dataclasses.fields(obj)
                if f.name not in skip}

    sensors: dict[str, Any] = {'names': list(config.sensor_names)}
    for sensor in config.sensors:
        sensors[sensor.name] = section(sensor, skip=('name',))
    return {
        'vehicle_frame': config.vehicle_frame,
        'class_names': list(config.class_names),
        'grid': section(config.grid),
        'model': section(config.model),
        'sync': section(config.sync),
        'output': section(config.output),
        'qos': section(config.qos),
        'pipeline': section(config.pipeline),
        'sensors': sensors,
    }


def flatten(nested: Mapping[str, Any], prefix: str = '') -> dict[str, Any]:
    """``{'grid': {'cell_size': 0.4}}`` -> ``{'grid.cell_size': 0.4}`` (ROS parameter names)."""
    flat: dict[str, Any] = {}
    for key, value in nested.items():
        if isinstance(value, Mapping):
            flat.update(flatten(value, f'{prefix}{key}.'))
        else:
            flat[f'{prefix}{key}'] = value
    return flat


def unflatten(flat: Mapping[str, Any]) -> dict[str, Any]:
    """Inverse of :func:`flatten`."""
    nested: dict[str, Any] = {}
    for name, value in flat.items():
        *parents, leaf = name.split('.')
        node = nested
        for part in parents:
            node = node.setdefault(part, {})
            if not isinstance(node, dict):
                raise ConfigError(f'parameter {name}: {part} is both a value and a section')
        node[leaf] = value
    return nested


def sensor_field_defaults() -> dict[str, Any]:
    """Default of every optional per-sensor field (for declaring ROS parameters)."""
    return {f.name: (list(f.default) if isinstance(f.default, tuple) else f.default)
            for f in dataclasses.fields(SensorConfig)
            if f.default is not dataclasses.MISSING}


SENSOR_FIELDS = tuple(f.name for f in dataclasses.fields(SensorConfig) if f.name != 'name')
"""Per-sensor parameter leaves, in declaration order (``sensors.<name>.<field>``)."""


def parameter_fields() -> dict[str, dataclasses.Field]:
    """Every parameter's dataclass field by name: ``vehicle_frame``, ``grid.cell_size``, ...,
    ``sensors.names`` (the ``sensors`` field), and the per-sensor fields by their leaf
    (``topic``: ``sensors.<name>.topic`` for every sensor)."""
    top = {f.name: f for f in dataclasses.fields(VolMapConfig)}
    fields = {name: top[name] for name in ('vehicle_frame', 'class_names')}
    for section, cls in SECTIONS.items():
        fields.update((f'{section}.{f.name}', f) for f in dataclasses.fields(cls))
    fields['sensors.names'] = top['sensors']
    fields.update((f.name, f) for f in dataclasses.fields(SensorConfig) if f.name in SENSOR_FIELDS)
    return fields


DESCRIPTIONS = {name: f.metadata['description'] for name, f in parameter_fields().items()}
"""Dotted parameter name (per-sensor fields by their leaf) -> description, from the fields."""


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


def apply_overrides(config: VolMapConfig, assignments: Sequence[str]) -> VolMapConfig:
    """Apply ``NAME:=VALUE`` (or ``NAME=VALUE``) parameter overrides, values parsed as YAML.

    The offline tools' ``-p``, with the node's names and checks; ConfigError names the bad one.
    """
    values = parameter_defaults(config)
    for assignment in assignments:
        name, sep, text = assignment.partition(':=')
        if not sep:
            name, sep, text = assignment.partition('=')
        if not sep or not name:
            raise ConfigError(f'-p {assignment!r}: expected NAME:=VALUE')
        if name not in values:
            raise ConfigError(f'-p {name}: not a parameter; see docs/node.md, Parameters')
        values[name] = parse_parameter_value(name, text)
    return config_from_parameters(values)


def parse_parameter_value(name: str, text: str) -> Any:
    """The value of ``-p NAME:=TEXT`` as ROS parses it: YAML, with ``1e9`` a number (as rcl's
    parser has it, unlike PyYAML's YAML 1.1). ConfigError if ``text`` is not YAML."""
    try:
        value = parse_yaml(text, f'-p {name}')
    except ConfigError:
        raise ConfigError(f'-p {name}: {clip_text(text)} is not a YAML value') from None
    if isinstance(value, str) and value.strip().lower().lstrip('+-') not in ('nan', 'inf'):
        try:
            return float(value)
        except ValueError:
            return value
    return value
