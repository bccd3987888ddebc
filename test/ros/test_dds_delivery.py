"""Large clouds over DDS with the shipped Fast DDS profile: HDL-64E-sized clouds (120 k points,
2.6 MB) best effort at 10 Hz, the segmenter's default input QoS, sender and receiver in two
processes on one host.

With Fast DDS' built-in transports 7 of 50 such clouds arrived on loopback (the rest lost as UDP
fragments); with ``config/fastdds_large_clouds.xml`` all do, and the profile is the sender's
business (docs/node.md, Large clouds over DDS, Both ends): at the sender only, the clouds arrive
at a receiver on Fast DDS' defaults, whose ``dds_lost`` counts what the middleware lost and
never an INT32_MAX-sized artefact. 3 s each here for the suite's budget; ``volmap soak
--minutes 0.5 --rate 10`` is the 30 s run through the segmenter itself.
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
PROFILE_VARIABLES = ('FASTDDS_DEFAULT_PROFILES_FILE', 'FASTRTPS_DEFAULT_PROFILES_FILE')


def deliver(sender_profile: bool, receiver_profile: bool) -> tuple[dict, dict]:
    """``dds_check`` receive and send, each with or without the shipped profile: (sent, got)."""
    profile = str(config_dir() / 'fastdds_large_clouds.xml')
    plain = {k: v for k, v in os.environ.items() if k not in PROFILE_VARIABLES}
    with_profile = {**plain, **dict.fromkeys(PROFILE_VARIABLES, profile)}
    check = [sys.executable, '-m', 'volmap_ros.ros.dds_check']
    receiver = subprocess.Popen(
        [*check, 'receive', '--seconds', str(SECONDS), '--rate', str(RATE)], cwd=REPO,
        env=with_profile if receiver_profile else plain, stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT, text=True)
    try:
        sender = subprocess.run(
            [*check, 'send', '--points', str(POINTS), '--rate', str(RATE), '--seconds',
             str(SECONDS)], cwd=REPO, env=with_profile if sender_profile else plain,
            capture_output=True, text=True, timeout=120)
        out, _ = receiver.communicate(timeout=120)
    finally:
        if receiver.poll() is None:
            receiver.kill()
    assert sender.returncode == 0, sender.stderr[-2000:]
    return (json.loads(sender.stdout.strip().splitlines()[-1]),
            json.loads(out.strip().splitlines()[-1]))


def test_shipped_profile_delivers_large_clouds(ros_environment):
    sent, got = deliver(sender_profile=True, receiver_profile=True)
    assert sent['sent'] == int(SECONDS * RATE)
    assert got['received'] >= 0.99 * sent['sent'], (sent, got)
    assert got['dds_lost'] == 0, got


def test_profile_at_the_sender_only_delivers_large_clouds(ros_environment):
    sent, got = deliver(sender_profile=True, receiver_profile=False)
    assert sent['sent'] == int(SECONDS * RATE)
    assert got['received'] >= 0.99 * sent['sent'], (sent, got)
    assert 0 <= got['dds_lost'] <= sent['sent'] - got['received'], (sent, got)
