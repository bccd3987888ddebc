"""``volmap compare`` on tiny models and frames: the table with all its columns, and the
interleaved timing (every model the same number of cycles, the order rotating)."""

from __future__ import annotations

import json

from peer_fixtures import register
import pytest
import torch

from volmap_ros import cli
from volmap_ros.benchmark import time_interleaved
from volmap_ros.config import config_to_dict, load_preset
from volmap_ros.learning.comparison import PAPER_KITTI
from volmap_ros.model import save_checkpoint, VolMapNet, VolMapNetConfig
from volmap_ros.peers import make_peer


class _Result:
    timings_ms = {'inference': 1.0}


class _Recorder:
    def __init__(self, name, calls):
        self.name, self.calls = name, calls

    def segment_messages(self, frame):
        self.calls.append((self.name, frame['n']))
        return _Result()


def test_timing_is_interleaved_round_robin():
    calls = []
    pipelines = {name: _Recorder(name, calls) for name in ('a', 'b', 'c')}
    samples = time_interleaved(pipelines, [{'n': 0}, {'n': 1}], cycles=4, warmup=1)
    assert {name: len(s['total']) for name, s in samples.items()} == {'a': 4, 'b': 4, 'c': 4}
    assert all(len(s['inference']) == 4 for s in samples.values())
    # Each cycle runs every model once on the same frame; the first one rotates.
    assert [c[0] for c in calls[:6]] == ['a', 'b', 'c', 'b', 'c', 'a']
    assert [c[1] for c in calls[:6]] == [0, 0, 0, 1, 1, 1]


@pytest.fixture()
def checkpoints(tmp_path):
    register()
    config = load_preset('cocoon')
    torch.manual_seed(0)
    volmap = VolMapNet(VolMapNetConfig(in_channels=config.grid.channels, widths=(4, 4, 4, 4)))
    peer = make_peer('tinybev', config)
    paths = {}
    for name, model in (('volmap', volmap.eval()), ('tiny', peer.eval())):
        paths[name] = tmp_path / f'{name}.pt'
        save_checkpoint(paths[name], model, class_names=config.class_names,
                        rig=config_to_dict(config))
    return paths


def test_compare_writes_the_table_with_all_columns(tmp_path, checkpoints, capsys, monkeypatch):
    # A CPU without bf16 or int8 (injected): auto has nothing to measure, so its row is fp32.
    monkeypatch.setattr('volmap_ros.inference.cpu_precisions', lambda: ())
    out_json, out_md = tmp_path / 'cmp.json', tmp_path / 'cmp.md'
    code = cli.main(['compare', '--preset', 'cocoon', '--checkpoint',
                     f'volmap={checkpoints["volmap"]}', '--checkpoint',
                     f'tiny={checkpoints["tiny"]}', '--data', 'toy:1:2', '--data', 'toy:2:1',
                     '--engines', 'eager,openvino', '--precisions', 'fp32,auto',
                     '--cycles', '2', '--warmup', '0',
                     '--timing-frames', '1', '--threads', '1', '--pause-ms', '0',
                     '--json', str(out_json),
                     '--markdown', str(out_md)])
    assert code == 0
    document = json.loads(out_json.read_text())
    assert list(document['accuracy']) == ['toy:1:2', 'toy:2:1']
    for rows in document['accuracy'].values():
        assert [r['model'] for r in rows] == ['volmap', 'tiny', 'geometric']
        for row in rows:
            assert set(row['iou']) == set(document['class_names'])
            assert row['frames'] == (2 if rows is document['accuracy']['toy:1:2'] else 1)
    assert document['precisions'] == ['fp32', 'auto']
    # VolMap on OpenVINO at each precision asked for; the peers and eager PyTorch at fp32, once.
    latency = {(r['model'], r['backend'], r['precision']): r for r in document['latency']}
    assert set(latency) == {('volmap', 'eager', 'fp32'), ('volmap', 'openvino', 'fp32'),
                            ('volmap', 'openvino', 'auto'), ('tiny', 'eager', 'fp32'),
                            ('tiny', 'openvino', 'fp32'), ('geometric', 'numpy', 'fp32')}
    assert all(r['cycles'] == 2 for r in latency.values())
    assert latency['volmap', 'eager', 'fp32']['ratio_to_volmap'] == 1.0
    assert latency['volmap', 'openvino', 'fp32']['ratio_to_volmap'] == 1.0
    assert latency['tiny', 'eager', 'fp32']['ratio_to_volmap'] > 0
    assert 'projection' in latency['tiny', 'eager', 'fp32']['stages_ms']
    auto = latency['volmap', 'openvino', 'auto']
    assert auto['engine'] == 'openvino' and auto['decision'].startswith('precision fp32 (auto)')
    assert 'decision' not in latency['volmap', 'openvino', 'fp32']
    assert auto['ratio_to_volmap'] == pytest.approx(
        auto['median_ms'] / latency['volmap', 'openvino', 'fp32']['median_ms'])
    assert [r['model'] for r in document['paper']['rows']] == [r[0] for r in PAPER_KITTI['rows']]
    markdown = out_md.read_text()
    assert '| model | car | van | truck | pedestrian | cyclist | mIoU objects |' in markdown
    assert '| tiny | eager |' in markdown and 'SqueezeSeg-mod' in markdown
    assert '| volmap | openvino (auto) |' in markdown
    assert 'full cycle' in capsys.readouterr().out


def test_compare_names_a_bad_precision(capsys):
    assert cli.main(['compare', '--preset', 'cocoon', '--precisions', 'fp16']) == 2
    assert "--precisions 'fp16': choose from auto, fp32, bf16, int8" in capsys.readouterr().err


def test_compare_peer_options_name_their_row(checkpoints, capsys):
    base = ['compare', '--preset', 'cocoon', '--checkpoint', f'tiny={checkpoints["tiny"]}',
            '--data', 'toy:1:1']
    assert cli.main(base + ['--peer-option', 'nope:crf=false']) == 2
    assert "--peer-option: no --checkpoint row named ['nope']" in capsys.readouterr().err
    assert cli.main(base + ['--peer-option', 'crf=false']) == 2
    assert "--peer-option 'crf=false': expected NAME:KEY=VALUE" in capsys.readouterr().err
