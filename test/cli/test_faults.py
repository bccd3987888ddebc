"""The fault suite of issue 10, smoke-sized: nothing lost, nothing silent.

Every command fails with one line and a non-zero status, never a traceback; no step destroys
anything before the inputs are checked; bags carry CRCs and a flipped byte is found; damaged bags
can be salvaged; impossible values are refused with the name of the parameter.
"""

from __future__ import annotations

import os
from pathlib import Path
import shutil
from types import SimpleNamespace

import numpy as np
import pytest
import torch

from helpers import file_size_limit, PIPELINE_PARAMS
from volmap_ros.arrivals import ArrivalMonitor
from volmap_ros.bagio import bag_files, iter_messages, ReadStatus, STAGING_PREFIX
from volmap_ros.cli import main as volmap
from volmap_ros.config import (apply_overrides, config_to_dict, ConfigError, load_preset,
                               parse_parameter_value)
from volmap_ros.errors import VolmapError
from volmap_ros.fusion import SensorFrontend
from volmap_ros.mcap_check import add_crcs, BagFormatError, scan_mcap
from volmap_ros.model import load_model, save_checkpoint, VolMapNet, VolMapNetConfig, WeightsError
from volmap_ros.pointcloud import CloudFormatError, INT8, read_points
from volmap_ros.sim.bag import write_sim_bag
from volmap_ros.sim.scene import SceneConfig
from volmap_ros.sim.sequence import Simulator

FRAMES = 12
"""Enough frames for several 1 MiB chunks."""


@pytest.fixture(scope='module')
def bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    config = load_preset('cocoon')
    path = tmp_path_factory.mktemp('faults') / 'drive'
    write_sim_bag(path, config, Simulator(config, SceneConfig(density=0.5), seed=3).frames(FRAMES))
    return path


def copy_bag(bag: Path, to: Path) -> Path:
    shutil.copytree(bag, to)
    return to


def mcap_of(path: Path) -> Path:
    (mcap,) = bag_files(path)
    return mcap


def one_line_failure(capsys: pytest.CaptureFixture, argv: list[str], status: int = 2,
                     match: str = '') -> str:
    """Run ``volmap argv`` here: it must return ``status`` with one stderr line (no
    traceback), naming ``match``."""
    assert volmap([*argv, '-q']) == status
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert err[0].startswith(f'volmap {argv[0]}: ') and match in err[0], err[0]
    return err[0]


# --------------------------------------------------------------------------- data loss

def test_input_is_never_the_output(bag, tmp_path, capsys):
    same = copy_bag(bag, tmp_path / 'in')
    before = sorted(p.name for p in same.iterdir())
    one_line_failure(capsys, ['segment-bag', str(same), str(same), '--overwrite'],
                     match='overwrite the input')
    one_line_failure(capsys, ['segment-bag', str(same), str(tmp_path / 'in' / '..' / 'in'),
                              '--overwrite'], match='overwrite the input')
    one_line_failure(capsys, ['segment-bag', str(same), str(same / 'inner')],
                     match='overwrite the input')
    assert sorted(p.name for p in same.iterdir()) == before


def test_missing_input_leaves_the_output(tmp_path, capsys):
    out = tmp_path / 'out'
    out.mkdir()
    (out / 'keep').write_text('x')
    one_line_failure(capsys, ['segment-bag', str(tmp_path / 'missing'), str(out), '--overwrite'],
                     match='no such bag')
    assert (out / 'keep').read_text() == 'x'


def test_full_disk_keeps_the_old_output(bag, tmp_path, weights_path, capsys):
    """A write that fails part way (file size limit: what a full disk does) leaves OUT as it
    was and no staging folder."""
    out = copy_bag(bag, tmp_path / 'old')
    before = (out / 'drive.mcap').read_bytes()
    with file_size_limit(400000):
        code = volmap(['segment-bag', str(bag), str(out), '--overwrite', '--weights',
                       str(weights_path), *PIPELINE_PARAMS, '-q'])
    err = capsys.readouterr().err
    assert code == 2, err
    assert err.strip().count('\n') == 0 and 'could not be written' in err
    assert 'Traceback' not in err
    assert (out / 'drive.mcap').read_bytes() == before
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(STAGING_PREFIX)]


def test_unwritable_outputs(bag, tmp_path, capsys):
    afile = tmp_path / 'afile'
    afile.write_text('')
    one_line_failure(capsys, ['segment-bag', str(bag), str(afile / 'out')],
                     match='is not a folder')
    one_line_failure(capsys, ['segment-bag', str(bag), str(afile), '--overwrite'],
                     match='not a folder')
    one_line_failure(capsys, ['simulate', '--frames', '1', '--out', str(afile / 'x')],
                     match='is not a folder')
    if os.geteuid() != 0:  # root writes into read-only folders
        readonly = tmp_path / 'ro'
        readonly.mkdir(mode=0o555)
        one_line_failure(capsys, ['simulate', '--frames', '1', '--out', str(readonly / 'x')],
                         match='not writable')


# --------------------------------------------------------------------------- damaged bags

@pytest.mark.parametrize('percent', [50, 90])
def test_truncated_bag(bag, tmp_path, capsys, weights_path, percent):
    damaged = copy_bag(bag, tmp_path / 'cut')
    mcap = mcap_of(damaged)
    os.truncate(mcap, mcap.stat().st_size * percent // 100)
    # the network as the other tests run it (PIPELINE_PARAMS): the damage is under test here
    weights = ['--weights', str(weights_path)]
    eager = [*weights, '--backend', 'eager']
    line = one_line_failure(capsys, ['segment-bag', str(damaged), str(tmp_path / 'o'), *weights,
                                     *PIPELINE_PARAMS], match='truncated at byte')
    assert '--salvage' in line
    assert not (tmp_path / 'o').exists()
    one_line_failure(capsys, ['evaluate', '--data', f'bag:{damaged}', *eager],
                     match='truncated at byte')
    assert volmap(['check-bag', str(damaged), '-q']) == 1
    assert 'DAMAGED' in capsys.readouterr().out
    if percent != 90:
        return
    # --salvage: what can be read is segmented, OUT is a sound bag, exit status 3
    assert volmap(['segment-bag', str(damaged), str(tmp_path / 'o'), *weights, *PIPELINE_PARAMS,
                   '--salvage', '-q']) == 3
    assert 'salvaged' in capsys.readouterr().err
    assert volmap(['check-bag', str(tmp_path / 'o'), '-q']) == 0
    out = capsys.readouterr().out
    assert 'CRC: ok' in out and '/volmap/labels' in out
    assert volmap(['evaluate', '--data', f'bag:{damaged}', *eager, '--salvage', '-q']) == 3
    assert 'scored the' in capsys.readouterr().err


def test_bags_that_are_not_bags(tmp_path, bag, capsys):
    (tmp_path / 'empty').mkdir()
    no_meta = copy_bag(bag, tmp_path / 'nometa')
    (no_meta / 'metadata.yaml').unlink()
    bad_meta = copy_bag(bag, tmp_path / 'badmeta')
    (bad_meta / 'metadata.yaml').write_text('rosbag2_bagfile_information: [oops\n')
    not_meta = copy_bag(bag, tmp_path / 'notmeta')
    (not_meta / 'metadata.yaml').write_text('hello: 1\n')
    for path, match in ((tmp_path / 'empty', 'no metadata.yaml'),
                        (no_meta, 'no metadata.yaml'), (bad_meta, 'unreadable'),
                        (not_meta, 'not rosbag2 metadata')):
        one_line_failure(capsys, ['segment-bag', str(path), str(tmp_path / 'o')], match=match)
        one_line_failure(capsys, ['check-bag', str(path)], match=match)
    for path in (tmp_path / 'empty', bad_meta, not_meta):
        one_line_failure(capsys, ['evaluate', '--data', f'bag:{path}', '--backend', 'eager'])


def test_written_bags_carry_crcs(bag, capsys):
    from mcap.stream_reader import StreamReader

    with open(mcap_of(bag), 'rb') as stream:   # the mcap library agrees: every CRC right
        records = list(StreamReader(stream, validate_crcs=True).records)
    assert records
    report = scan_mcap(mcap_of(bag))
    assert report.chunks >= 3 and report.crc_chunks == report.chunks
    assert report.crc == 'ok' and not report.problems
    assert volmap(['check-bag', str(bag), '-q']) == 0
    out = capsys.readouterr().out
    assert 'CRC: ok' in out and f'/lidar/s1/points{" " * 10}' in out.replace('  ', ' ' * 2)


def test_every_byte_flip_is_found(bag, tmp_path, capsys):
    """12 flips spread over the file (chunks, indexes, summary, footer): check-bag finds every
    one, and reading the bag fails instead of returning a changed message."""
    size = mcap_of(bag).stat().st_size
    offsets = [8 + (size - 20) * k // 11 for k in range(12)]
    for offset in offsets:
        damaged = copy_bag(bag, tmp_path / f'flip{offset}')
        mcap = mcap_of(damaged)
        data = bytearray(mcap.read_bytes())
        data[offset] ^= 0x40
        mcap.write_bytes(bytes(data))
        assert volmap(['check-bag', str(damaged), '--no-decode', '-q']) == 1, offset
        assert 'DAMAGED' in capsys.readouterr().out
        with pytest.raises(BagFormatError):
            list(iter_messages(damaged))


def test_add_crcs_is_idempotent(bag, tmp_path):
    again = copy_bag(bag, tmp_path / 'again')
    before = mcap_of(again).read_bytes()
    add_crcs(mcap_of(again))
    assert mcap_of(again).read_bytes() == before


def test_salvage_skips_a_bad_chunk_only(bag, tmp_path):
    damaged = copy_bag(bag, tmp_path / 'chunk')
    mcap = mcap_of(damaged)
    data = bytearray(mcap.read_bytes())
    data[200] ^= 0x01   # inside the first chunk's records
    mcap.write_bytes(bytes(data))
    status = ReadStatus()
    messages = list(iter_messages(damaged, salvage=True, status=status))
    total = sum(scan_mcap(mcap_of(bag)).counts.values())
    assert 0 < len(messages) < total
    assert status.salvaged and 'CRC mismatch' in status.damage
    times = [m.log_time_ns for m in messages]
    assert times == sorted(times)


# --------------------------------------------------------------------------- arguments

@pytest.mark.parametrize('argv', [
    ['evaluate', '--max-frames', '-1'], ['evaluate', '--bev-frame', '-2'],
    ['evaluate', '--threads', '-1'], ['evaluate', '--workers', '-1'],
    ['evaluate', '--frames-per-seed', '0'], ['evaluate', '--density', 'abc'],
    ['evaluate', '--sensors', 'S9'], ['evaluate', '--preset', 'nope'],
    ['evaluate', '--data', 'nope:1'], ['evaluate', '--data', 'bag:/no/such/bag'],
    ['evaluate', '--weights', '/no/such.pt'], ['evaluate', '--json', '/dev/null/x.json'],
    ['train', '--data', 'toy:1:2', '--epochs', '0'], ['train', '--data', 'toy:1:2', '--lr', 'nan'],
    ['train', '--data', 'toy:1:2', '--lr', '-1'],
    ['train', '--data', 'toy:1:2', '--batch-size', '0'],
    ['train', '--data', 'toy:1:2', '--momentum', '1.5'],
    ['train', '--data', 'toy:1:2', '--weight-decay', '-1'],
    ['train', '--data', 'toy:1:2', '--mirror-p', '2'],
    ['train', '--data', 'toy:1:2', '--drop-sensor-p', '-0.1'],
    ['train', '--data', 'toy:1:2', '--loader-workers', '-1'],
    ['train', '--data', 'toy:1:2', '--stop-after', '-1'],
    ['train', '--data', 'toy:1:2', '--max-minutes', 'inf'],
    ['train', '--data', 'toy:1:2', '--widths', '8,16'],
    ['train', '--data', 'toy:1:2', '--resume', '/no/last.pt'],
    ['train', '--data', 'toy:1:2', '--init', '/no/init.pt'],
    ['train', '--data', 'toy:1:2', '--output', '/dev/null/x'],
    ['train', '--data', 'toy:1:2', '--density', '2'],
    ['train', '--data', 'nope:1'], ['train', '--data', 'toy:1:2', '--preset', 'nope'],
])
def test_bad_arguments_fail_in_one_line(argv, capsys):
    one_line_failure(capsys, argv)


def test_evaluate_scoring_nothing_fails(bag, capsys, weights_path):
    one_line_failure(capsys, ['evaluate', '--data', f'bag:{bag}', '--weights', str(weights_path),
                              '--max-frames', '-1'], match='--max-frames')


def test_unreadable_weights_are_one_line(tmp_path, capsys):
    broken = tmp_path / 'broken.pt'
    broken.write_bytes(b'PK\x03\x04 not a zip')
    line = one_line_failure(capsys, ['evaluate', '--weights', str(broken)],
                            match='not a readable checkpoint')
    assert len(line) < 400


def test_non_finite_weights_are_refused(tmp_path):
    config = load_preset('cocoon')
    model = VolMapNet(VolMapNetConfig(in_channels=4, num_classes=6, widths=(4, 8, 8, 8)))
    with torch.no_grad():
        next(model.parameters())[0].fill_(float('nan'))
    path = tmp_path / 'nan.pt'
    save_checkpoint(path, model, class_names=config.class_names,
                    rig=config_to_dict(config))
    with pytest.raises(WeightsError, match='NaN/Inf'):
        load_model(path)


# --------------------------------------------------------------------------- values

def test_overflow_in_the_transform_is_dropped():
    config = apply_overrides(load_preset('cocoon'),
                             ['sensors.S1.rotation_rpy_deg:=[0.0, 0.0, 45.0]'])
    frontend = SensorFrontend(config.sensor('S1'), 0)
    cloud = np.zeros(3, [('x', '<f4'), ('y', '<f4'), ('z', '<f4')])
    cloud['x'] = [1.0, 3e38, 3e38]
    cloud['y'] = [1.0, 3e38, 0.0]
    result = frontend.to_vehicle(cloud)
    assert np.isfinite(result.points.xyz).all()
    assert len(result.points) == 2 and result.dropped_nonfinite == 1  # (3e38, 0) stays finite


def test_every_decoder_failure_is_a_cloud_format_error():
    field = SimpleNamespace(name='x', offset=0, datatype=INT8, count=2 ** 31)
    msg = SimpleNamespace(height=1, width=0, fields=[field], is_bigendian=False,
                          point_step=2 ** 32, row_step=0, data=b'')
    with pytest.raises(CloudFormatError):
        read_points(msg, require_xyz=False)
    assert issubclass(CloudFormatError, VolmapError) and issubclass(CloudFormatError, ValueError)


@pytest.mark.parametrize('assignment, name', [
    ('output.log_period:=-5', 'output.log_period'),
    ('output.slow_cycle_ms:=-1', 'output.slow_cycle_ms'),
    ('sync.tolerance:=1e9', 'sync.tolerance'), ('sync.timeout:=abc', 'sync.timeout'),
    ('sync.max_age:=0', 'sync.max_age'), ('qos.depth:=100000', 'qos.depth'),
    ('model.threads:=-1', 'model.threads'), ('grid.cell_size:=0.001', 'grid.cell_size'),
    ('sensors.S1.topic:=/bad topic', 'sensors.S1.topic'),
    ('sensors.S1.topic:=/lidar/9/points', 'sensors.S1.topic'),
    ('output.topic:=//x', 'output.topic'), ('sensors.names:=[S1, S1]', 'sensors.names'),
    ('sensors.S2.translation:=[0.0, 0.0, 1.0e9]', 'sensors.S2.translation'),
    ('sensors.S2.vertical_angles_deg:=[-100.0, 0.0]', 'sensors.S2.vertical_angles_deg'),
])
def test_impossible_parameters_name_themselves(assignment, name):
    with pytest.raises(ConfigError, match=name.replace('[', r'\[')):
        apply_overrides(load_preset('cocoon'), [assignment])


def test_parameter_values_parse_as_ros_does():
    assert parse_parameter_value('a', '1e9') == 1e9
    assert parse_parameter_value('a', 'abc') == 'abc'
    assert parse_parameter_value('a', '[1, 2]') == [1, 2]


def test_command_line_overrides_are_read():
    from volmap_ros.ros.parameters import command_line_overrides

    argv = ['seg', '--ros-args', '--params-file', 'p.yaml', '-p', 'sync.timeout:=abc', '-p',
            'other_node:qos.depth:=3', '--param', 'volmap_segmenter:qos.depth:=4']
    assert command_line_overrides(argv, 'volmap_segmenter') == {'sync.timeout': 'abc',
                                                                'qos.depth': '4'}


def test_wrong_frame_warning_is_clipped():
    from volmap_ros.arrivals import admit_cloud

    pipeline = SimpleNamespace(config=load_preset('cocoon'))
    msg = SimpleNamespace(header=SimpleNamespace(frame_id='f' * 100_000))
    admission = admit_cloud(pipeline, 'S1', msg)
    ((kind, text),) = admission.problems
    assert kind == 'wrong_frame' and len(text) < 400 and '100002 characters' in text


def test_stamp_gaps_count_lost_clouds():
    monitor = ArrivalMonitor(['S1'])
    period = 100_000_000
    stamps = [i * period for i in range(10)] + [13 * period, 14 * period]
    lost = [monitor.add('S1', s) for s in stamps]
    assert sum(lost) == 3 and monitor.lost['S1'] == 3 and monitor.arrived['S1'] == 12
    assert monitor.expected_hz('S1') == pytest.approx(10.0)
    assert monitor.add('S1', 0) == 0   # time went back (a bag loop): no loss counted
    assert monitor.add('S1', 600 * period) == 0 and monitor.outages['S1'] == 0


def test_interrupted_write_leaves_the_old_bag_or_nothing(bag, tmp_path):
    from volmap_ros.bagio import open_writer

    old = copy_bag(bag, tmp_path / 'old')
    before = mcap_of(old).read_bytes()
    for path in (old, tmp_path / 'new'):
        with pytest.raises(KeyboardInterrupt):
            with open_writer(path, overwrite=True) as writer:
                writer.add_topic('/x', 'std_msgs/msg/String')
                raise KeyboardInterrupt   # Ctrl-C half way
    assert mcap_of(old).read_bytes() == before
    assert not (tmp_path / 'new').exists()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(STAGING_PREFIX)]


@pytest.mark.parametrize('argv', [['train', '--data', 'toy:1:1', '--epochs', 'abc'],
                                  ['evaluate', '--max-frames'], ['train'], ['nope']])
def test_unparsable_options_are_one_line(argv, capsys):
    with pytest.raises(SystemExit) as exit_info:
        volmap(argv)
    assert exit_info.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith('volmap') and '--help' in err[0], err
