"""The one error base class of the package: every expected failure derives from it.

A :class:`VolmapError` is a problem of the input, the configuration or the environment that the
user can fix (a malformed bag, a bad parameter, an unreadable weights file); its message is one
line naming what was wrong. The ``volmap`` command (:mod:`volmap_ros.cli`, the one place that
prints it, as ``volmap COMMAND: message``) and the nodes catch this class alone; anything else
is a bug and keeps its traceback, so a command raises and never prints an error itself. Each
layer derives its own classes (``ConfigError``, ``CloudFormatError``, ``BagFormatError``,
``WeightsError``, ``DataSourceError``, ``TrainingError``, ``RealismError``,
``DistributedError``, the CLI's ``ArgumentError``, ...), which also keep their historical
built-in base (``ValueError`` or ``RuntimeError``) so that existing ``except ValueError`` clauses
still hold.
"""

from __future__ import annotations

from typing import ClassVar

MAX_TEXT = 200
"""Characters of an untrusted string (a frame_id, a topic, a file's bytes) kept in a message."""


class VolmapError(Exception):
    """An expected failure; ``str(error)`` is the one line to show the user."""

    exit_status: ClassVar[int] = 2
    """The ``volmap`` command's exit status for it: 2, a bad input or environment; a class whose
    failure is a result rather than a usage error (a benchmark run that failed) sets 1."""


class OutputError(VolmapError, OSError):
    """An output cannot be written (no such folder, read-only, full disk); names the path."""


def clip_text(value: object, limit: int = MAX_TEXT) -> str:
    """``repr(value)`` cut to ``limit`` characters, saying how long the whole was."""
    text = repr(value)
    if len(text) <= limit:
        return text
    return f'{text[:limit]}... ({len(text)} characters)'
