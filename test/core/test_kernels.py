"""The compiled point stages (volmap_ros/kernels.py) give the numpy stages' bytes, and the
pipeline falls back to numpy when numba does not import."""

from __future__ import annotations

import dataclasses
import logging
import sys

import numpy as np
import pytest

from helpers import REAL_DATA
from volmap_ros import kernels
from volmap_ros.config import config_from_dict, config_to_dict, ConfigError, load_preset
from volmap_ros.pipeline import output_points, VolMapPipeline

CLOUD = np.dtype({'names': ['x', 'y', 'z', 'intensity', 'ring', 'time'],
                  'formats': ['<f4', '<f4', '<f4', '<f4', '<u2', '<f4'],
                  'offsets': [0, 4, 8, 12, 16, 20], 'itemsize': 24})  # the Velodyne driver's
PACKED = np.dtype([('x', '<f4'), ('y', '<f4'), ('z', '<f4'), ('intensity', '<f4'),
                   ('ring', '<u2'), ('time', '<f4')])
"""22-byte records (the simulator's): fields that are not aligned."""
NO_RING = np.dtype([('x', '<f4'), ('y', '<f4'), ('z', '<f4'), ('intensity', '<f4')])


class FixedEngine:
    """Random cell classes and confidences (the network's dtypes), the same every call."""

    def __init__(self, shape: tuple[int, int, int]) -> None:
        rng = np.random.default_rng(1)
        self.classes = rng.integers(0, 6, shape[1:], dtype=np.uint8)
        self.confidence = rng.random(shape[1:], dtype=np.float32)

    def __call__(self, volume: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return self.classes, self.confidence


def pipelines(preset: str, ground: float | None = None) -> tuple[VolMapPipeline, ...]:
    numba = pytest.importorskip('numba', reason='numba is not installed: numpy only')
    assert numba
    config = load_preset(preset)
    if ground is not None:
        config = dataclasses.replace(config, model=dataclasses.replace(config.model,
                                                                       ground_filter=ground))
    made = []
    for mode in ('numba', 'numpy'):
        config = dataclasses.replace(config, pipeline=dataclasses.replace(config.pipeline,
                                                                          kernels=mode))
        made.append(VolMapPipeline(config, FixedEngine(config.grid.shape)))
    assert made[0].kernel_choice.name == 'numba' and made[1].kernel_choice.kernels is None
    return tuple(made)


def edge_cloud(config, sensor, n: int, rng: np.random.Generator, ring: bool) -> np.ndarray:
    """Sensor-frame points around the ROI: on cell boundaries, on the azimuth edge (in the
    vehicle frame), NaN / Inf, the origin, negative and huge intensities."""
    g = config.grid
    cloud = np.zeros(n, CLOUD if ring else NO_RING)
    vehicle = np.stack([rng.uniform(g.x_min - 5, g.x_max + 5, n),
                        rng.uniform(g.y_min - 5, g.y_max + 5, n),
                        rng.uniform(-3, 3, n)], axis=1)
    q = n // 6
    vehicle[:q, 0] = g.x_min + g.cell_size * rng.integers(0, g.rows + 1, q)  # on boundaries
    vehicle[q:2 * q, 1] = g.y_min + g.cell_size * rng.integers(0, g.cols + 1, q)
    if g.azimuth_fov_deg < 180:  # |y| = x tan(fov / 2), up to a few float32 ulps
        x = rng.uniform(1, g.x_max, q)
        edge = x * np.tan(np.deg2rad(g.azimuth_fov_deg / 2)) * (1 + rng.normal(0, 3e-6, q))
        vehicle[2 * q:3 * q, 0], vehicle[2 * q:3 * q, 1] = x, edge * rng.choice([-1, 1], q)
    from volmap_ros.fusion import Extrinsic
    xyz = Extrinsic.from_sensor(sensor).inverse_apply(vehicle.astype(np.float32))
    for axis, name in enumerate('xyz'):
        cloud[name] = xyz[:, axis]
    cloud['intensity'] = rng.uniform(-0.5, 2.0 * config.grid.intensity_max, n)
    if ring:
        cloud['ring'] = rng.integers(0, sensor.layers + 3, n)  # some above the top layer
    bad = rng.choice(n, max(n // 50, 1), replace=False)
    cloud['xyz'[int(rng.integers(3))]][bad[: len(bad) // 2]] = np.nan
    cloud['x'][bad[len(bad) // 2:]] = np.inf
    cloud['intensity'][rng.choice(n, max(n // 50, 1))] = np.nan
    cloud[['x', 'y', 'z']][-1] = (0.0, 0.0, 0.0)  # the origin: elevation NaN
    return cloud


def compare(numba_pipe: VolMapPipeline, numpy_pipe: VolMapPipeline, clouds) -> None:
    results = []
    for pipe in (numba_pipe, numpy_pipe):
        transformed = {name: pipe.transform(name, cloud) for name, cloud in clouds.items()}
        points = {name: t.points for name, t in transformed.items()}
        result = pipe.segment(points)
        encoded = pipe.encoder.encode(result.points) if pipe is numpy_pipe else None
        volume = pipe.encoder._buffer.copy()
        results.append((transformed, result, volume, bytes(output_points(result).data), encoded))
    (t1, r1, v1, b1, _), (t2, r2, v2, b2, reference) = results
    for name in t1:
        assert t1[name].dropped_nonfinite == t2[name].dropped_nonfinite
    for field in ('labels', 'confidence', 'cell_index'):
        a, b = getattr(r1, field), getattr(r2, field)
        assert a.dtype == b.dtype and np.array_equal(a.view(np.uint8), b.view(np.uint8)), field
    for field in ('xyz', 'intensity', 'ring', 'sensor', 'layers'):
        a, b = getattr(r1.points, field), getattr(r2.points, field)
        assert a.dtype == b.dtype and a.shape == b.shape, field
        assert np.ascontiguousarray(a).tobytes() == np.ascontiguousarray(b).tobytes(), field
    assert v1.tobytes() == reference.volume.tobytes() == v2.tobytes()
    assert b1 == b2
    assert r1.kernels is not None and r2.kernels is None


@pytest.mark.parametrize('preset', ['cocoon', 'kitti'])
@pytest.mark.parametrize('ring', [True, False])
def test_kernels_give_the_numpy_bytes_on_edge_cases(preset: str, ring: bool) -> None:
    numba_pipe, numpy_pipe = pipelines(preset)
    config = numba_pipe.config
    rng = np.random.default_rng(5)
    for n in (3000, 1):
        clouds = {s.name: edge_cloud(config, s, n, rng, ring) for s in config.sensors}
        compare(numba_pipe, numpy_pipe, clouds)
    empty = {s.name: np.zeros(0, CLOUD if ring else NO_RING) for s in config.sensors}
    compare(numba_pipe, numpy_pipe, empty)
    compare(numba_pipe, numpy_pipe, {})
    if ring:  # unaligned fields of a read-only buffer
        packed = {name: np.frombuffer(cloud.astype(PACKED).tobytes(), PACKED)
                  for name, cloud in clouds.items()}
        compare(numba_pipe, numpy_pipe, packed)


def test_kernels_ground_filter_and_scaled_intensity() -> None:
    numba_pipe, numpy_pipe = pipelines('cocoon', ground=0.3)
    for pipe in (numba_pipe, numpy_pipe):  # a scale other than 1, and the ground filter
        grid = dataclasses.replace(pipe.config.grid, intensity_max=255.0)
        pipe.config = dataclasses.replace(pipe.config, grid=grid)
        pipe.encoder.grid = grid
    rng = np.random.default_rng(9)
    clouds = {s.name: edge_cloud(numba_pipe.config, s, 2000, rng, False)
              for s in numba_pipe.config.sensors}
    compare(numba_pipe, numpy_pipe, clouds)


def test_kernels_on_a_real_kitti_scan() -> None:
    from volmap_ros.data.kitti import read_velodyne
    from volmap_ros.sim.scans import real_scan_paths
    paths = real_scan_paths(REAL_DATA)
    if not paths:
        pytest.skip(f'no real KITTI scan under {REAL_DATA} (../shared/data/real beside the '
                    'checkout): the synthetic edge cases still ran')
    numba_pipe, numpy_pipe = pipelines('kitti')
    compare(numba_pipe, numpy_pipe, {'velodyne': read_velodyne(paths[0])})


def test_without_numba_the_pipeline_runs_numpy(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, 'numba', None)  # import numba -> ImportError
    monkeypatch.setattr(kernels, '_LOADED', {})
    auto = kernels.select('auto')
    assert auto.kernels is None and auto.name == 'numpy' and auto.level == logging.INFO
    assert 'numba does not import' in auto.message
    asked = kernels.select('numba')
    assert asked.kernels is None and asked.level == logging.WARNING
    config = load_preset('kitti')
    pipe = VolMapPipeline(config, FixedEngine(config.grid.shape))
    cloud = np.zeros(10, NO_RING)
    cloud['x'] = np.linspace(1, 20, 10)
    result = pipe.segment({'velodyne': pipe.transform('velodyne', cloud).points})
    assert pipe.kernel_choice.name == 'numpy' and result.kernels is None
    assert len(output_points(result)) == 10


def test_pipeline_kernels_is_checked() -> None:
    data = config_to_dict(load_preset('cocoon'))
    assert data['pipeline'] == {'kernels': 'auto'}
    data['pipeline']['kernels'] = 'fortran'
    with pytest.raises(ConfigError, match='pipeline.kernels'):
        config_from_dict(data)
    with pytest.raises(kernels.KernelsError, match='fortran'):
        kernels.select('fortran')


def test_kernels_local_ground_is_numpys() -> None:
    from volmap_ros.volume import local_ground
    numba_pipe, _ = pipelines('kitti')
    encoder = numba_pipe.encoder
    rng = np.random.default_rng(3)
    lowest = rng.normal(0, 1, encoder.num_cells).astype(np.float32)
    lowest[rng.random(lowest.size) < 0.7] = np.inf
    lowest[rng.choice(lowest.size, 5)] = np.nan  # np.minimum propagates NaN
    lowest[rng.choice(lowest.size, 5)] = -0.0
    ground = numba_pipe.kernel_choice.kernels.ground(encoder, lowest, 3.2)
    reference = local_ground(lowest, encoder.rows, encoder.cols, 0.4, 3.2)
    assert np.array_equal(ground, reference, equal_nan=True)


@pytest.mark.parametrize('layout,step', [(NO_RING, 4), (CLOUD, 6), (PACKED, None)])
def test_constant_stride_frontend_is_the_generic_ones(layout: np.dtype, step: int | None
                                                      ) -> None:
    numba_pipe, _ = pipelines('kitti')
    compiled = numba_pipe.kernel_choice.kernels
    sensor = numba_pipe.config.sensors[0]
    frontend = numba_pipe.frontends[sensor.name]
    cloud = edge_cloud(numba_pipe.config, sensor, 3000, np.random.default_rng(2),
                       'ring' in layout.names).astype(layout)
    words = kernels._record_words(cloud, True)
    assert (words is None) if step is None else (words[1] == step)
    chosen = compiled.record_words  # the CPU's choice (AVX2: the words); both here
    try:
        compiled.record_words = True
        made = compiled.to_vehicle(frontend, cloud)
        compiled.record_words = False  # the same cloud through the kernel of any strides
        generic = compiled.to_vehicle(frontend, cloud)
    finally:
        compiled.record_words = chosen
    assert made.dropped_nonfinite == generic.dropped_nonfinite > 0
    for field in ('xyz', 'intensity', 'ring', 'sensor', 'layers'):
        a, b = getattr(made.points, field), getattr(generic.points, field)
        assert np.ascontiguousarray(a).tobytes() == np.ascontiguousarray(b).tobytes(), field
    integer = np.dtype([('x', '<f4'), ('y', '<f4'), ('z', '<f4'), ('intensity', '<u4')])
    assert kernels._record_words(np.zeros(4, integer), True) is None  # not all float32
    assert kernels._record_words(np.zeros(4, integer), False) is not None
    assert kernels._record_words(np.zeros(4, NO_RING)[::2], True) is None  # not contiguous


def test_the_frontend_kernel_follows_numbas_target(monkeypatch: pytest.MonkeyPatch) -> None:
    pytest.importorskip('numba')
    from numba.core import config
    monkeypatch.setattr(config, 'CPU_FEATURES', '+avx,+avx2,+fma,-avx512f')  # hC_avx2.sh's
    assert not kernels._targets_avx512()
    monkeypatch.setattr(config, 'CPU_FEATURES', '+avx2,+avx512f,+avx512bw')
    assert kernels._targets_avx512()
