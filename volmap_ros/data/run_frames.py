"""The frames of a training run: its specs loaded once through the run's cache, simulated seeds
cut into cache shards that the ranks of a torchrun job build together, and the held-out seeds.
"""

from __future__ import annotations

from dataclasses import asdict, replace
import json
import logging
import os
from pathlib import Path
import time
from typing import Sequence

from volmap_ros.config import VolMapConfig
from volmap_ros.data.cache import cached_frames
from volmap_ros.data.frames import LabelledFrame, parse_ids
from volmap_ros.data.sources import load_sources, SourceOptions

LOG = logging.getLogger(__name__)

HELD_OUT_SEEDS_FROM = 9000
"""Simulation seeds from here on are the held-out test set: never train or select on them."""

SHARD_SEEDS = 50
"""Seeds per cache shard of a ``sim:`` spec (a shard is a few minutes of simulation)."""


def _ids_text(ids: Sequence[int]) -> str:
    """Seeds as a spec writes them: ``A-B`` for a run, else a comma list."""
    ids = list(ids)
    if ids == list(range(ids[0], ids[-1] + 1)):
        return f'{ids[0]}-{ids[-1]}' if len(ids) > 1 else str(ids[0])
    return ','.join(str(i) for i in ids)


def shard_specs(specs: Sequence[str], seeds_per_shard: int = SHARD_SEEDS) -> list[str]:
    """The specs cut into cache shards: a ``sim:`` spec of more than ``seeds_per_shard`` seeds
    into runs of that many (a seed's frames do not depend on the others), any other spec whole.
    The shards' frames, in order, are the specs' frames."""
    shards: list[str] = []
    for spec in specs:
        if spec.startswith('sim:'):
            seeds_text, sep, frames = spec[4:].partition(':')
            seeds = parse_ids(seeds_text)
            if len(seeds) > seeds_per_shard:
                shards.extend(f'sim:{_ids_text(seeds[i:i + seeds_per_shard])}{sep}{frames}'
                              for i in range(0, len(seeds), seeds_per_shard))
                continue
        shards.append(spec)
    return shards


def frames_for(specs: Sequence[str], config: VolMapConfig, cache: Path | None,
               options: SourceOptions, preset: str, rank: int = 0, world_size: int = 1,
               seeds_per_shard: int = SHARD_SEEDS) -> list[LabelledFrame]:
    """Load the frames of ``specs``, through a ``.npz`` cache keyed by the specs if given.

    With a cache, the ranks of a torchrun job (``rank`` of ``world_size``, or runs sharing the
    folder) load the sources once: the first to take the cache's lock builds it, the others
    wait and read it. Specs with more than ``seeds_per_shard`` simulated seeds are cached in
    shards instead (``CACHE`` without ``.npz``, a folder of ``shard-NNNNN.npz``): rank r
    simulates shards r, r + world, ... (its ``workers`` share of this machine's cores), then
    every rank reads all shards, waiting on the lock of any still being built; shards that
    exist are kept, so an interrupted simulation continues where it stopped. Rank 0 alone
    shows the progress.
    """
    settings = asdict(options)
    settings.pop('workers')  # how many cores simulate does not change the frames
    progress = rank == 0

    def key_of(parts: Sequence[str]) -> str:
        """The cache key of frames from ``parts``: specs, preset and source options."""
        return json.dumps({'specs': list(parts), 'preset': preset, **settings}, sort_keys=True)

    started = time.perf_counter()
    shards = shard_specs(specs, seeds_per_shard)
    if cache is None or shards == list(specs):
        def build() -> list[LabelledFrame]:
            return load_sources(specs, config, options, progress=progress)

        if cache is None:
            frames, cached = build(), False
        else:
            frames, cached = cached_frames(cache, key_of(specs), build)
        if cached:
            LOG.info(f'{len(frames)} frames from the cache {cache}')
        else:
            LOG.info(f'{len(frames)} frames of {", ".join(specs)} in '
                     f'{time.perf_counter() - started:.0f} s')
        return frames
    folder = cache.with_suffix('')
    # The ranks on this machine share its cores: each simulates with its part of the workers.
    local = int(os.environ.get('LOCAL_WORLD_SIZE', '1') or 1)
    mine = replace(options, workers=max(1, options.workers // max(local, 1)))
    loaded: dict[int, list[LabelledFrame]] = {}
    built = 0
    # This rank's own shards first, then the others' (read, or built if nobody has yet).
    order = [i for i in range(len(shards)) if i % world_size == rank]
    order += [i for i in range(len(shards)) if i not in order]
    for index in order:
        shard = shards[index]
        loaded[index], cached = cached_frames(
            folder / f'shard-{index:05d}.npz', key_of([shard]),
            lambda shard=shard: load_sources([shard], config, mine, progress=progress))
        built += not cached
    frames = [frame for index in range(len(shards)) for frame in loaded[index]]
    LOG.info(f'{len(frames)} frames of {", ".join(specs)} in {len(shards)} shards in {folder} '
             f'({built} simulated here) in {time.perf_counter() - started:.0f} s')
    return frames


def warn_held_out(specs: Sequence[str]) -> None:
    """A warning for each ``sim:`` spec that reaches into the held-out seeds."""
    for spec in specs:
        if spec.startswith('sim:'):
            seeds = parse_ids(spec[4:].split(':')[0])
            if max(seeds) >= HELD_OUT_SEEDS_FROM:
                LOG.warning(f'{spec} uses seeds >= {HELD_OUT_SEEDS_FROM}, the held-out test '
                            'range; the test figures will not be honest')
