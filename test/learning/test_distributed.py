"""Training that outgrows one process: the sharded sampler, kill-and-resume, torchrun (gloo)."""

import json
import os
from pathlib import Path
import signal
import subprocess
import sys
import time

import pytest
import torch

from helpers import REPO
from volmap_ros import cli
from volmap_ros.learning.distributed import ShardedBatchSampler, steps_per_epoch
from volmap_ros.model import load_checkpoint

TINY = ['--data', 'toy:1:12', '--batch-size', '4', '--optimizer', 'adam', '--lr', '2e-3',
        '--widths', '8,8,16,16', '--threads', '1', '--seed', '5']


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env['PYTHONPATH'] = os.pathsep.join(p for p in (str(REPO), env.get('PYTHONPATH')) if p)
    env['OMP_NUM_THREADS'] = '1'
    env['VOLMAP_PROGRESS'] = '0'
    return env


def test_sampler_shards_each_global_batch():
    # One process: the batches of the shuffled DataLoader training used before (same seed).
    from torch.utils.data import DataLoader

    single = ShardedBatchSampler(10, 4, seed=3, epoch=2)
    loader = DataLoader(list(range(10)), batch_size=4, shuffle=True, drop_last=True,
                        generator=torch.Generator().manual_seed(3 * 100_003 + 2))
    assert list(single) == [batch.tolist() for batch in loader]  # the short batch dropped
    assert len(single) == steps_per_epoch(10, 4) == 2
    # Two ranks: disjoint halves of the same global batches.
    ranks = [list(ShardedBatchSampler(10, 4, 3, 2, rank, 2)) for rank in (0, 1)]
    for step, (a, b) in enumerate(zip(*ranks)):
        assert len(a) == len(b) == 2 and not set(a) & set(b)
        assert a + b == list(single)[step]
    # A batch that does not divide: filled from the start of the epoch's order.
    odd = ShardedBatchSampler(12, 5, 0, 0, 1, 2)
    assert odd.part == 3 and odd.global_batch(0)[5] == odd.order[0]
    assert 'does not divide' in odd.describe()
    # Resuming at step 1 yields the rest of the epoch.
    assert list(ShardedBatchSampler(10, 4, 3, 2, 1, 2, start_step=1)) == ranks[1][1:]


def test_frame_cache_is_built_once_by_concurrent_readers(tmp_path):
    import threading

    from volmap_ros.config import load_preset
    from volmap_ros.data.cache import cached_frames
    from volmap_ros.data.toy import toy_frames

    frames = toy_frames(load_preset('cocoon'), 2, seed=4, ground_points=200)
    builds = []

    def build():
        builds.append(1)
        time.sleep(0.3)  # the other reader arrives while this one builds
        return frames

    path = tmp_path / 'cache' / 'train_frames.npz'
    results = []
    readers = [threading.Thread(target=lambda: results.append(cached_frames(path, 'k1', build)))
               for _ in range(2)]
    for reader in readers:
        reader.start()
    for reader in readers:
        reader.join()
    assert len(builds) == 1 and sorted(cached for _, cached in results) == [False, True]
    assert [f.name for f in results[0][0]] == [f.name for f in results[1][0]]
    assert not list(path.parent.glob('*.tmp*'))
    assert cached_frames(path, 'k2', build)[1] is False and len(builds) == 2  # another key


def test_simulated_frames_are_cached_in_shards_shared_by_ranks(tmp_path):
    from volmap_ros.config import load_preset
    from volmap_ros.data.run_frames import frames_for, shard_specs
    from volmap_ros.data.sources import open_source, SourceOptions

    assert shard_specs(['sim:1-5:2', 'toy:1'], 2) == ['sim:1-2:2', 'sim:3-4:2', 'sim:5:2',
                                                      'toy:1']
    assert shard_specs(['sim:1,3,4,9'], 3) == ['sim:1,3,4', 'sim:9']
    config, options = load_preset('cocoon'), SourceOptions(workers=1)
    cache = tmp_path / 'run' / 'train_frames.npz'
    # Rank 1 of 2 simulates its shard (1) first, then shards 0 and 2 (nobody else is running).
    frames = frames_for(['sim:1000-1002:1'], config, cache, options, 'cocoon',
                        rank=1, world_size=2, seeds_per_shard=1)
    assert [f.name for f in frames] == ['sim:1000/0', 'sim:1001/0', 'sim:1002/0']
    shards = sorted(p.name for p in (tmp_path / 'run' / 'train_frames').glob('*.npz'))
    assert shards == ['shard-00000.npz', 'shard-00001.npz', 'shard-00002.npz']
    # Rank 0 then finds every shard: nothing is simulated again; the frames are the same.
    again = frames_for(['sim:1000-1002:1'], config, cache, options, 'cocoon',
                       rank=0, world_size=2, seeds_per_shard=1)
    assert [f.name for f in again] == [f.name for f in frames]
    assert (again[2].points.xyz == frames[2].points.xyz).all()
    # The shard folder is a cache: source too.
    assert len(list(open_source(f'cache:{tmp_path / "run" / "train_frames"}', config))) == 3


def test_cuda_without_a_gpu_is_refused(tmp_path, capsys):
    if torch.cuda.is_available():
        pytest.skip('this machine has a GPU')
    assert cli.main(['train', *TINY, '--epochs', '1', '--device', 'cuda', '--quiet',
                     '--output', str(tmp_path / 'cuda')]) == 2
    assert 'no CUDA device' in capsys.readouterr().err


def test_kill_and_resume_reaches_the_same_weights(tmp_path):
    """SIGTERM a run mid-epoch, --resume it: the same weights, bit for bit, as a straight run."""
    killed = tmp_path / 'killed'
    command = [sys.executable, '-m', 'volmap_ros.cli', 'train', *TINY, '--epochs', '4',
               '--checkpoint-every', '1', '--output', str(killed), '--quiet']
    process = subprocess.Popen(command, cwd=REPO, env=_env(), stdout=subprocess.PIPE,
                               stderr=subprocess.STDOUT, text=True)
    try:
        deadline = time.monotonic() + 60
        while not (killed / 'last.pt').exists() and process.poll() is None:
            assert time.monotonic() < deadline, 'no checkpoint after 60 s'
            time.sleep(0.05)
        process.send_signal(signal.SIGTERM)
        output, _ = process.communicate(timeout=60)
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
    assert process.returncode == 128 + signal.SIGTERM, output
    assert 'stopped by SIGTERM' in output
    state = load_checkpoint(killed / 'last.pt')['extra']
    stopped_at = state['epoch'] * state['steps_per_epoch'] + state['step']
    assert 0 < stopped_at < 4 * state['steps_per_epoch'], 'the signal came after the run'
    assert set(state['rng']) >= {'torch', 'numpy', 'python'}
    assert state['training']['version'] and state['training']['torch']

    assert cli.main(['train', *TINY, '--epochs', '4', '--output', str(killed), '--quiet',
                     '--resume', str(killed / 'last.pt')]) == 0
    straight = tmp_path / 'straight'
    assert cli.main(['train', *TINY, '--epochs', '4', '--output', str(straight),
                     '--quiet']) == 0
    a = load_checkpoint(killed / 'last.pt')
    b = load_checkpoint(straight / 'last.pt')
    assert a['extra']['epoch'] == 3
    for name, tensor in b['state_dict'].items():
        assert torch.equal(a['state_dict'][name], tensor), name
    assert ([h['loss'] for h in a['extra']['history']]
            == [h['loss'] for h in b['extra']['history']])
    assert a['extra']['training']['samples_seen'] == b['extra']['training']['samples_seen']


@pytest.mark.slow
def test_torchrun_two_ranks_on_cpu(tmp_path):
    """torchrun --nproc_per_node 2 (gloo): disjoint frames, equal gradients, rank 0 writes."""
    out, trace = tmp_path / 'ddp', tmp_path / 'trace'
    command = [sys.executable, '-m', 'torch.distributed.run', '--standalone',
               '--nproc_per_node', '2', '-m', 'volmap_ros.cli', 'train', *TINY, '--epochs', '2',
               '--output', str(out), '--trace', str(trace)]
    done = subprocess.run(command, cwd=REPO, env=_env(), capture_output=True, text=True,
                          timeout=180)
    log = done.stdout + done.stderr
    assert done.returncode == 0, log[-4000:]
    assert 'world size 2, rank 0: frames 0-1, rank 1: frames 2-3' in log
    assert log.count('train: ') == 1 and log.count('epoch 1; loss') == 1  # rank 0 alone logs
    ranks = [json.loads((trace / f'rank{r}.json').read_text()) for r in (0, 1)]
    epochs = [[s for s in r['steps'] if 'frames' in s] for r in ranks]
    grads = [[s['grad'] for s in r['steps'] if 'grad' in s] for r in ranks]
    for e0, e1 in zip(*epochs):
        seen0, seen1 = sum(e0['frames'], []), sum(e1['frames'], [])
        assert len(seen0) == len(seen1) == 6 and not set(seen0) & set(seen1)
    assert len(grads[0]) == 2 * 3 and grads[0] == grads[1]  # all-reduced: the same on both
    assert ranks[0]['weights'] == ranks[1]['weights']
    checkpoint = torch.load(out / 'last.pt', map_location='cpu', weights_only=True)
    assert checkpoint['extra']['training']['world_size'] == 2
    # The global count: 2 epochs of 3 global batches of 4 (2 per rank).
    assert checkpoint['extra']['training']['samples_seen'] == 2 * 12
    assert checkpoint['extra']['epoch'] == 1
    assert sorted(p.name for p in Path(out).glob('*.pt')) == ['best.pt', 'last.pt', 'model.pt']


@pytest.fixture(scope='module')
def two_drives(tmp_path_factory):
    """Two short simulated cocoon drives, runs/a/drive and runs/b/drive."""
    from volmap_ros.config import load_preset
    from volmap_ros.sim import Simulator
    from volmap_ros.sim.bag import write_sim_bag

    config = load_preset('cocoon')
    root = tmp_path_factory.mktemp('runs')
    for name, seed in (('a', 1003), ('b', 1004)):
        write_sim_bag(root / name / 'drive', config, list(Simulator(config, None, seed).frames(2)))
    return root


def test_bag_sources_from_a_glob_and_a_list_file(two_drives, tmp_path):
    from volmap_ros.config import load_preset
    from volmap_ros.data.frames import DataSourceError
    from volmap_ros.data.sources import open_source

    config = load_preset('cocoon')
    by_glob = list(open_source(f'bag:{two_drives}/*/drive', config))
    listing = tmp_path / 'drives.txt'
    listing.write_text(f'# two drives\n{two_drives}/a/drive\n\n{two_drives}/b/drive\n')
    by_list = list(open_source(f'bag:@{listing}', config))
    assert len(by_glob) == len(by_list) == 4
    assert [f.name for f in by_glob] == [f.name for f in by_list]
    with pytest.raises(DataSourceError, match='matches nothing'):
        open_source(f'bag:{two_drives}/*/nothing', config)
    with pytest.raises(DataSourceError, match='cannot read the list file'):
        open_source(f'bag:@{tmp_path / "missing.txt"}', config)


def test_segment_many_bags_in_worker_processes(two_drives, tmp_path, capsys):
    # the numpy point stages, as the node tests (helpers.PIPELINE_PARAMS): no worker pays
    # numba's import and cache load
    out = tmp_path / 'labelled'
    numpy_eager = ['-p', 'model.backend:=eager', '-p', 'pipeline.kernels:=numpy']
    code = cli.main(['segment-bag', f'{two_drives}/*/drive', str(out), '--workers', '2',
                     '--threads', '1', *numpy_eager, '--quiet'])
    lines = capsys.readouterr().out.splitlines()
    assert code == 0, lines
    assert sorted(line.split(':')[0] for line in lines[:2]) == [
        f'wrote {out / "a" / "drive"}', f'wrote {out / "b" / "drive"}']
    assert lines[2].startswith('total: 2 of 2 bags segmented, 4 cycles')
    assert (out / 'a' / 'drive' / 'metadata.yaml').is_file()
    # Again without --overwrite: both bags fail, each named, and the status says so (each bag
    # builds its pipeline before it finds its output: eager, else two OpenVINO precision
    # measurements for nothing).
    assert cli.main(['segment-bag', f'{two_drives}/*/drive', str(out), *numpy_eager,
                     '--quiet']) == 1
    captured = capsys.readouterr()
    assert captured.err.count('exists (use --overwrite') == 2 and '2 failed' in captured.out
