"""The launch files and the RViz layout: parsed, and every executable, parameter, topic and file
they name checked against the package (entry points, the node's declared parameters, the topics
it subscribes to and advertises, the colcon-installed share folder).

Without ``ros2 launch`` (no launch wheels on the index; ros/test_launch_real.py launches them where
``../shared/ros2-cli`` provides it): the XML is read with ElementTree and the substitutions the
files use (``$(var)``, ``$(find-pkg-share)``, ``$(eval)`` with its modules) are resolved by
:func:`resolve`, which fails on any other.
"""

from __future__ import annotations

import importlib
import importlib.util
import os
from pathlib import Path
import re
from typing import Any
import xml.etree.ElementTree as ElementTree

import pytest
import yaml

from helpers import REPO
from volmap_ros.config import ConfigError, load_preset, parameter_defaults, preset_path
from volmap_ros.ros.launch_args import input_topics
from volmap_ros.sim.bag import BOXES_TOPIC

pytestmark = [pytest.mark.ros, pytest.mark.slow]

PACKAGE = 'volmap_ros'
LAUNCH_FILES = ('segmenter.launch.xml', 'replay_and_segment.launch.xml')
RVIZ_FILE = 'volmap.rviz'
EXTERNAL_EXECUTABLES = {('rviz2', 'rviz2')}
"""Executables of other packages the launch files may start (optional: ``rviz:=true``)."""
SEGMENTER_ARGS = {'rig', 'overrides', 'use_sim_time', 'weights', 'namespace', 's1_topic',
                  's2_topic', 's3_topic', 's4_topic', 's5_topic', 'velodyne_topic', 'dds_profile'}
ROS_PARAMETERS = {'use_sim_time'}
"""Parameters every rclpy node has besides its declared ones."""
_SIMPLE = re.compile(r'\$\((var|find-pkg-share) ([A-Za-z0-9_\-]+)\)')
_EVAL = re.compile(r"^\$\(eval '((?:[^'\\]|\\.)*)'(?: '([^']*)')?\)$", re.DOTALL)
"""``$(eval 'EXPRESSION')`` or ``$(eval 'EXPRESSION' 'MODULE, MODULE')``."""


def setup_kwargs() -> dict[str, Any]:
    """The keyword arguments ``setup.py`` passes to ``setuptools.setup``: tools/register_venv.py's
    reading of them (one reader for the registration and these checks)."""
    spec = importlib.util.spec_from_file_location('register_venv',
                                                  REPO / 'tools' / 'register_venv.py')
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.setup_kwargs(REPO)


def entry_points() -> set[str]:
    return {line.split('=')[0].strip()
            for line in setup_kwargs()['entry_points']['console_scripts']}


def resolve(text: str, args: dict[str, str], share: Path) -> str:
    """Resolve the launch substitutions of ``text`` with launch arguments ``args`` and the
    package's share folder ``share``."""
    def simple(match: re.Match) -> str:
        kind, name = match.groups()
        if kind == 'var':
            if name not in args:
                raise KeyError(f'$(var {name}): no such launch argument ({sorted(args)})')
            return args[name]
        if name != PACKAGE:
            raise KeyError(f'$(find-pkg-share {name}): only {PACKAGE} is checked here')
        return str(share)

    value = text
    while _SIMPLE.search(value):
        value = _SIMPLE.sub(simple, value)
    evaluated = _EVAL.match(value.strip())
    if evaluated:
        expression, modules = evaluated.groups()
        # as launch's PythonExpression: each module under its full name
        names = {module.__name__: module for module in (
            importlib.import_module(name.strip()) for name in (modules or '').split(',')
            if name.strip())}
        value = str(eval(expression.replace("\\'", "'"), {'__builtins__': {}}, names))
    if '$(' in value:
        raise ValueError(f'unresolved substitution in {text!r} -> {value!r}')
    return value


def launch_args(root: ElementTree.Element) -> dict[str, str | None]:
    """``<arg>`` declarations: name -> default (None: required)."""
    return {arg.get('name'): arg.get('default') for arg in root.findall('arg')}


def defaults(root: ElementTree.Element, overrides: dict[str, str] | None = None
             ) -> dict[str, str]:
    """Launch arguments with their defaults (required ones from ``overrides``), then the
    ``<let>`` values."""
    values = {name: value for name, value in launch_args(root).items() if value is not None}
    values.update(overrides or {})
    return values


def lets(root: ElementTree.Element, values: dict[str, str], share: Path) -> dict[str, str]:
    values = dict(values)
    for let in root.findall('let'):
        values[let.get('name')] = resolve(let.get('value'), values, share)
    return values


def parse(path: Path) -> ElementTree.Element:
    root = ElementTree.parse(path).getroot()
    assert root.tag == 'launch', f'{path}: root element {root.tag}'
    return root


@pytest.fixture(scope='module')
def installed_share(workspace: Path) -> Path:
    return workspace / 'install' / 'share' / PACKAGE


def test_files_are_in_data_files_and_installed(installed_share: Path) -> None:
    data_files = {dest: [Path(f).name for f in files]
                  for dest, files in setup_kwargs()['data_files']}
    assert sorted(data_files[f'share/{PACKAGE}/launch']) == sorted(LAUNCH_FILES)
    assert data_files[f'share/{PACKAGE}/rviz'] == [RVIZ_FILE]
    for name in LAUNCH_FILES:
        assert (installed_share / 'launch' / name).read_bytes() == (
            REPO / 'launch' / name).read_bytes()
    assert (installed_share / 'rviz' / RVIZ_FILE).is_file()


def test_executables_exist(workspace: Path) -> None:
    scripts = entry_points()
    for name in LAUNCH_FILES:
        for node in parse(REPO / 'launch' / name).iter('node'):
            pkg, executable = node.get('pkg'), node.get('exec')
            if (pkg, executable) in EXTERNAL_EXECUTABLES:
                continue
            assert pkg == PACKAGE, f'{name}: node of package {pkg}'
            assert executable in scripts, f'{name}: {executable} is not an entry point'
            path = workspace / 'install' / 'lib' / PACKAGE / executable
            assert path.is_file() and os.access(path, os.X_OK), path


def test_segmenter_launch_names_real_parameters_topics_and_files(
        installed_share: Path, tmp_path: Path) -> None:
    root = parse(REPO / 'launch' / 'segmenter.launch.xml')
    declared = launch_args(root)
    assert SEGMENTER_ARGS <= set(declared)
    assert all(value is not None for value in declared.values())  # nothing required
    (node,) = root.findall('node')
    assert node.get('name') == 'volmap_segmenter'
    cocoon, kitti = load_preset('cocoon'), load_preset('kitti')
    parameters = set(parameter_defaults(cocoon)) | ROS_PARAMETERS
    rig_file = tmp_path / 'my_rig.yaml'
    rig_file.write_text((REPO / 'config' / 'kitti.yaml').read_text())
    overrides = tmp_path / 'threads.yaml'
    overrides.write_text('/**:\n  ros__parameters:\n    model:\n      threads: 2\n')

    def params_files(args: dict[str, str]) -> list[str]:
        values = lets(root, defaults(root, args), installed_share)
        return [resolve(p.get('from'), values, installed_share)
                for p in node.findall('param') if p.get('from')]

    for rig in ('cocoon', 'kitti'):
        # the preset the package loads is the one colcon installs
        assert preset_path(rig).read_bytes() == (
            installed_share / 'config' / f'{rig}.yaml').read_bytes()
    for rig, expected in (('cocoon', preset_path('cocoon')), ('kitti', preset_path('kitti')),
                          (str(rig_file), rig_file)):
        # no overrides: the rig's file twice, which changes nothing
        assert params_files({'rig': rig}) == [str(expected)] * 2
        assert params_files({'rig': rig, 'overrides': str(overrides)}) == [str(expected),
                                                                           str(overrides)]
        document = yaml.safe_load(expected.read_text())
        assert set(document) == {'/**'}  # applies to the node whatever its name or namespace
    # a partial params file: the topics the node reads (the cocoon preset's where it sets none)
    partial = tmp_path / 'partial.yaml'
    partial.write_text('/**:\n  ros__parameters:\n    sensors:\n      names: [S1, S2, lidar]\n'
                       '      lidar:\n        topic: /roof/points\n')
    assert input_topics(str(partial)) == '/lidar/s1/points /lidar/s2/points /roof/points'
    assert input_topics('kitti') == '/velodyne_points'
    with pytest.raises(ConfigError, match=r"^rig 'cocon': neither a preset \(cocoon, kitti\)"):
        params_files({'rig': 'cocon'})
    with pytest.raises(ConfigError, match=r"^overrides '/no/such.yaml': no such file$"):
        params_files({'overrides': '/no/such.yaml'})
    for param in node.findall('param'):
        if param.get('name'):
            assert param.get('name') in parameters, param.get('name')
    values = lets(root, defaults(root), installed_share)
    weights = next(p for p in node.findall('param') if p.get('name') == 'model.weights')
    assert yaml.safe_load(resolve(weights.get('value'), values, installed_share)) == ''
    inputs = {s.topic for s in (*cocoon.sensors, *kitti.sensors)}
    remapped = {remap.get('from'): resolve(remap.get('to'), values, installed_share)
                for remap in node.findall('remap')}
    assert set(remapped) == inputs  # every sensor topic of both presets, nothing else
    assert all(source == target for source, target in remapped.items())  # defaults: as is
    advertised = {cocoon.output.topic, cocoon.output.colored_topic, '/diagnostics'}
    assert not set(remapped) & advertised
    profiles = {env.get('name'): Path(resolve(env.get('value'), values, installed_share))
                for env in root.findall('set_env')}
    expected_profile = installed_share / 'config' / 'fastdds_large_clouds.xml'
    assert profiles == {'FASTDDS_DEFAULT_PROFILES_FILE': expected_profile,
                        'FASTRTPS_DEFAULT_PROFILES_FILE': expected_profile}
    assert expected_profile.is_file()


def test_replay_launch_plays_into_the_segmenter(installed_share: Path) -> None:
    root = parse(REPO / 'launch' / 'replay_and_segment.launch.xml')
    assert launch_args(root)['bag'] is None  # required
    values = lets(root, defaults(root, {'bag': '/data/drive7'}), installed_share)
    (include,) = root.findall('include')
    target = Path(resolve(include.get('file'), values, installed_share))
    assert target == installed_share / 'launch' / 'segmenter.launch.xml' and target.is_file()
    target_args = launch_args(parse(target))
    passed = {arg.get('name'): resolve(arg.get('value'), values, installed_share)
              for arg in include.findall('arg')}
    assert set(passed) <= set(target_args) and passed['use_sim_time'] == 'true'
    nodes = {node.get('exec'): node for node in root.iter('node')}
    argv = resolve(nodes['replay'].get('args'), values, installed_share).split()
    assert argv[0] == '/data/drive7'
    for rig, extra in (('cocoon', ''), ('kitti', ''), ('kitti', '/volmap/recorder/points')):
        # the rig's input topics, /clock and the wait_topic, if any
        rig_values = lets(root, defaults(root, {'bag': '/data/drive7', 'rig': rig,
                                                'wait_topic': extra}), installed_share)
        rig_argv = resolve(nodes['replay'].get('args'), rig_values, installed_share).split()
        waits = rig_argv[rig_argv.index('--wait-topics') + 1:rig_argv.index('--linger')]
        expected = [*(sensor.topic for sensor in load_preset(rig).sensors), '/clock',
                    *extra.split()]
        assert sorted(waits) == sorted(expected), (rig, waits)
    rviz = resolve(nodes['rviz2'].get('args'), values, installed_share).split()
    assert rviz[0] == '-d' and Path(rviz[1]) == installed_share / 'rviz' / RVIZ_FILE
    assert nodes['rviz2'].get('if') == '$(var rviz)' and values['rviz'] == 'false'
    from volmap_ros.ros.replay import _parse_args
    options = _parse_args(argv)
    assert options.wait_for_subscribers == 30.0 and options.rate == 1.0


def test_rviz_layout_shows_the_package_topics() -> None:
    document = yaml.safe_load((REPO / 'rviz' / RVIZ_FILE).read_text())
    manager = document['Visualization Manager']
    cocoon = load_preset('cocoon')
    assert manager['Global Options']['Fixed Frame'] == cocoon.vehicle_frame
    displays = {d['Class']: d for d in manager['Displays']}
    grid = displays['rviz_default_plugins/Grid']
    assert grid['Reference Frame'] == cocoon.vehicle_frame
    cloud = displays['rviz_default_plugins/PointCloud2']
    assert cloud['Topic']['Value'] == cocoon.output.colored_topic
    assert cloud['Color Transformer'] == 'RGB8'
    assert displays['rviz_default_plugins/MarkerArray']['Topic']['Value'] == BOXES_TOPIC
