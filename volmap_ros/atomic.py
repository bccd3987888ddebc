"""Files written in one step: into a temporary file beside the target, renamed over it when
complete, and removed on any failure (a full disk, Ctrl-C), so that neither half a file nor the
temporary one is left behind."""

from __future__ import annotations

from contextlib import contextmanager
import os
from pathlib import Path
from typing import Iterator


@contextmanager
def replacing(path: str | os.PathLike, temporary: str | os.PathLike) -> Iterator[Path]:
    """Yield ``temporary`` to write; when the block ends, rename it over ``path``; when it (or
    the rename) fails, remove ``temporary`` and re-raise, ``path`` left as it was."""
    temporary = Path(temporary)
    try:
        yield temporary
        os.replace(temporary, path)
    except BaseException:
        temporary.unlink(missing_ok=True)
        raise
