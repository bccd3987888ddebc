"""A frame source from its spec, ``KIND:ARGS``; the kinds are listed in :data:`SOURCE_KINDS`.

Each kind lives in its own module of :mod:`volmap_ros.data`, imported only when a spec names it
(so reading KITTI does not import the simulator, nor a bag source the KITTI readers).
"""

from __future__ import annotations

from dataclasses import dataclass
import glob
import importlib
import os
from pathlib import Path
from typing import Iterable, Sequence

from volmap_ros.config import OutputConfig, VolMapConfig
from volmap_ros.data.frames import DataSourceError, LabelledFrame, parse_ids

SOURCE_KINDS = {
    'sim': 'SEEDS[:FRAMES[:PROFILE]]: drives simulated on the fly, FRAMES frames per seed; '
           'PROFILE kitti: the real HDL-64E model (sim.scene.kitti_scene)',
    'bag': 'PATH: simulated rosbag2 bags with ground truth (a bag, a folder, a glob, '
           '@LIST file, a comma list of these)',
    'kitti': 'DIR[:IDS]: a KITTI object folder (velodyne, label_2, calib), labels from boxes',
    'semantickitti': 'SEQUENCE_DIR[:IDS]: SemanticKITTI scans with per-point labels',
    'kitti-tracking': 'DIR[:SEQ[:FRAMES]]: KITTI tracking sequences (velodyne/SEQ, label_02, '
                      'calib), labels from the boxes as kitti:',
    'kitti-rings': 'DIR[:IDS]: as kitti:, each point with its true laser from the scan order',
    'semantickitti-rings': 'SEQUENCE_DIR[:IDS]: as semantickitti:, true lasers likewise',
    'squeezeseg': "PATH: SqueezeSeg's KITTI .npy frames (a file, a folder or a comma list)",
    'labelled': 'PATH: bags with a labelled PointCloud2 in the vehicle frame',
    'cache': 'PATH: frames saved earlier by save_frames (.npz; a folder of shards)',
    'toy': 'SEED[:FRAMES]: box-world frames for smoke tests',
}
"""Source kind -> what its ``ARGS`` are (the help text of ``--data``)."""

REAL_DATA_ENV = 'VOLMAP_REAL_DATA'
"""Environment variable: the folder of real labelled scans (see :func:`default_real_data`)."""


def default_real_data() -> Path:
    """The real labelled scans: ``$VOLMAP_REAL_DATA``, else ``../shared/data/real`` from the
    working directory (the layout beside a checkout; run from the repository root)."""
    return Path(os.environ.get(REAL_DATA_ENV) or Path('..') / 'shared' / 'data' / 'real')


DATA_HELP = '; '.join(f'{kind}:{text.split(":")[0]}' for kind, text in SOURCE_KINDS.items())
"""The spec forms in one line, for argparse help."""


@dataclass(frozen=True)
class SourceOptions:
    """Options that apply to some source kinds (the CLI's data arguments take these defaults).

    Attributes:
        frames_per_seed: ``sim``/``toy`` frames per seed when the spec does not say.
        density: ``sim`` traffic density D or a range LOW-HIGH drawn per seed ('' = default).
        ego_body: ``sim``: the ego's body occludes the sensors (False for a roof LiDAR).
        workers: processes for simulating frames.
        label_topic: ``labelled`` bags: the labelled PointCloud2 topic.
        label_field: ``labelled`` bags: the class field.
        salvage: ``bag`` sources: read what is left of a damaged bag instead of failing (the
            source's ``damage`` lists what was lost).
    """

    frames_per_seed: int = 10
    density: str = ''
    ego_body: bool = True
    workers: int = 1
    label_topic: str = OutputConfig.topic
    label_field: str = 'label'
    salvage: bool = False


def _kind_module(kind: str):
    return importlib.import_module(f'volmap_ros.data.{kind}')


def split_spec(spec: str) -> tuple[str, str]:
    """``KIND:ARGS`` -> (kind, args); DataSourceError for an unknown kind or no arguments (what
    a command can check before it loads a model)."""
    kind, _, rest = spec.partition(':')
    if kind not in SOURCE_KINDS:
        raise DataSourceError(f'data source {spec!r}: unknown kind {kind!r}; expected one of '
                              f'{", ".join(SOURCE_KINDS)}')
    if not rest:
        raise DataSourceError(f'data source {spec!r}: expected KIND:ARGS with KIND one of '
                              f'{", ".join(SOURCE_KINDS)}')
    return kind, rest


def open_source(spec: str, config: VolMapConfig, options: SourceOptions = SourceOptions()
                ) -> Iterable[LabelledFrame]:
    """A frame source from its spec (see :data:`SOURCE_KINDS` for the forms)."""
    kind, rest = split_spec(spec)
    if kind == 'sim':
        from volmap_ros.data.sim import parse_density, SimulatedFrames
        seeds, _, frames = rest.partition(':')
        frames, _, profile = frames.partition(':')
        return SimulatedFrames(config, parse_ids(seeds), _count(frames, options, spec),
                               parse_density(options.density), options.workers,
                               options.ego_body, profile)
    if kind == 'toy':
        from volmap_ros.data.toy import toy_frames
        seed, _, frames = rest.partition(':')
        return toy_frames(config, _count(frames, options, spec), _integer(seed, spec))
    scan_order_rings = kind.endswith('-rings')
    kind = kind.removesuffix('-rings')
    if (kind in ('kitti', 'kitti-tracking', 'semantickitti', 'squeezeseg')
            and len(config.sensors) != 1):
        raise DataSourceError(f'data source {spec!r}: KITTI scans need a one-LiDAR rig such as '
                              f'--preset kitti; this rig has {list(config.sensor_names)}')
    if kind == 'kitti-tracking':
        from volmap_ros.data.kitti_tracking import open_tracking_source
        return open_tracking_source(config, rest)
    if kind == 'kitti':
        return _kind_module(kind).KittiFrames(config, *path_and_ids(rest), scan_order_rings)
    if kind == 'semantickitti':
        return _kind_module(kind).SemanticKittiFrames(config, *path_and_ids(rest),
                                                      scan_order_rings)
    paths = _expand(rest, spec)
    if kind == 'bag':
        return _kind_module(kind).SimulatedBags(config, paths, options.salvage)
    if kind == 'squeezeseg':
        return _kind_module(kind).SqueezeSegFrames(config, [p for p in paths
                                                            if p.suffix == '.npy'])
    if kind == 'labelled':
        return _kind_module(kind).LabelledCloudBag(config, paths, options.label_topic,
                                                   options.label_field)
    if len(paths) == 1:
        return _kind_module(kind).CachedFrames(paths[0])
    # A folder of shards (a sharded training cache) or several files: their frames in order.
    return [frame for path in paths for frame in _kind_module(kind).CachedFrames(path)]


def _integer(text: str, spec: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise DataSourceError(f'data source {spec!r}: {text!r} is not an integer') from None


def _count(text: str, options: SourceOptions, spec: str) -> int:
    """Frames per seed: the spec's ``:FRAMES`` or the option; must be >= 1."""
    count = _integer(text, spec) if text else options.frames_per_seed
    if count < 1:
        raise DataSourceError(f'data source {spec!r}: frames per seed must be >= 1, got {count}')
    return count


def path_and_ids(rest: str) -> tuple[str, list[str] | None]:
    """``PATH[:IDS]`` -> path and zero-padded six-digit frame ids (None: all)."""
    path, sep, ids = rest.rpartition(':')
    if not sep or not ids or not all(c.isdigit() or c in ',-' for c in ids):
        return rest, None
    return path, [f'{i:06d}' for i in parse_ids(ids)]


def expand_paths(rest: str, what: str) -> list[Path]:
    """Comma-separated paths, globs (``runs/*/drive``, sorted) and list files (``@FILE``: one
    path or glob a line, ``#`` comments, relative to the file's folder), in that order.

    ``what`` names the argument in the DataSourceError of an empty glob or a missing list.
    """
    paths: list[Path] = []
    for part in (p.strip() for p in rest.split(',')):
        if not part:
            continue
        if part.startswith('@'):
            listing = Path(part[1:])
            try:
                lines = listing.read_text().splitlines()
            except OSError as exc:
                raise DataSourceError(f'{what}: cannot read the list file {listing}: '
                                      f'{exc.strerror or exc}') from None
            for line in lines:
                line = line.split('#', 1)[0].strip()
                if line:
                    entry = Path(line).expanduser()
                    entry = entry if entry.is_absolute() else listing.parent / entry
                    paths.extend(_glob(str(entry), f'{what} ({listing})'))
        else:
            paths.extend(_glob(part, what))
    if not paths:
        raise DataSourceError(f'{what}: names no path')
    return paths


def _glob(pattern: str, what: str) -> list[Path]:
    """A pattern's matches, sorted (DataSourceError if none); a plain path as it is."""
    if not glob.has_magic(pattern):
        return [Path(pattern)]
    found = sorted(Path(p) for p in glob.glob(pattern))
    if not found:
        raise DataSourceError(f'{what}: {pattern} matches nothing')
    return found


def _expand(rest: str, spec: str) -> list[Path]:
    """:func:`expand_paths`; a folder of bags (folders with metadata.yaml or .mcap files)
    expands to its bags."""
    paths: list[Path] = []
    for path in expand_paths(rest, f'data source {spec!r}'):
        if not path.exists():
            raise DataSourceError(f'data source {spec!r}: {path} does not exist')
        if path.is_dir() and not (path / 'metadata.yaml').exists():
            inner = sorted(p.parent for p in path.glob('*/metadata.yaml'))
            inner += sorted(p for p in path.glob('*.mcap'))
            inner += sorted(p for p in path.glob('*.npz'))
            inner += sorted(p for p in path.glob('*.npy'))
            paths.extend(inner or [path])
        else:
            paths.append(path)
    return paths


def load_sources(specs: Sequence[str], config: VolMapConfig,
                 options: SourceOptions = SourceOptions(), progress: bool = False
                 ) -> list[LabelledFrame]:
    """All frames of the given sources, in memory (a training set)."""
    frames: list[LabelledFrame] = []
    for spec in specs:
        source = open_source(spec, config, options)
        iterator: Iterable[LabelledFrame] = source
        if progress:
            from volmap_ros.progress import progress_bar
            iterator = progress_bar(source, desc=f'loading {spec}', unit='frame')
        frames.extend(iterator)
    return frames
