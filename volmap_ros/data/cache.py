"""``cache:PATH``: frames saved earlier by :func:`save_frames` (one ``.npz``).

:func:`cached_frames` is the run's cache: several processes (the ranks of a torchrun job, or
two runs sharing an output folder) may ask for the same cache at once; a lock file
(``PATH.lock``, ``flock``) lets the first build it while the others wait, then read it. The
``.npz`` and its key (``PATH`` with ``.json``) are written atomically (temporary file, then
``os.replace``; the temporary file removed on failure), key last, so a reader never sees a
half-written cache as valid.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
from pathlib import Path
from typing import Callable, Iterator, Sequence

import numpy as np

from volmap_ros.atomic import replacing
from volmap_ros.data.frames import DataSourceError, LabelledFrame
from volmap_ros.fusion import Points

_CACHE_FIELDS = ('xyz', 'intensity', 'ring', 'sensor', 'layers')


def save_frames(path: str | os.PathLike, frames: Sequence[LabelledFrame]) -> None:
    """Write frames to one ``.npz`` (concatenated arrays + offsets), atomically."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    offsets = np.cumsum([0] + [len(f) for f in frames]).astype(np.int64)
    arrays = {name: (np.concatenate([getattr(f.points, name) for f in frames]) if frames
                     else np.zeros(0)) for name in _CACHE_FIELDS}
    arrays['labels'] = (np.concatenate([f.labels for f in frames]) if frames
                        else np.zeros(0, np.uint8))
    arrays['offsets'] = offsets
    arrays['names'] = np.array([f.name for f in frames], dtype=np.str_)
    with replacing(path, path.with_name(path.name + '.tmp.npz')) as tmp:
        np.savez(tmp, **arrays)


@contextlib.contextmanager
def file_lock(path: str | os.PathLike) -> Iterator[None]:
    """Hold an exclusive ``flock`` on ``path`` (created if missing) for the ``with`` block."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, 'a+') as handle:
        fcntl.flock(handle.fileno(), fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle.fileno(), fcntl.LOCK_UN)


def _write_text_atomic(path: Path, text: str) -> None:
    """Write ``text`` to a temporary file beside ``path``, then rename it over ``path``."""
    with replacing(path, path.with_name(path.name + '.tmp')) as tmp:
        tmp.write_text(text)


def cached_frames(path: str | os.PathLike, key: str,
                  build: Callable[[], Sequence[LabelledFrame]]
                  ) -> tuple[list[LabelledFrame], bool]:
    """The frames cached at ``path`` under ``key``, built by ``build()`` (and saved) when the
    cache is missing or holds another key; -> (frames, whether they came from the cache).

    Safe with several processes at once: under the lock ``PATH.lock`` one builds, the others
    wait and then read what it wrote.
    """
    path = Path(path)
    key_path = path.with_suffix('.json')
    with file_lock(path.with_name(path.name + '.lock')):
        if path.exists() and key_path.exists() and key_path.read_text() == key:
            return load_frames(path), True
        frames = list(build())
        key_path.unlink(missing_ok=True)
        save_frames(path, frames)
        _write_text_atomic(key_path, key)
    return frames, False


def read_archive(path: str | os.PathLike, what: str, required: Sequence[str],
                 error: type[Exception] = DataSourceError) -> dict[str, np.ndarray]:
    """Every array of the ``.npz`` at ``path`` (no pickles); ``error`` names a missing file, one
    that is not an archive, or the first of the ``required`` arrays it lacks, calling it
    ``what`` (e.g. 'frame cache')."""
    path = Path(path)
    not_one = f'{path} is not {"an" if what[0] in "aeiou" else "a"} {what}'
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {name: data[name] for name in data.files}
    except FileNotFoundError:
        raise error(f'{what} not found: {path}') from None
    except (OSError, ValueError) as exc:
        raise error(f'{not_one}: {exc}') from None
    missing = [name for name in required if name not in arrays]
    if missing:
        raise error(f'{not_one}: no {missing[0]} array')
    return arrays


def load_frames(path: str | os.PathLike) -> list[LabelledFrame]:
    """Frames written by :func:`save_frames`."""
    arrays = read_archive(path, 'frame cache', (*_CACHE_FIELDS, 'labels', 'offsets', 'names'))
    offsets = arrays['offsets']
    frames = []
    for i, name in enumerate(arrays['names']):
        part = slice(int(offsets[i]), int(offsets[i + 1]))
        points = Points(*(arrays[f][part] for f in _CACHE_FIELDS))
        frames.append(LabelledFrame(points, arrays['labels'][part], str(name)))
    return frames


class CachedFrames:
    """Frames saved by :func:`save_frames`, loaded into memory."""

    def __init__(self, path: str | os.PathLike) -> None:
        self.path = Path(path)
        self.frames = load_frames(self.path)

    def __len__(self) -> int:
        return len(self.frames)

    def __iter__(self) -> Iterator[LabelledFrame]:
        return iter(self.frames)
