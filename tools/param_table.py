"""The parameter table of docs/node.md, written from the config dataclasses.

Each parameter is described once, in its dataclass field (``config.param``); this tool renders
those descriptions with each parameter's type and its values in the two presets, and keeps the
table in docs/node.md between the marker comments. ``test/test_docs.py`` fails when the page and
the code differ.

    python tools/param_table.py            # print the table
    python tools/param_table.py --write    # replace the table in docs/node.md
    python tools/param_table.py --check    # exit status 1 if docs/node.md's table is stale
"""

from __future__ import annotations

import argparse
from pathlib import Path
import sys
from typing import Any

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

from volmap_ros import config  # noqa: E402 (the checkout's package, also without an install)

PAGE = REPO / 'docs' / 'node.md'
BEGIN = '<!-- parameter table: written by tools/param_table.py --write, do not edit -->'
END = '<!-- end of parameter table -->'
LONG_LIST = 6
"""Lists longer than this are shown by their ends and length (the HDL-64E's 64 angles)."""


def format_value(value: Any) -> str:
    """A parameter value as in a params file (YAML flow style), in backticks."""

    def plain(item: Any) -> str:
        if isinstance(item, bool):
            return 'true' if item else 'false'
        if isinstance(item, str):
            return item or "''"
        return repr(item)

    if isinstance(value, list):
        items = [plain(item) for item in value]
        if len(items) > LONG_LIST:
            return f'`[{items[0]}, {items[1]}, ..., {items[-1]}]` ({len(items)} values)'
        return f'`[{", ".join(items)}]`'
    return f'`{plain(value)}`'


def type_name(value: Any) -> str:
    """The ROS parameter type of a value: bool, integer, double, string, or their arrays."""
    names = {bool: 'bool', int: 'integer', float: 'double', str: 'string'}
    if isinstance(value, list):
        return names[type(value[0])] + '[]'
    return names[type(value)]


def rows() -> list[tuple[str, str, str, str, str]]:
    """(parameter, type, default, kitti preset, description) for every parameter.

    The default is the node's (the cocoon preset); a sensor's parameters are shown once, as
    ``sensors.<name>.<field>``, with S1's value and a new sensor's default (or "required").
    """
    cocoon, kitti = config.load_preset('cocoon'), config.load_preset('kitti')
    first_cocoon, first_kitti = cocoon.sensor_names[0], kitti.sensor_names[0]
    cocoon_values = config.parameter_defaults(cocoon)
    kitti_values = config.parameter_defaults(kitti)
    new_sensor = config.sensor_field_defaults()
    table = []
    for name, value in cocoon_values.items():
        if name.startswith('sensors.') and name != 'sensors.names':
            continue
        table.append((f'`{name}`', type_name(value), format_value(value),
                      format_value(kitti_values[name]), config.description(name)))
    for leaf in config.SENSOR_FIELDS:
        value = cocoon_values[f'sensors.{first_cocoon}.{leaf}']
        default = (format_value(new_sensor[leaf]) if leaf in new_sensor else 'required')
        table.append((f'`sensors.<name>.{leaf}`', type_name(value),
                      f'{first_cocoon}: {format_value(value)}; a new sensor: {default}',
                      f'{first_kitti}: '
                      f'{format_value(kitti_values[f"sensors.{first_kitti}.{leaf}"])}',
                      config.description(leaf)))
    return table


def markdown() -> str:
    """The table as Markdown, between the marker comments."""
    lines = [BEGIN, '', '| parameter | type | default (cocoon) | kitti preset | description |',
             '| --- | --- | --- | --- | --- |']
    # A | inside a cell (the choices of model.backend, ...) would end the cell.
    lines += ['| ' + ' | '.join(cell.replace('|', r'\|') for cell in row) + ' |'
              for row in rows()]
    return '\n'.join(lines + ['', END])


def page_table(text: str) -> str:
    """The marked table of a page's text (ValueError if the markers are missing)."""
    start = text.index(BEGIN)
    return text[start:text.index(END, start) + len(END)]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    action = parser.add_mutually_exclusive_group()
    action.add_argument('--write', action='store_true', help=f'update {PAGE.relative_to(REPO)}')
    action.add_argument('--check', action='store_true',
                        help=f'exit 1 if {PAGE.relative_to(REPO)} differs from the code')
    args = parser.parse_args(argv)
    table = markdown()
    if not (args.write or args.check):
        print(table)
        return 0
    text = PAGE.read_text()
    current = page_table(text)
    if args.check:
        if current != table:
            print(f'{PAGE.relative_to(REPO)}: the parameter table differs from the code; run '
                  'python tools/param_table.py --write', file=sys.stderr)
            return 1
        return 0
    PAGE.write_text(text.replace(current, table))
    return 0


if __name__ == '__main__':
    sys.exit(main())
