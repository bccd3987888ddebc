"""What the ``volmap`` subcommands share: the rig and data-source options, logging, errors."""

from __future__ import annotations

import argparse
import logging
import math
import os
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping, TYPE_CHECKING

from volmap_ros.data import DATA_HELP, SourceOptions
from volmap_ros.errors import clip_text, VolmapError

if TYPE_CHECKING:
    from volmap_ros.bagio import PathOption

DEFAULTS = SourceOptions()


class ArgumentError(VolmapError, ValueError):
    """A command-line option has an impossible value; names the option."""


def _finite(value: Any) -> bool:
    return isinstance(value, (int, float)) and math.isfinite(value)


RULES: dict[str, tuple[Callable[[Any], bool], str]] = {
    'count': (lambda v: v >= 1, 'an integer >= 1'),
    'cores': (lambda v: v >= 0, 'an integer >= 0 (0 = all cores)'),
    'natural': (lambda v: v >= 0, 'an integer >= 0'),
    'positive': (lambda v: _finite(v) and v > 0, 'a finite number > 0'),
    'non_negative': (lambda v: _finite(v) and v >= 0, 'a finite number >= 0'),
    'probability': (lambda v: _finite(v) and 0 <= v <= 1, 'a probability in [0, 1]'),
    'fraction': (lambda v: _finite(v) and 0 <= v < 1, 'a number in [0, 1)'),
}
"""Named checks of :func:`check_arguments`: (predicate, what the value must be)."""

DATA_RULES = {'frames_per_seed': 'count', 'workers': 'cores', 'threads': 'cores'}
"""The checks of :func:`add_data_arguments`' options."""


def error_line(error: BaseException, salvage: bool | None) -> str:
    """``str(error)``, and for a damaged bag the hint of ``--salvage`` when the command has the
    option and it was not given (``salvage`` False; None: the command lacks it, as train)."""
    from volmap_ros.mcap_check import DamagedBagError, SALVAGE_HINT

    hint = isinstance(error, DamagedBagError) and salvage is False
    return f'{error} ({SALVAGE_HINT})' if hint else str(error)


def check_arguments(args: argparse.Namespace, rules: Mapping[str, str]) -> None:
    """ArgumentError naming the first option (attribute -> RULES key) whose value is impossible
    (and DataSourceError for a malformed ``--density``)."""
    if isinstance(getattr(args, 'density', None), str):  # the data sources' D or LOW-HIGH
        from volmap_ros.data.sim import parse_density

        parse_density(args.density)
    for attribute, rule in rules.items():
        value = getattr(args, attribute, None)
        if value is None:
            continue
        predicate, text = RULES[rule]
        if not predicate(value):
            option = '--' + attribute.replace('_', '-')
            raise ArgumentError(f'{option}: must be {text}, got {clip_text(value)}')


def check_writable_file(option: str, path: str | None) -> None:
    """ArgumentError unless a file can be created at ``path`` (its folder may be created)."""
    if not path:
        return
    target = Path(path)
    if target.is_dir():
        raise ArgumentError(f'{option} {path}: is a folder, expected a file name')
    parent = target.parent
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir():
        raise ArgumentError(f'{option} {path}: cannot be written: {parent} is not a folder')
    if not os.access(parent, os.W_OK | os.X_OK):
        raise ArgumentError(f'{option} {path}: cannot be written: {parent} is not writable')


def check_readable_file(option: str, path: str | None) -> None:
    """ArgumentError unless ``path`` is empty or an existing file."""
    if path and not Path(path).is_file():
        raise ArgumentError(f'{option} {path}: no such file')


PATH_FREE_KINDS = ('sim', 'toy')
"""Source kinds whose ARGS name no file (seeds)."""
DATASET_KINDS = ('kitti', 'semantickitti', 'kitti-rings', 'semantickitti-rings')
"""Source kinds whose ARGS are one dataset folder and, after ``:``, frame ids."""
TRACKING_KINDS = ('kitti-tracking', 'tracking')
"""Source kinds whose ARGS are a folder, then ``:``-separated sequence and frames
(``tracking:`` is sim-vs-real's name)."""


def spec_inputs(option: str, specs: Iterable[str]) -> list[PathOption]:
    """The files and folders that data source specs read, each named ``OPTION SPEC``, for the
    output rule (:func:`volmap_ros.bagio.check_paths`)."""
    from volmap_ros.data.sources import expand_paths, path_and_ids

    found: list[PathOption] = []
    for spec in specs:
        kind, _, rest = spec.partition(':')
        if kind in PATH_FREE_KINDS or not rest:
            continue
        if kind in DATASET_KINDS:
            paths = [Path(path_and_ids(rest)[0])]
        elif kind in TRACKING_KINDS:
            paths = [Path(rest.split(':')[0])]
        else:
            paths = expand_paths(rest, f'data source {spec!r}')
        found.extend((f'{option} {spec}', path) for path in paths)
    return found


def file_inputs(**options: str | Iterable[str] | None) -> list[PathOption]:
    """``--option`` -> path(s) it reads (empty ones and preset names, which name no file, left
    out), for the output rule."""
    found: list[PathOption] = []
    for name, values in options.items():
        for value in [values] if isinstance(values, str) or values is None else values:
            if value and (Path(value).exists() or os.sep in value):
                found.append(('--' + name.replace('_', '-'), value))
    return found


def check_output_rule(outputs: Mapping[str, str | Iterable[str] | None],
                      inputs: Iterable[PathOption]) -> None:
    """The output rule (:func:`volmap_ros.bagio.check_paths`) of a command: ``outputs`` maps an
    option (``--json``) to the path(s) it writes (None or '' when not given)."""
    from volmap_ros.bagio import check_paths

    pairs = [(option, path) for option, paths in outputs.items()
             for path in ([paths] if isinstance(paths, str) or paths is None else paths) if path]
    check_paths(pairs, inputs)


def add_data_arguments(parser: argparse.ArgumentParser) -> None:
    """Options shared by train and evaluate for choosing the rig and reading frames; their
    defaults are :class:`volmap_ros.data.SourceOptions`'."""
    parser.add_argument('--preset', default=None,
                        help='rig preset (cocoon, kitti) or a rig YAML (default: kitti when every '
                             'data source is a KITTI scan source, else cocoon)')
    parser.add_argument('--frames-per-seed', type=int, default=DEFAULTS.frames_per_seed,
                        help='frames per simulated drive for sim:SEEDS sources '
                             '(default %(default)s)')
    parser.add_argument('--density', default=DEFAULTS.density,
                        help='sim sources: traffic density D or a range LOW-HIGH drawn per seed '
                             "(default: the simulator's default scene)")
    parser.add_argument('--no-ego-body', action='store_true',
                        help="sim sources: the ego's body does not occlude the LiDARs (a roof "
                             "sensor well above the roof, as KITTI's)")
    parser.add_argument('--label-topic', default=DEFAULTS.label_topic,
                        help='labelled:PATH sources: the PointCloud2 topic (default '
                             '%(default)s)')
    parser.add_argument('--label-field', default=DEFAULTS.label_field,
                        help='labelled:PATH sources: the class field (default %(default)s)')
    parser.add_argument('--workers', type=int, default=0,
                        help='processes for simulating or loading frames (0 = all cores)')
    parser.add_argument('--threads', type=int, default=0,
                        help='PyTorch threads (0 = all cores)')


KITTI_KINDS = ('kitti', 'kitti-tracking', 'semantickitti', 'squeezeseg', 'kitti-rings',
               'semantickitti-rings')
"""Source kinds of real HDL-64E scans: they need the one-LiDAR kitti rig."""


def resolve_preset(args: argparse.Namespace, specs: list[str]) -> str:
    """``--preset``, else ``kitti`` when every spec is a KITTI scan source, else ``cocoon``;
    stored back into ``args.preset``."""
    if args.preset is None:
        kitti = bool(specs) and all(s.partition(':')[0] in KITTI_KINDS for s in specs)
        args.preset = 'kitti' if kitti else 'cocoon'
        logging.getLogger(__name__).info(f'--preset {args.preset} (from the data sources)')
    return args.preset


def data_help(what: str) -> str:
    """Help text of a repeatable ``--data``-like option."""
    return f'{what}, repeatable: {DATA_HELP}'


def source_options(args: argparse.Namespace) -> SourceOptions:
    """The :class:`SourceOptions` of parsed :func:`add_data_arguments`."""
    return SourceOptions(frames_per_seed=args.frames_per_seed, density=args.density,
                         ego_body=not args.no_ego_body,
                         workers=args.workers or os.cpu_count() or 1,
                         label_topic=args.label_topic, label_field=args.label_field)


def add_logging_arguments(parser: argparse.ArgumentParser) -> None:
    """``--quiet`` (warnings only, no progress bars) and ``--verbose`` (debug)."""
    group = parser.add_mutually_exclusive_group()
    group.add_argument('-q', '--quiet', action='store_true',
                       help='print results and warnings only: no progress, no info logs')
    group.add_argument('-v', '--verbose', action='store_true', help='debug logs')


def configure_logging(args: argparse.Namespace) -> None:
    """Library logs to stderr, one plain line each, at the level the flags choose."""
    level = (logging.WARNING if getattr(args, 'quiet', False)
             else logging.DEBUG if getattr(args, 'verbose', False) else logging.INFO)
    logging.basicConfig(level=level, format='%(message)s', force=True)


def peer_options(entries: list[str], flag: str = '--peer-option') -> dict[str, Any]:
    """``KEY=VALUE`` entries of ``flag`` -> {key: value}, each value read as YAML (numbers,
    booleans, lists); ArgumentError names a malformed entry."""
    import yaml

    options: dict[str, Any] = {}
    for entry in entries:
        key, sep, text = entry.partition('=')
        if not sep or not key.strip():
            raise ArgumentError(f'{flag} {entry!r}: expected KEY=VALUE')
        try:
            options[key.strip()] = yaml.safe_load(text)
        except yaml.YAMLError as exc:
            raise ArgumentError(f'{flag} {entry!r}: the value is not YAML: '
                                f'{" ".join(str(exc).split())}') from None
    return options
