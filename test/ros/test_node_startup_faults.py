"""The segmenter refuses bad settings at start-up with one line and exit status 1, never a
traceback: duplicate sensor names, invalid topic names, bad params files, a ``-p`` of the wrong
type next to a params file that sets the same parameter, nonsense values, unusable weights."""

from __future__ import annotations

from pathlib import Path
import signal
import subprocess
import time

import pytest
import torch

from volmap_ros.config import config_to_dict, load_preset
from volmap_ros.model import save_checkpoint, VolMapNet, VolMapNetConfig

pytestmark = [pytest.mark.ros]


def start(capfd: pytest.CaptureFixture[str], *ros_args: str, print_params: bool = True
          ) -> tuple[int, list[str]]:
    """The segmenter in-process (as test_node_params does): (exit status, output lines)."""
    from volmap_ros.ros.segmenter import main

    capfd.readouterr()
    code = main(['segmenter', *(['--print-params'] if print_params else []), '--ros-args',
                 *ros_args])
    out, err = capfd.readouterr()
    return code, (out + err).strip().splitlines()


@pytest.fixture(scope='module')
def files(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    folder = tmp_path_factory.mktemp('params')
    texts = {'ok': '/**:\n  ros__parameters:\n    sync:\n      timeout: 0.06\n',
             'malformed': 'a: [oops\n', 'plain': 'just: text\n'}
    paths = {name: folder / f'{name}.yaml' for name in texts}
    for name, text in texts.items():
        paths[name].write_text(text)
    paths['missing'] = folder / 'missing.yaml'
    config = load_preset('cocoon')
    model = VolMapNet(VolMapNetConfig(in_channels=4, num_classes=6, widths=(4, 8, 8, 8)))
    with torch.no_grad():
        next(model.parameters()).fill_(float('inf'))
    paths['nan_weights'] = folder / 'inf.pt'
    save_checkpoint(paths['nan_weights'], model, class_names=config.class_names,
                    rig=config_to_dict(config))
    return paths


@pytest.mark.parametrize('case, match', [
    (('-p', 'sensors.names:=[S1,S1]'), 'duplicate names'),
    (('-p', 'sensors.S1.topic:=/lidar/1st/points'), 'not a valid ROS topic name'),
    (('-p', 'output.log_period:=-5'), 'output.log_period'),
    (('-p', 'output.slow_cycle_ms:=-1'), 'output.slow_cycle_ms'),
    (('-p', 'sync.tolerance:=1e9'), 'sync.tolerance'),
    (('--params-file', 'ok', '-p', 'sync.timeout:=abc'), 'sync.timeout'),
    (('--params-file', 'malformed'), 'not valid YAML'),
    (('--params-file', 'missing'), 'cannot be read'),
    (('--params-file', 'plain'), 'not a ROS 2 parameters file'),
])
def test_bad_settings_fail_in_one_line(files, capfd, case, match):
    args = [str(files[a]) if a in files else a for a in case]
    status, lines = start(capfd, *args)
    assert status == 1, lines
    assert len(lines) == 1 and 'cannot start' in lines[0] and match in lines[0], lines


def test_non_finite_weights_fail_in_one_line(files, capfd):
    status, lines = start(capfd, '-p', f'model.weights:={files["nan_weights"]}',
                          print_params=False)
    fatal = [line for line in lines if 'FATAL' in line]
    assert status == 1 and len(fatal) == 1 and 'NaN/Inf' in fatal[0], lines
    assert not any('Traceback' in line for line in lines)


def test_ctrl_c_during_the_imports_is_quiet() -> None:
    """SIGINT while the segmenter still imports torch and rclpy (launch's Ctrl-C right after
    start): exit status 0 and no traceback, as after start-up."""
    from helpers import VENV

    process = subprocess.Popen([str(VENV / 'bin' / 'segmenter')], stdout=subprocess.PIPE,
                               stderr=subprocess.STDOUT, text=True)
    time.sleep(0.4)  # the imports take seconds; the interpreter is up within 0.1 s
    process.send_signal(signal.SIGINT)
    output, _ = process.communicate(timeout=60)
    assert process.returncode == 0, output
    assert 'Traceback' not in output and 'KeyboardInterrupt' not in output
