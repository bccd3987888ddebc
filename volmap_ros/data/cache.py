"""``cache:PATH``: frames saved earlier by :func:`save_frames` (one ``.npz``)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Iterator, Sequence

import numpy as np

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
    tmp = path.with_name(path.name + '.tmp.npz')
    np.savez(tmp, **arrays)
    os.replace(tmp, path)


def load_frames(path: str | os.PathLike) -> list[LabelledFrame]:
    """Frames written by :func:`save_frames`."""
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {name: data[name] for name in data.files}
    except FileNotFoundError:
        raise DataSourceError(f'frame cache not found: {path}') from None
    except (OSError, ValueError) as exc:
        raise DataSourceError(f'{path} is not a frame cache: {exc}') from None
    missing = [n for n in (*_CACHE_FIELDS, 'labels', 'offsets', 'names') if n not in arrays]
    if missing:
        raise DataSourceError(f'{path} is not a frame cache: no {missing[0]} array')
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
