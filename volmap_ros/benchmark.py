"""Measuring the segmentation cycle: the one timing loop and latency summary, the machine's peaks
(matrix-multiply rate, copy bandwidth), the memory floor of the point stages, a busy core.

``volmap bench`` (:mod:`volmap_ros.learning.bench`), ``volmap compare``
(:mod:`volmap_ros.learning.comparison`) and ``tools/bench_points.py`` time with
:func:`time_interleaved` and report with :func:`latency_summary`; the bench and the tool estimate
the memory floor with :func:`point_stage_bytes` over :func:`copy_bandwidth`.
"""

from __future__ import annotations

import logging
import os
from pathlib import Path
import platform
import subprocess
import sys
import time
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from volmap_ros.errors import VolmapError

_LOG = logging.getLogger(__name__)

FLOOR_BUFFER_BYTES = 2 << 20
"""Size of the buffers whose copy rate bounds the point stages (see :func:`point_stage_bytes`)."""


class BenchError(VolmapError, ValueError):
    """A bad benchmark option or input; the message names it."""


def latency_summary(samples_ms: Sequence[float]) -> dict[str, float]:
    """{'median_ms', 'p95_ms', 'cycles'} of (N,) milliseconds."""
    values = np.asarray(samples_ms, np.float64)
    return {'median_ms': float(np.median(values)), 'p95_ms': float(np.percentile(values, 95)),
            'cycles': int(values.size)}


def time_interleaved(pipelines: Mapping[Any, Any], inputs: Sequence[Any], cycles: int,
                     warmup: int = 0, call: str = 'segment_messages', pause_s: float = 0.0,
                     block: int = 1, settle: int = 0) -> dict[Any, dict[str, list[float]]]:
    """Cycles of every pipeline on the same inputs, taking turns, each timed on its own.

    ``warmup`` untimed turns of one cycle each come first; then each turn a pipeline runs
    ``settle`` untimed and ``block`` timed cycles in a row (the last turn fewer, so that each is
    timed ``cycles`` times), every pipeline on the same inputs. The first pipeline of a turn
    rotates from turn to turn, so that a change in the machine's load hits them alike.

    Args:
        pipelines: key -> pipeline (e.g. ``volmap@openvino``), or any object with ``call``.
        inputs: what ``call`` takes (per frame, sensor name -> PointCloud2 message for
            ``segment_messages``, decoded clouds for ``segment_arrays``; a volume for an
            engine's ``__call__``), used in turn.
        cycles: timed cycles per pipeline.
        warmup: untimed cycles per pipeline first.
        call: the method that runs one cycle; its result's ``timings_ms`` (where it has one)
            are recorded per stage, and its ``'total'`` replaces the wall time (a cycle that
            leaves a stand-in stage out of its total).
        pause_s: an untimed pause before each turn, so that the previous pipeline's thread pool
            (OpenMP, OpenVINO's TBB) stops spinning before the next one runs.
        block: timed cycles per turn.
        settle: untimed cycles at the start of each turn after the warm-up (the first calls
            after another pipeline ran, or after a change of threads).

    Returns:
        key -> {'total': (cycles,) wall ms of the call, stage: (cycles,) ms per stage}.
    """
    if cycles < 1 or warmup < 0 or not inputs or block < 1 or settle < 0:
        raise BenchError(f'need cycles >= 1, warmup >= 0, block >= 1, settle >= 0 and inputs; '
                         f'got {cycles}, {warmup}, {block}, {settle}, {len(inputs)} inputs')
    names = list(pipelines)
    full, rest = divmod(cycles, block)
    turns = [(0, 1, False)] * warmup + [(settle, block, True)] * full + (
        [(settle, rest, True)] if rest else [])
    samples: dict[Any, dict[str, list[float]]] = {name: {'total': []} for name in names}
    first = 0  # the input of a turn's first cycle
    for turn, (untimed, count, timed) in enumerate(turns):
        shift = turn % len(names)
        for name in names[shift:] + names[:shift]:
            run = getattr(pipelines[name], call)
            if pause_s > 0:
                time.sleep(pause_s)
            for step in range(untimed + count):
                frame = inputs[(first + step) % len(inputs)]
                start = time.perf_counter()
                result = run(frame)
                elapsed = (time.perf_counter() - start) * 1000.0
                if not timed or step < untimed:
                    continue
                timings = getattr(result, 'timings_ms', None) or {}
                samples[name]['total'].append(timings.get('total', elapsed))
                for stage, value in timings.items():
                    if stage != 'total':
                        samples[name].setdefault(stage, []).append(value)
        first += untimed + count
    return samples


PROBE_SIZE = 256
"""N of the small matmul that probes each precision before its peak is measured."""

SLOW_KERNEL_RATIO = 0.25
"""A reduced precision whose probe runs below this share of fp32's has no fast kernel here
(oneDNN's reference kernel, e.g. bf16 under ``ONEDNN_MAX_CPU_ISA=AVX2`` on a CPU whose flags
still say bf16: 100 times slower than fp32, a 2048 matmul half a minute): its peak is not
measured."""

PEAK_CAP_S = 10.0
"""The most seconds one precision's peak may take (the probe's estimate, then a deadline)."""


class SlowKernel(VolmapError, RuntimeError):
    """A precision that the CPU's libraries do not run at speed (see SLOW_KERNEL_RATIO)."""


def _multiply(size: int, dtype: str) -> Callable[[], None]:
    """One ``size`` x ``size`` matmul of ``dtype`` as a call (its operands made once)."""
    import torch

    if dtype == 'int8':
        a = torch.randint(-64, 64, (size, size), dtype=torch.int8)
        b = torch.randint(-64, 64, (size, size), dtype=torch.int8)
        return lambda: torch._int_mm(a, b)
    kind = {'fp32': torch.float32, 'bf16': torch.bfloat16}[dtype]
    a = torch.randn(size, size).to(kind)
    b = torch.randn(size, size).to(kind)
    out = torch.empty(size, size, dtype=kind)
    return lambda: torch.mm(a, b, out=out)


def _rate(multiply: Callable[[], None], size: int) -> float:
    """G(FL)OP/s of one timed call."""
    start = time.perf_counter()
    multiply()
    return 2.0 * size ** 3 / max(time.perf_counter() - start, 1e-9) / 1e9


def probe_rate(dtype: str, size: int = PROBE_SIZE) -> float:
    """The best G(FL)OP/s of five ``size`` matmuls of ``dtype`` (after one untimed)."""
    multiply = _multiply(size, dtype)
    multiply()
    return max(_rate(multiply, size) for _ in range(5))


def measure_peak(size: int = 2048, seconds: float = 1.0, dtype: str = 'fp32',
                 cap_s: float = PEAK_CAP_S) -> dict[str, float]:
    """Matrix-multiply rate with torch's current threads: best and median over ~``seconds``
    (at least 5 calls, unless ``cap_s`` runs out first: then those done, at least one), in
    GFLOP/s (GOP/s for int8).

    ``fp32`` and ``bf16``: ``torch.mm`` (bf16 goes to oneDNN, AMX where the CPU has it);
    ``int8``: ``torch._int_mm`` (int8 x int8 -> int32), a lower bound of the int8 peak where
    that kernel does not use AMX-INT8.
    """
    multiply = _multiply(size, dtype)
    start = time.perf_counter()
    end, deadline = start + seconds, start + cap_s
    for _ in range(2):
        multiply()
    rates: list[float] = []
    while len(rates) < 5 or (time.perf_counter() < end and len(rates) < 200):
        rates.append(_rate(multiply, size))
        if time.perf_counter() > deadline:
            break
    return {'best': float(max(rates)), 'median': float(np.median(rates))}


def check_speed(dtype: str, size: int, fp32_probe: float | None = None,
                cap_s: float = PEAK_CAP_S) -> None:
    """Raises SlowKernel where ``dtype``'s :func:`probe_rate` is below SLOW_KERNEL_RATIO of
    fp32's (``fp32_probe``, else probed right after: a busy machine slows both alike), a
    reference kernel, or says that :func:`measure_peak` at ``size`` (two untimed and five
    timed calls) would take longer than ``cap_s``."""
    probe = probe_rate(dtype)
    fp32_probe = probe_rate('fp32') if fp32_probe is None else fp32_probe
    if probe < SLOW_KERNEL_RATIO * fp32_probe:
        raise SlowKernel(f'{probe:.2f} G/s at N={PROBE_SIZE}, fp32 {fp32_probe:.1f}: no fast '
                         f'{dtype} kernel here{_isa_cap_note()}')
    estimate = 7 * 2.0 * size ** 3 / (probe * 1e9)
    if estimate > cap_s:
        raise SlowKernel(f'{probe:.2f} G/s at N={PROBE_SIZE}: N={size} would take about '
                         f'{estimate:.0f} s, over the cap of {cap_s:.0f} s{_isa_cap_note()}')


def measure_peaks(size: int, precisions: Sequence[str], seconds: float = 1.0,
                  cap_s: float = PEAK_CAP_S, notes: dict[str, str] | None = None
                  ) -> dict[str, dict[str, float]]:
    """{precision: measure_peak(...)} for fp32 (always) and those of ``precisions`` the CPU
    has and its libraries run at speed (:func:`check_speed`); one left out, or a kernel that
    fails, is logged as a warning and, with ``notes``, recorded there ({precision: why})."""
    peaks = {}
    for dtype in ('fp32',) + tuple(p for p in ('bf16', 'int8') if p in precisions):
        try:
            if dtype != 'fp32':
                check_speed(dtype, size, cap_s=cap_s)
            peaks[dtype] = measure_peak(size, seconds, dtype, cap_s)
        except (RuntimeError, NotImplementedError) as exc:
            why = f'not measured ({exc})'
            _LOG.warning(f'{dtype} matmul peak: {why}')
            if notes is not None:
                notes[dtype] = why
    return peaks


def _isa_cap_note() -> str:
    """Where oneDNN's instruction set is capped by the environment, a note naming it."""
    for name in ('ONEDNN_MAX_CPU_ISA', 'DNNL_MAX_CPU_ISA'):
        if os.environ.get(name):
            return f' ({name}={os.environ[name]})'
    return ''


def copy_bandwidth(nbytes: int = FLOOR_BUFFER_BYTES, repeats: int = 200) -> float:
    """Single-thread copy rate of an ``nbytes`` array in bytes (read + written) per second,
    the best of ``repeats``."""
    source = np.ones(max(nbytes // 8, 1), np.float64)
    target = np.empty_like(source)
    best = np.inf
    for _ in range(repeats):
        start = time.perf_counter()
        np.copyto(target, source)
        best = min(best, time.perf_counter() - start)
    return 2.0 * source.nbytes / max(best, 1e-9)


def point_stage_bytes(points: int, clouds: int, grid_shape: Sequence[int], has_ring: bool,
                      ground_filter: bool) -> dict[str, int]:
    """The bytes each point stage of one cycle must read and write at the least.

    The memory floor of a stage is these bytes over :func:`copy_bandwidth` of
    FLOOR_BUFFER_BYTES buffers, one thread (:func:`memory_floor_ms`). It is a lower bound, and
    chosen as one: each stage reads what the stage before has just written, and a cycle's data
    (the KITTI HDL-64's 127k points: 2 to 4 MB a stage; the cocoon's 11k: 0.3 MB) stays in the
    cache, so the rate that bounds a stage is the copy rate of cache-sized buffers, not of
    DRAM; and the bytes are those any implementation must move, not those today's code moves.
    The other estimate there was (``volmap bench``'s: the bytes today's code moves over the
    copy rate of 64 MiB, DRAM's, about three times this one for the KITTI stages) rose with the
    code's waste and with DRAM's slowness, so that a stage could run faster than its "floor".

    decode: nothing (a view of the message). to_vehicle: read x, y, z, intensity (and a
    uint16 ring where the message has one), write xyz and intensity (float32) and the ring
    (uint16); the sensor and layer columns are constants of a cloud. fusion: nothing (the
    stages could read each cloud where it lies). volume: read x, y, intensity, ring; write an
    int64 cell index and the float32 volume. backproject: read the cell index, write label
    (1 B) and confidence (4 B). ground_filter: read z, cell, label; write label. encode: read
    the output fields from their columns (the sensor index only for several clouds: one
    cloud's is the buffer's zero fill), write the output point.

    Args:
        points: points in the cycle, all clouds together.
        clouds: sensor clouds in the cycle.
        grid_shape: the volume's (C, H, W).
        has_ring: whether the messages carry a ring field.
        ground_filter: whether the ground filter runs.

    Returns:
        {stage: bytes} for decode, to_vehicle, fusion, volume, backproject, ground_filter,
        encode.
    """
    from volmap_ros.pipeline import OUTPUT_DTYPE

    cells = int(np.prod(grid_shape))
    sensor = OUTPUT_DTYPE['sensor'].itemsize if clouds == 1 else 0
    return {'decode': 0, 'to_vehicle': points * (16 + (2 if has_ring else 0) + 18),
            'fusion': 0, 'volume': points * (8 + 4 + 2 + 8) + cells * 4,
            'backproject': points * (8 + 5),
            'ground_filter': points * (4 + 8 + 1 + 1) if ground_filter else 0,
            'encode': points * (2 * OUTPUT_DTYPE.itemsize - sensor)}


def memory_floor_ms(stage_bytes: Mapping[str, int], bandwidth: float) -> dict[str, float]:
    """{stage: ms} of :func:`point_stage_bytes` over ``bandwidth`` (bytes per second)."""
    return {stage: 1000.0 * count / bandwidth for stage, count in stage_bytes.items()}


class BusyCore:
    """A second process spinning on the CPU for the lifetime of the ``with`` block (killed at
    the end): what a node shares its two cores with on a loaded vehicle computer."""

    def __init__(self) -> None:
        self.process: Any = None

    def __enter__(self) -> 'BusyCore':
        self.process = subprocess.Popen([sys.executable, '-c', 'while True: pass'])
        time.sleep(0.2)  # let it start spinning
        return self

    def __exit__(self, *_exc: Any) -> None:
        self.process.kill()
        self.process.wait()


def cpu_name() -> str:
    """The CPU's model name (``/proc/cpuinfo``), else what ``platform`` says."""
    try:
        for line in Path('/proc/cpuinfo').read_text().splitlines():
            if line.startswith('model name'):
                return line.split(':', 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or 'unknown'


def software_versions() -> dict[str, str]:
    """{package: version} of Python and the numerical packages that are installed."""
    import importlib.metadata

    versions = {'python': platform.python_version()}
    for package in ('torch', 'numpy', 'onnxruntime', 'openvino', 'onnx'):
        try:
            versions[package] = importlib.metadata.version(package)
        except importlib.metadata.PackageNotFoundError:
            pass
    return versions
