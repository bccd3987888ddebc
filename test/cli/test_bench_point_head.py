"""``volmap bench --point-head both``: the cycle with and without the point head, side by side
(a seeded random-init head on the shipped head-less weights: its cost does not depend on its
values)."""

from __future__ import annotations

from volmap_ros.cli.bench import format_table
from volmap_ros.learning.bench import BenchOptions, run_bench


def test_bench_times_the_head_on_and_off_in_one_run() -> None:
    results = run_bench(BenchOptions(presets=('cocoon',), cycles=3, warmup=1, threads=1,
                                     backend='eager', frames=1, peak_size=64,
                                     point_head='both'))
    entry = results['cocoon']
    assert entry['model']['point_head'] == 'random-init (timing only)'
    assert entry['stages']['point_head']['median_ms'] > 0  # the main figures: with the head
    assert entry['stages']['backproject']['median_ms'] == 0
    head = entry['point_head']
    assert head['on']['stages']['point_head']['median_ms'] > 0
    assert head['off']['stages']['point_head']['median_ms'] == 0
    assert head['off']['stages']['backproject']['median_ms'] > 0
    assert head['added_ms'] == (head['on']['total']['median_ms']
                                - head['off']['total']['median_ms'])
    assert 'point head on / off (interleaved)' in format_table(results)
