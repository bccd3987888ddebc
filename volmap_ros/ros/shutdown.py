"""Shutting a node's process down quietly after Ctrl-C."""

from __future__ import annotations

import signal


def ignore_further_sigint() -> None:
    """Ignore SIGINT from now on: call it once a Ctrl-C has begun the shutdown of the process.

    ``ros2 launch`` forwards the SIGINT of its process group to the nodes it started, which got
    the group's own already: the second one would interrupt ``destroy_node``, or the
    interpreter's exit (torch's exit hooks), with a KeyboardInterrupt traceback, an exit status
    of -2 and no stop summary. Should the shutdown hang, launch goes on to SIGTERM. Call from the
    main thread (where Python handles signals).
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
