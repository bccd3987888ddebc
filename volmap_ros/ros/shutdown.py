"""Shutting a node's process down quietly after Ctrl-C; the executables' entry points.

This module imports nothing heavy, so that a Ctrl-C during the nodes' own imports is caught.
"""

from __future__ import annotations

import importlib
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


def run_main(module: str) -> int:
    """Import ``module`` and return its ``main()``: the executables' entry point.

    The nodes' imports take seconds (torch, OpenVINO, rclpy); a Ctrl-C in that time ends the
    process as one after start-up does, quietly with status 0, instead of a KeyboardInterrupt
    traceback from deep inside an import.
    """
    try:
        main = importlib.import_module(module).main
    except KeyboardInterrupt:
        ignore_further_sigint()
        return 0
    return main()


def segmenter() -> int:
    """``ros2 run volmap_ros segmenter``: :func:`volmap_ros.ros.segmenter.main`."""
    return run_main('volmap_ros.ros.segmenter')


def replay() -> int:
    """``ros2 run volmap_ros replay``: :func:`volmap_ros.ros.replay.main`."""
    return run_main('volmap_ros.ros.replay')
