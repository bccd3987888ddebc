"""The tree tells the architecture: what each folder may import, and no folder-level cycle.

Layers, lowest first (docs/architecture.md): the core modules at the top of ``volmap_ros/``
(numpy and torch, no ROS), ``peers/`` (the peer networks) beside ``sim/`` (the simulator), then
``data/`` (frame sources), ``learning/``
(training and evaluation), then ``cli/`` (the ``volmap`` command) and ``ros/`` (the rclpy nodes).
A module may import its own layer and the layers below it, never above; only ``ros/`` imports
rclpy or ROS message packages.
"""

from __future__ import annotations

import ast
from pathlib import Path

from helpers import REPO

PACKAGE = REPO / 'volmap_ros'
LAYERS = {'core': 0, 'peers': 1, 'sim': 1, 'data': 2, 'learning': 3, 'cli': 4, 'ros': 4}
ROS_ONLY = ('rclpy',)
"""What only the nodes import. Message classes (sensor_msgs, std_msgs: plain Python types) may
be built anywhere, e.g. by the codec's ``rclpy_cloud``; spinning, parameters and QoS may not."""


def folder_of(path: Path) -> str:
    """'core' for volmap_ros/*.py, else the first sub-folder's name."""
    parts = path.relative_to(PACKAGE).parts
    return 'core' if len(parts) == 1 else parts[0]


def imports(path: Path) -> list[str]:
    """Every module a file imports, at any depth (function-local imports included)."""
    names = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names += [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.append(node.module)
    return names


def package_folder(module: str) -> str | None:
    """The folder of a ``volmap_ros.*`` module name, None for other packages."""
    parts = module.split('.')
    if parts[0] != 'volmap_ros':
        return None
    if len(parts) == 1:
        return 'core'
    target = PACKAGE.joinpath(*parts[1:])
    if target.is_dir() and parts[1] in LAYERS:
        return parts[1]
    return 'core' if len(parts) == 2 and parts[1] not in LAYERS else parts[1]


def sources() -> list[Path]:
    return sorted(p for p in PACKAGE.rglob('*.py') if '__pycache__' not in p.parts)


def test_only_ros_nodes_import_rclpy() -> None:
    offenders = []
    for path in sources():
        if folder_of(path) == 'ros':
            continue
        for module in imports(path):
            top = module.split('.')[0]
            if top in ROS_ONLY:
                offenders.append(f'{path.relative_to(REPO)} imports {module}')
    assert not offenders, '\n'.join(offenders)


def test_folders_import_only_their_own_layer_and_below() -> None:
    offenders = []
    edges: set[tuple[str, str]] = set()
    for path in sources():
        mine = folder_of(path)
        for module in imports(path):
            theirs = package_folder(module)
            if theirs is None or theirs == mine:
                continue
            edges.add((mine, theirs))
            if LAYERS[theirs] >= LAYERS[mine]:
                offenders.append(f'{path.relative_to(REPO)} ({mine}) imports {module} ({theirs})')
    assert not offenders, '\n'.join(offenders)
    # No cycle between folders follows from the strict layering; say so explicitly too.
    assert not {(a, b) for a, b in edges if (b, a) in edges}


def test_every_folder_is_a_package_with_a_docstring() -> None:
    for folder in ('data', 'peers', 'sim', 'learning', 'cli', 'ros'):
        init = PACKAGE / folder / '__init__.py'
        assert init.is_file(), init
        assert ast.get_docstring(ast.parse(init.read_text())), f'{init} has no docstring'
