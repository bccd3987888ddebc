"""Progress bars only on a terminal; the one-line summaries of commands, the node and replay."""

from __future__ import annotations

import io
from pathlib import Path
import subprocess
import sys

import pytest

from volmap_ros.progress import interactive, NodeRunStats, show_progress, summary_line

REPO = Path(__file__).resolve().parents[2]


class Tty(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_interactive_only_on_a_terminal(monkeypatch: pytest.MonkeyPatch) -> None:
    assert interactive(Tty()) and not interactive(io.StringIO())
    closed = io.StringIO()
    closed.close()
    assert not interactive(closed)
    monkeypatch.setattr(sys, 'stderr', Tty())
    assert show_progress() and not show_progress(quiet=True)
    monkeypatch.setattr(sys, 'stderr', io.StringIO())
    assert not show_progress()


def test_summary_line() -> None:
    line = summary_line('simulate', 50, 'frames', 5.0)
    assert line == 'simulate: 50 frames in 5.0 s (10.0 frames/s)'
    assert summary_line('x', 3, 'cycles', 0.0, 'more').endswith('(- cycles/s); more')
    with pytest.raises(ValueError, match='-1'):
        summary_line('x', -1, 'frames', 1.0)


def test_node_run_stats_line() -> None:
    stats = NodeRunStats()
    for latency in (10.0, 30.0):
        stats.add(latency)
    line = stats.line({'complete': 1, 'partial': 1, 'dropped_late': 2, 'dropped_stale': 0,
                       'empty_cloud': 4}, 12.34)
    assert line == ('stopped after 12.3 s: 2 cycles (1 complete, 1 partial), latency mean '
                    "20.0 ms, max 30.0 ms; dropped {'dropped_late': 2}")
    assert NodeRunStats().line({}, 0.0).endswith('dropped nothing')


def test_replay_summary_counts_frames() -> None:
    pytest.importorskip('rclpy')
    from volmap_ros.ros.replay import PlaybackStats

    stats = PlaybackStats(published={'/lidar/s1/points': 50, '/tf_static': 1}, loops=1,
                          wall_s=5.0)
    assert stats.summary().startswith('50 frames in 5.0 s (10.0 frames/s); published 51 ')


def test_simulate_in_a_log_has_no_bar_and_ends_with_a_summary(tmp_path: Path) -> None:
    done = subprocess.run([sys.executable, '-m', 'volmap_ros.cli', 'simulate', '--frames', '2',
                           '--seed', '3', '--out', str(tmp_path / 'bag')], cwd=REPO,
                          capture_output=True, text=True, timeout=240)
    assert done.returncode == 0, done.stderr
    assert '\r' not in done.stderr and 'frame/s' not in done.stderr
    last = done.stdout.strip().splitlines()[-1]
    assert last.startswith('simulate: 2 frames in ') and last.endswith(' frames/s)')
