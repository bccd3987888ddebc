"""Progress bars that show on a terminal only, so that logs and CI output stay quiet.

``VOLMAP_PROGRESS=0`` turns them off, ``=1`` forces them on (``volmap --quiet`` sets 0).
"""

from __future__ import annotations

import os
import sys
from typing import Any, Iterable


def progress_enabled() -> bool:
    """Whether progress bars are shown: VOLMAP_PROGRESS, else whether stderr is a terminal."""
    setting = os.environ.get('VOLMAP_PROGRESS', '')
    if setting in ('0', '1'):
        return setting == '1'
    return sys.stderr.isatty()


def progress_bar(iterable: Iterable[Any] | None = None, enabled: bool = True,
                 **options: Any) -> Any:
    """A tqdm bar on stderr, shown when ``enabled`` and :func:`progress_enabled`; ``total``
    from ``len()`` when the iterable has one."""
    from tqdm import tqdm

    if 'total' not in options and hasattr(iterable, '__len__'):
        options['total'] = len(iterable)
    options.setdefault('dynamic_ncols', True)
    return tqdm(iterable, file=sys.stderr, disable=not (enabled and progress_enabled()),
                **options)
