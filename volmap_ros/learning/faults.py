"""What ``volmap faults`` runs: the fault cases against the installed package.

Each case makes what it needs in a folder of its own (tiny simulated bags, a random-init
checkpoint, a params file) and checks that the fault is refused or counted as it should be.
Command cases run ``volmap`` as a user would, a subprocess of this interpreter
(``python -m volmap_ros.cli``), and hold when the command refuses in one line with its exit
status and every input is byte for byte as it was; counter cases call the core functions with
the events that were seen to break them (INT32_MAX-sized, steady loss). No DDS: the node's
cases are the tests'.

A case returns a short account of what it saw, or raises :class:`CaseFailed` (any other
exception fails the case too, with its message).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
import hashlib
import io
import os
from pathlib import Path
import shutil
import struct
import subprocess
import sys
import time
from typing import Callable, Sequence

import numpy as np

from volmap_ros.arrivals import ArrivalMonitor, LOSS_WARN_MIN_SENT, LossAlarm, MiddlewareLoss
from volmap_ros.bagio import bag_files, open_writer, STAGING_PREFIX, typestore
from volmap_ros.config import apply_overrides, ConfigError, load_preset
from volmap_ros.errors import VolmapError
from volmap_ros.fusion import drop_far, Points, SensorTransformResult
from volmap_ros.mcap_check import FOOTER_SIZE, MCAP_MAGIC, Opcode, RECORD_HEAD, scan_mcap
from volmap_ros.stamps import NS_PER_S

COMMAND_TIMEOUT_S = 120.0
"""A refusal takes a second; a command still running after this has not refused."""
INT32_MAX = 2**31 - 1
PERIOD_NS = 100_000_000
"""10 Hz, the rigs' sensor rate."""


class CaseFailed(VolmapError):
    """A fault case did not hold; the message says what was seen instead (a result of the
    suite, caught by :func:`run_case`, never the command's own error)."""


def one_line(text: str, limit: int = 300) -> str:
    """``text`` on one line (whitespace runs as one space), its last ``limit`` characters."""
    text = ' '.join(text.split())
    return text if len(text) <= limit else '...' + text[-limit:]


def expect(condition: bool, what: str) -> None:
    """CaseFailed(``what``) unless ``condition``."""
    if not condition:
        raise CaseFailed(what)


@dataclass
class CaseResult:
    """One case's outcome, as ``--json`` writes it."""

    name: str
    area: str
    held: bool
    seconds: float
    detail: str

    def as_dict(self) -> dict[str, object]:
        return asdict(self)


# --------------------------------------------------------------------------- the material

class Workspace:
    """The temporary folder of a run and what several cases share, made once on first use."""

    def __init__(self, root: str | os.PathLike) -> None:
        self.root = Path(root)
        self._bag: Path | None = None

    def folder(self, name: str) -> Path:
        """A fresh folder for case ``name``."""
        path = self.root / name
        path.mkdir(parents=True)
        return path

    def sim_bag(self) -> Path:
        """A one-frame KITTI-rig drive (metadata.yaml and one .mcap), made once."""
        if self._bag is None:
            from volmap_ros.sim.bag import write_sim_bag
            from volmap_ros.sim.scene import SceneConfig
            from volmap_ros.sim.sequence import Simulator

            config = load_preset('kitti')
            self._bag = self.root / 'shared' / 'e2'
            write_sim_bag(self._bag, config,
                          Simulator(config, SceneConfig(density=0.2), seed=1).frames(1))
        return self._bag

    def copy_bag(self, destination: Path) -> Path:
        """A copy of :meth:`sim_bag` at ``destination`` (parents made)."""
        destination.parent.mkdir(parents=True, exist_ok=True)
        return Path(shutil.copytree(self.sim_bag(), destination))


def write_tiny_bag(path: Path) -> Path:
    """A bag of one short string at ``path``: every kind of record of an MCAP in ~2.4 kB."""
    with open_writer(path) as writer:
        writer.add_topic('/t', 'std_msgs/msg/String')
        writer.write('/t', 1000, typestore().types['std_msgs/msg/String'](data='m'))
    return path


def write_random_checkpoint(path: Path) -> Path:
    """A tiny random-init cocoon VolMapNet (widths 2,2,2,2) saved as a checkpoint at ``path``."""
    import torch

    from volmap_ros.config import config_to_dict
    from volmap_ros.model import save_checkpoint, VolMapNet, VolMapNetConfig

    config = load_preset('cocoon')
    torch.manual_seed(0)
    model = VolMapNet(VolMapNetConfig(in_channels=4, num_classes=len(config.class_names),
                                      widths=(2, 2, 2, 2)))
    save_checkpoint(path, model, class_names=config.class_names, rig=config_to_dict(config))
    return path


def fingerprint(path: Path) -> dict[str, str]:
    """Relative path -> sha256 of every file below ``path`` (or of the file ``path``)."""
    files = [path] if path.is_file() else sorted(p for p in path.rglob('*') if p.is_file())
    return {str(f.relative_to(path.parent)): hashlib.sha256(f.read_bytes()).hexdigest()
            for f in files}


def data_end_offset(data: bytes) -> int:
    """Where an MCAP's DataEnd record starts (the footer's summary start, less its size)."""
    footer_at = len(data) - len(MCAP_MAGIC) - FOOTER_SIZE
    (summary_start,) = struct.unpack_from('<Q', data, footer_at + RECORD_HEAD)
    return summary_start - RECORD_HEAD - 4


def reader_rejects(data: bytes) -> bool:
    """Whether the mcap library's stream reader (CRCs checked) fails on the file ``data``."""
    from mcap.stream_reader import StreamReader

    try:
        for _record in StreamReader(io.BytesIO(data), validate_crcs=True).records:
            pass
    except Exception:  # noqa: BLE001 - any failure of the reference reader is a rejection
        return True
    return False


# --------------------------------------------------------------------------- running volmap

def volmap(argv: Sequence[str], cwd: Path, preamble: str = '') -> subprocess.CompletedProcess:
    """``volmap argv`` in ``cwd``, a subprocess of this interpreter; ``preamble`` (Python) runs
    first in that process (a file size limit, say)."""
    command = [sys.executable, '-m', 'volmap_ros.cli', *argv] if not preamble else [
        sys.executable, '-c', f'{preamble}\nimport sys\nfrom volmap_ros.cli import main\n'
        'sys.exit(main(sys.argv[1:]))', *argv]
    return subprocess.run(command, cwd=cwd, capture_output=True, text=True,
                          timeout=COMMAND_TIMEOUT_S)


def refused(argv: Sequence[str], cwd: Path, match: str, *kept: Path, status: int = 2,
            preamble: str = '') -> str:
    """Run ``volmap argv``: it must exit ``status`` with one stderr line ``volmap COMMAND: ...``
    naming ``match``, no traceback, and leave every path of ``kept`` byte-identical.
    -> that line."""
    before = [fingerprint(path) for path in kept]
    done = volmap(argv, cwd, preamble)
    lines = done.stderr.strip().splitlines()
    shown = one_line(done.stderr or done.stdout)
    expect('Traceback' not in done.stderr, f'volmap {argv[0]} printed a traceback: {shown}')
    expect(done.returncode == status,
           f'volmap {argv[0]} exited {done.returncode}, expected {status}: {shown}')
    expect(len(lines) == 1 and lines[0].startswith(f'volmap {argv[0]}: '),
           f'volmap {argv[0]}: expected one error line, got {len(lines)}: {shown}')
    expect(match in lines[0], f'the error line does not say {match!r}: {lines[0]}')
    for path, fingerprint_before in zip(kept, before):
        expect(path.exists() and fingerprint(path) == fingerprint_before,
               f'{path.name} changed although the command was refused')
    return lines[0]


# --------------------------------------------------------------------------- command cases

def evaluate_output_into_its_bag(space: Workspace) -> str:
    """``evaluate --json`` onto its input bag's .mcap and metadata.yaml: refused, the bag
    kept (as reported once: a 2.3 MB recording replaced by a 1.3 kB JSON)."""
    folder = space.folder('evaluate')
    bag = space.copy_bag(folder / 'e2')
    (mcap,) = bag_files(bag)
    targets = [('--json', mcap.name), ('--json', 'metadata.yaml')]
    for option, name in targets:
        refused(['evaluate', '--data', 'bag:e2', '--preset', 'kitti', '--max-frames', '1',
                 option, f'e2/{name}', '-q'], folder, 'would overwrite the input --data bag:e2',
                bag)
    shown = ', '.join(f'{option} e2/{name}' for option, name in targets)
    return f'{shown}: each refused (exit 2), the bag byte-identical'


def segment_bag_many_output_holds_an_input(space: Workspace) -> str:
    """Many-bag ``segment-bag`` whose OUT holds one of its inputs: refused before any bag is
    segmented (as reported once: the input q/lab/d1 replaced)."""
    folder = space.folder('segment_bag')
    space.copy_bag(folder / 'q' / 'd1')
    space.copy_bag(folder / 'q' / 'lab' / 'd1')
    line = refused(['segment-bag', 'q/d1', 'q/lab/d1', 'q/lab', '--overwrite', '--rig', 'kitti',
                    '-q'], folder, 'would overwrite the input IN q/lab/d1', folder / 'q')
    expect(line.startswith('volmap segment-bag: OUT q/lab'), f'names another path: {line}')
    return 'segment-bag q/d1 q/lab/d1 q/lab --overwrite: refused (exit 2), both bags kept'


def train_output_holds_its_init(space: Workspace) -> str:
    """``train --init T/model.pt --output T`` (a random-init checkpoint): refused, kept."""
    folder = space.folder('train_init')
    run = folder / 'T'
    run.mkdir()
    model = write_random_checkpoint(run / 'model.pt')
    refused(['train', '--data', 'toy:1:2', '--epochs', '1', '--widths', '2,2,2,2', '--init',
             'T/model.pt', '--output', 'T', '-q'], folder, 'would overwrite the input --init',
            model)
    return 'train --init T/model.pt --output T: refused (exit 2), the checkpoint kept'


def check_bag_data_end_length(space: Workspace) -> str:
    """The DataEnd record's length field, outside every CRC, damaged: check-bag exits 1."""
    folder = space.folder('check_bag')
    lengths = (0, 5, 260)
    rejected = 0
    for length in lengths:
        bag = write_tiny_bag(folder / f'len{length}')
        (mcap,) = bag_files(bag)
        data = bytearray(mcap.read_bytes())
        at = data_end_offset(bytes(data))
        expect(data[at] == Opcode.DATA_END, f'no DataEnd record at byte {at}')
        data[at + 1:at + RECORD_HEAD] = struct.pack('<Q', length)
        mcap.write_bytes(bytes(data))
        rejected += reader_rejects(bytes(data))
        done = volmap(['check-bag', bag.name], folder)
        expect(done.returncode == 1 and 'CRC: bad' in done.stdout and 'DataEnd' in done.stdout,
               f'check-bag on DataEnd length {length} exited {done.returncode}: '
               f'{one_line(done.stdout)}')
    return (f'DataEnd length set to {", ".join(map(str, lengths))} (the mcap reader rejects '
            f'{rejected} of {len(lengths)}): check-bag exits 1 naming DataEnd each time')


def check_bag_agrees_with_the_reader(space: Workspace) -> str:
    """Every single-byte corruption (two flips) from the DataEnd record to the end of a tiny
    bag, outside every chunk: whatever the mcap reader rejects, check-bag's scan flags."""
    folder = space.folder('check_bag_sweep')
    (mcap,) = bag_files(write_tiny_bag(folder / 'tiny'))
    data = np.frombuffer(mcap.read_bytes(), np.uint8)
    expect(not reader_rejects(data.tobytes()) and not scan_mcap(mcap).problems,
           'the sound bag is not sound')
    damaged = folder / 'damaged.mcap'
    rejected, missed = 0, []
    offsets = range(data_end_offset(data.tobytes()), len(data))
    for offset in offsets:
        for flip in (0x01, 0xFF):
            copy = data.copy()
            copy[offset] ^= flip
            raw = copy.tobytes()
            if not reader_rejects(raw):
                continue
            rejected += 1
            damaged.write_bytes(raw)
            if not scan_mcap(damaged).problems:
                missed.append(offset)
    expect(rejected > 0, 'the reader rejected no corruption')
    expect(not missed, f'check-bag misses corruptions at bytes {sorted(set(missed))[:10]}')
    return (f'{2 * len(offsets)} corruptions of DataEnd, summary and footer: the reader rejects '
            f'{rejected}, check-bag flags all of them')


KILLED_WRITER = ('import os, sys\n'
                 'from volmap_ros.bagio import open_writer\n'
                 'writer = open_writer(sys.argv[1])\n'
                 'writer.add_topic("/t", "std_msgs/msg/String")\n'
                 'os._exit(9)  # as SIGKILL: no cleanup runs\n')
"""A writer killed halfway: its staging folder stays behind."""


def killed_writer_staging_removed(space: Workspace) -> str:
    """A writer killed as by SIGKILL leaves its staging folder; the next run on the same
    output removes it and says so in one line."""
    folder = space.folder('leftovers')
    done = subprocess.run([sys.executable, '-c', KILLED_WRITER, 'drive'], cwd=folder,
                          capture_output=True, text=True, timeout=COMMAND_TIMEOUT_S)
    expect(done.returncode == 9, f'the writer exited {done.returncode}: {one_line(done.stderr)}')
    leftovers = [p.name for p in folder.iterdir() if p.name.startswith(STAGING_PREFIX)]
    expect(len(leftovers) == 1, f'expected one staging folder, found {leftovers}')
    done = volmap(['simulate', '--rig', 'kitti', '--frames', '1', '--density', '0.2',
                   '--out', 'drive'], folder)
    expect(done.returncode == 0, f'simulate exited {done.returncode}: {one_line(done.stderr)}')
    expect(not any(p.name.startswith(STAGING_PREFIX) for p in folder.iterdir()),
           f'{leftovers[0]} is still there after the next run')
    said = [line for line in done.stderr.splitlines() if f'removed {leftovers[0]}' in line]
    expect(len(said) == 1, f'the next run did not say it removed {leftovers[0]}')
    expect((folder / 'drive' / 'metadata.yaml').is_file(), 'the next run wrote no bag')
    return f'{leftovers[0][:28]}...: removed by the next simulate --out drive, and said so'


FULL_DISK = ('import resource, signal\n'
             'signal.signal(signal.SIGXFSZ, signal.SIG_IGN)\n'
             'resource.setrlimit(resource.RLIMIT_FSIZE, (4000, 4000))\n')
"""A file size limit: what a full disk does to the first file larger than 4 kB."""


def train_full_disk_leaves_no_temporary(space: Workspace) -> str:
    """``train`` on a full disk: one line, exit 2, no ``train_frames.npz.tmp.npz``."""
    folder = space.folder('full_disk')
    refused(['train', '--data', 'toy:1:2', '--epochs', '1', '--widths', '2,2,2,2', '--output',
             'T', '-q'], folder, 'train', preamble=FULL_DISK)
    left = [p.name for p in (folder / 'T').rglob('*') if 'tmp' in p.name]
    expect(not left, f'temporary files left: {left}')
    return 'train with files limited to 4 kB: one line (exit 2), no temporary file left'


def damaged_bag_hint_only_where_salvage_exists(space: Workspace) -> str:
    """A damaged bag: ``train`` (no ``--salvage``) does not suggest it, ``evaluate`` does."""
    folder = space.folder('salvage_hint')
    bag = space.copy_bag(folder / 'bag')
    (mcap,) = bag_files(bag)
    data = bytearray(mcap.read_bytes())
    data[len(data) // 3] ^= 0xFF
    mcap.write_bytes(bytes(data))
    line = refused(['train', '--data', 'bag:bag', '--preset', 'kitti', '--epochs', '1',
                    '--output', 'T', '-q'], folder, 'CRC mismatch', bag)
    expect('--salvage' not in line, f'train suggests --salvage, which it lacks: {line}')
    line = refused(['evaluate', '--data', 'bag:bag', '--preset', 'kitti', '--model',
                    'geometric', '-q'], folder, 'CRC mismatch', bag)
    expect(line.endswith('(--salvage reads what is left)'), f'evaluate omits --salvage: {line}')
    return 'a flipped byte: train names the CRC mismatch alone, evaluate adds --salvage'


PARAMS_DEPTH = 5_000


def params_file_nested_too_deep(space: Workspace) -> str:
    """A params file nested 5,000 levels deep: one line, exit 2, no RecursionError traceback."""
    folder = space.folder('params')
    head = '/**:\n  ros__parameters:\n'
    (folder / 'deep.yaml').write_text(f'{head}    a: {"[" * PARAMS_DEPTH}{"]" * PARAMS_DEPTH}\n')
    refused(['simulate', '--rig', 'deep.yaml', '--frames', '1', '--out', 'drive', '-q'], folder,
            'nested too deeply')
    return f'a params file nested {PARAMS_DEPTH:,} levels deep: one line (exit 2), no traceback'


# --------------------------------------------------------------------------- counter cases

def output_topic_onto_an_input(space: Workspace) -> str:
    """``-p output.topic:=`` one of the sensors' own topics: refused, naming that sensor."""
    for assignment, sensor in (('output.topic:=/lidar/s1/points', 'S1'),
                               ('output.colored_topic:=lidar/s5/points', 'S5')):
        try:
            apply_overrides(load_preset('cocoon'), [assignment])
        except ConfigError as error:
            expect(f'sensors.{sensor}.topic' in str(error), f'{assignment}: {error}')
        else:
            raise CaseFailed(f'-p {assignment} accepted: the node would publish onto its input')
    return '-p output.topic:=/lidar/s1/points (and a relative colored topic): refused'


def dds_lost_ignores_saturated_events(space: Workspace) -> str:
    """The reported run: five events carrying INT32_MAX among real losses."""
    clock = {'now': 0.0}
    loss = MiddlewareLoss(['S1'], lambda: clock['now'])
    total = measured = 0
    for step, lost_now in enumerate([3, 0, 5, 0, 2, 0, 4, 0, 1, 0]):
        clock['now'] = float(step + 1)
        if lost_now:
            total += lost_now
            measured += lost_now
            loss.add('S1', total, lost_now)
        else:
            loss.add('S1', INT32_MAX, INT32_MAX)   # the saturated event
            loss.add('S1', total, 0)               # the total as it really stands
    expect(loss.lost['S1'] == measured,
           f'dds_lost {loss.lost["S1"]:,} for {measured} clouds lost')
    return f'{measured} lost among five INT32_MAX events: dds_lost {loss.lost["S1"]}'


def lost_clouds_under_steady_loss(space: Workspace) -> str:
    """600 clouds at 10 Hz, about every other one lost (as reported once: 295 lost, 18 counted)."""
    rng = np.random.default_rng(7)
    stamps = (1_000 * NS_PER_S + np.arange(600, dtype=np.int64) * PERIOD_NS
              + rng.integers(-3_000_000, 3_000_001, 600))
    keep = (np.arange(600) % 2 == 0) | (rng.random(600) < 0.08)
    keep[-1] = True
    monitor = ArrivalMonitor(['S1'])
    for stamp in stamps[keep]:
        monitor.add('S1', int(stamp))
    dropped = int(np.count_nonzero(~keep))
    expect(abs(monitor.lost['S1'] - dropped) <= 0.01 * 600,
           f'lost_clouds {monitor.lost["S1"]} for {dropped} dropped of 600')
    return f'{dropped} of 600 dropped: lost_clouds {monitor.lost["S1"]} (tolerance 6)'


def loss_alarm_once_above_one_percent(space: Workspace) -> str:
    """The node's loss warning: not at 1 % of arrivals, once above it, never twice."""
    alarm = LossAlarm(['S1'])
    arrived = 100 * LOSS_WARN_MIN_SENT
    expect(not alarm.check('S1', arrived, LOSS_WARN_MIN_SENT), 'warned at exactly 1 %')
    expect(alarm.check('S1', arrived, LOSS_WARN_MIN_SENT + 1), 'no warning above 1 %')
    expect(not alarm.check('S1', 2 * arrived, arrived), 'warned twice')
    return f'{LOSS_WARN_MIN_SENT} of {arrived} lost: quiet; one more: one warning, once'


def far_points_dropped_and_counted(space: Workspace) -> str:
    """Finite points up to 3.4e38 m past the sensor's range limit: dropped and counted."""
    xyz = np.random.default_rng(0).uniform(-20.0, 20.0, (400, 3)).astype(np.float32)
    far = np.array([0, 7, 99, 250, 399])
    xyz[far, 0] = [3.4e38, -1e30, 150.0, 1e6, 101.0]
    points = Points(xyz, np.zeros(400, np.float32), np.zeros(400, np.uint16),
                    np.zeros(400, np.uint8), np.full(400, 64, np.uint16))
    result = drop_far(SensorTransformResult(points, 0), np.zeros(3, np.float32), 100.0)
    expect(result.dropped_far == len(far) and len(result.points) == 400 - len(far),
           f'{result.dropped_far} dropped, {len(result.points)} kept of 400')
    expect(float(np.abs(result.points.xyz).max()) <= 100.0, 'a point beyond 100 m kept')
    return f'{len(far)} finite points up to 3.4e38 m past a 100 m limit: dropped and counted'


# --------------------------------------------------------------------------- the suite

CaseFunction = Callable[[Workspace], str]
CASES: dict[str, tuple[str, CaseFunction]] = {
    'evaluate-output-in-its-bag': ('outputs', evaluate_output_into_its_bag),
    'segment-bag-output-holds-an-input': ('outputs', segment_bag_many_output_holds_an_input),
    'train-output-holds-its-init': ('outputs', train_output_holds_its_init),
    'dds-lost-saturated-events': ('counters', dds_lost_ignores_saturated_events),
    'lost-clouds-steady-loss': ('counters', lost_clouds_under_steady_loss),
    'check-bag-data-end-length': ('check-bag', check_bag_data_end_length),
    'check-bag-agrees-with-reader': ('check-bag', check_bag_agrees_with_the_reader),
    'params-file-nested-5000-deep': ('start-up', params_file_nested_too_deep),
    'output-topic-onto-an-input': ('start-up', output_topic_onto_an_input),
    'killed-run-staging-removed': ('leftovers', killed_writer_staging_removed),
    'train-full-disk-no-temporary': ('leftovers', train_full_disk_leaves_no_temporary),
    'salvage-hint-only-where-it-exists': ('messages', damaged_bag_hint_only_where_salvage_exists),
    'far-points-dropped-and-counted': ('input', far_points_dropped_and_counted),
    'loss-alarm-above-one-percent': ('counters', loss_alarm_once_above_one_percent),
}
"""Case name -> (what it guards: outputs, counters, check-bag, start-up, leftovers,
messages or input; the function)."""
BAG_CASES = frozenset({'evaluate-output-in-its-bag', 'segment-bag-output-holds-an-input',
                       'salvage-hint-only-where-it-exists'})
"""The cases that use :meth:`Workspace.sim_bag` (made before them, timed apart)."""


def run_case(name: str, space: Workspace) -> CaseResult:
    """Run case ``name`` in ``space``; a failure of any kind is a result, never raised."""
    area, function = CASES[name]
    start = time.perf_counter()
    try:
        detail, held = function(space), True
    except CaseFailed as failure:
        detail, held = str(failure), False
    except Exception as error:  # noqa: BLE001 - a case that breaks has not held
        detail, held = f'{type(error).__name__}: {one_line(str(error))}', False
    return CaseResult(name, area, held, round(time.perf_counter() - start, 2), detail)
