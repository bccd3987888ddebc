"""Progress bars only on a terminal, and the one-line summary every long command ends with.

``volmap simulate``, ``train``, ``evaluate``, ``segment-bag`` and ``demo`` draw tqdm bars on
stderr only when stderr is a terminal (:func:`interactive`), so logs and CI output carry no
carriage-return noise; each run ends with :func:`summary_line` on stdout, e.g.
``simulate: 50 frames in 3.2 s (15.6 frames/s)``.
"""

from __future__ import annotations

import contextlib
import os
import sys
from typing import Any, Iterable, Iterator, TextIO


def interactive(stream: TextIO | None = None) -> bool:
    """True when ``stream`` (default: sys.stderr, where the bars go) is a terminal."""
    stream = sys.stderr if stream is None else stream
    isatty = getattr(stream, 'isatty', None)
    try:
        return bool(isatty()) if isatty is not None else False
    except ValueError:  # a closed stream
        return False


_quiet = False
"""True while a ``volmap --quiet`` command runs (:func:`quiet`)."""


@contextlib.contextmanager
def quiet(enabled: bool = True) -> Iterator[None]:
    """No progress bars inside the block (``volmap --quiet``); restored after it."""
    global _quiet
    before, _quiet = _quiet, _quiet or enabled
    try:
        yield
    finally:
        _quiet = before


def show_progress(quiet: bool = False) -> bool:
    """Whether a command draws progress bars: not quiet (the argument or :func:`quiet`), and
    ``VOLMAP_PROGRESS`` (0 off, 1 on) or else whether stderr is a terminal."""
    setting = os.environ.get('VOLMAP_PROGRESS', '')
    if quiet or _quiet or setting == '0':
        return False
    return setting == '1' or interactive()


def progress_bar(iterable: Iterable[Any] | None = None, enabled: bool = True,
                 **options: Any) -> Any:
    """A tqdm bar on stderr, drawn when ``enabled`` and :func:`show_progress`; ``total`` from
    ``len()`` when the iterable has one."""
    from tqdm import tqdm

    if 'total' not in options and hasattr(iterable, '__len__'):
        options['total'] = len(iterable)
    options.setdefault('dynamic_ncols', True)
    return tqdm(iterable, file=sys.stderr, disable=not (enabled and show_progress()),
                **options)


def summary_line(command: str, count: int, unit: str, seconds: float, extra: str = '') -> str:
    """``'simulate: 50 frames in 3.2 s (15.6 frames/s)'`` (+ ``'; extra'``)."""
    if count < 0:
        raise ValueError(f'count must be >= 0, got {count}')
    if seconds < 0:
        raise ValueError(f'seconds must be >= 0, got {seconds}')
    rate = f'{count / seconds:.1f} {unit}/s' if seconds > 0 else f'- {unit}/s'
    line = f'{command}: {count} {unit} in {seconds:.1f} s ({rate})'
    return f'{line}; {extra}' if extra else line


def print_summary(command: str, count: int, unit: str, seconds: float, extra: str = '',
                  **print_kwargs: Any) -> None:
    """Print :func:`summary_line` (stdout, flushed)."""
    print(summary_line(command, count, unit, seconds, extra), flush=True, **print_kwargs)


class NodeRunStats:
    """Totals of a segmenter run for its one summary line when it stops (ROS-free)."""

    def __init__(self) -> None:
        self.cycles = 0
        self.latency_sum_ms = 0.0
        self.latency_max_ms = 0.0

    def add(self, latency_ms: float) -> None:
        self.cycles += 1
        self.latency_sum_ms += latency_ms
        self.latency_max_ms = max(self.latency_max_ms, latency_ms)

    def line(self, counters: dict[str, int], seconds: float) -> str:
        """``'stopped after 12.3 s: 120 cycles (118 complete, 2 partial), latency mean 25.1 ms,
        max 40.2 ms; dropped {...}'``; ``counters`` as the node's /diagnostics totals."""
        mean = self.latency_sum_ms / self.cycles if self.cycles else 0.0
        dropped = {key: value for key, value in sorted(counters.items())
                   if value and (key.startswith('dropped') or key.endswith('_errors')
                                 or key in ('wrong_frame', 'too_large', 'invalid_cloud'))}
        return (f'stopped after {seconds:.1f} s: {self.cycles} cycles '
                f'({counters.get("complete", 0)} complete, {counters.get("partial", 0)} '
                f'partial), latency mean {mean:.1f} ms, max {self.latency_max_ms:.1f} ms; '
                f'dropped {dropped or "nothing"}')
