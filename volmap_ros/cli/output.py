"""What the commands write: a text file in one step, then ``wrote PATH`` on stdout."""

from __future__ import annotations

import os
from pathlib import Path

from volmap_ros.atomic import replacing


def write_text(path: str | os.PathLike, text: str) -> None:
    """Write ``text`` to ``path`` (its folder created) through a partial file renamed over it,
    so that a full disk leaves the old file rather than half a document; says so."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    with replacing(target, target.with_name(f'.{target.name}.partial')) as partial:
        partial.write_text(text)
    print(f'wrote {path}')
