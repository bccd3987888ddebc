"""Large clouds over DDS with the shipped Fast DDS profile: HDL-64E-sized clouds (120 k points,
2.6 MB) best effort at 10 Hz, the segmenter's default input QoS, sender and receiver in two
processes on one host.

With Fast DDS' built-in transports 7 of 50 such clouds arrived on loopback (the rest lost as UDP
fragments); with ``config/fastdds_large_clouds.xml`` all do. 3 s here for the suite's budget;
``volmap soak --minutes 0.5 --rate 10`` is the 30 s run through the segmenter itself.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from helpers import REPO
from volmap_ros.config import config_dir

pytestmark = [pytest.mark.ros, pytest.mark.slow]

SECONDS = 3.0
RATE = 10.0
POINTS = 120_000


def test_shipped_profile_delivers_large_clouds(ros_environment):
    profile = config_dir() / 'fastdds_large_clouds.xml'
    assert profile.is_file()
    env = {**os.environ, 'FASTDDS_DEFAULT_PROFILES_FILE': str(profile),
           'FASTRTPS_DEFAULT_PROFILES_FILE': str(profile)}
    check = [sys.executable, '-m', 'volmap_ros.ros.dds_check']
    receiver = subprocess.Popen([*check, 'receive', '--seconds', str(SECONDS), '--rate',
                                 str(RATE)], cwd=REPO, env=env, stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT, text=True)
    try:
        sender = subprocess.run([*check, 'send', '--points', str(POINTS), '--rate', str(RATE),
                                 '--seconds', str(SECONDS)], cwd=REPO, env=env,
                                capture_output=True, text=True, timeout=120)
        out, _ = receiver.communicate(timeout=120)
    finally:
        if receiver.poll() is None:
            receiver.kill()
    assert sender.returncode == 0, sender.stderr[-2000:]
    sent = json.loads(sender.stdout.strip().splitlines()[-1])
    got = json.loads(out.strip().splitlines()[-1])
    assert sent['sent'] == int(SECONDS * RATE)
    assert got['received'] >= 0.99 * sent['sent'], (sent, got)
    assert got['dds_lost'] == 0, got
