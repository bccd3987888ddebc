"""What compiled point stages would gain: numba kernels against the package's numpy stages.

The measurement that made the case for ``volmap_ros/kernels.py`` (``pipeline.kernels``), kept as
it was; the package's kernels are bit-exact where these are not.
Three kernels, one loop each, for the KITTI preset on the first real scan under
``../shared/data/real``: the transform and ring lookup of ``SensorFrontend.to_vehicle`` (identity
rotation, x/y/z/intensity float32 at offsets 0/4/8/12 only), the volume of
``VolumeEncoder.encode`` (simplified: the azimuth test without its exact band, so not
bit-exact in general), and the output record of ``output_points`` (bit-exact). Each is timed
alternately with the numpy stage on the thread's CPU clock; the transform and the output are
checked to give the numpy stage's arrays and bytes.

    pip install numba  # into a separate folder, e.g. --target /tmp/nb, then PYTHONPATH=/tmp/nb
    PYTHONPATH=.:/tmp/nb python tools/numba_points_prototype.py
"""

from __future__ import annotations

import array
import os
from pathlib import Path
import sys
import time
from typing import Any, Callable

os.environ.setdefault('OMP_NUM_THREADS', '1')

import numpy as np  # noqa: E402


def kernels() -> Any:
    """(frontend, volume, output) jitted functions; import numba here (1 s), not at import."""
    from numba import njit

    @njit(nogil=True)
    def frontend(raw, step, shift_z, table, xyz, intensity, ring, key):  # pragma: no cover
        n = xyz.shape[1]
        for i in range(n):
            j = i * step
            x, y, z = raw[j], raw[j + 1], raw[j + 2]
            key[i] = (z * abs(z)) / (x * x + y * y)
            xyz[0, i] = x + np.float32(0)
            xyz[1, i] = y + np.float32(0)
            xyz[2, i] = z + shift_z
            intensity[i] = raw[j + 3]
        bits = key.view(np.uint32)
        exact = 0
        for i in range(n):
            ring[i] = table[bits[i] >> 12]
            exact += ring[i] == 0xFFFF
        return exact

    @njit(nogil=True)
    def volume(x, y, ring, offset, value, x_min, y_min, size, rows, cols, tangent, out, flat,
               occupied):  # pragma: no cover
        for i in range(x.shape[0]):
            r = (x[i] - x_min) / size
            c = (y[i] - y_min) / size
            if 0 <= r < rows and 0 <= c < cols and abs(y[i]) <= x[i] * tangent:
                cell = np.int64(r) * cols + np.int64(c)
                flat[i] = cell
                occupied[cell] = True
                v = min(max(value[i], np.float32(1 / 256)), np.float32(1))
                k = offset[ring[i]] + cell
                if out[k] < v:
                    out[k] = v
            else:
                flat[i] = -1

    @njit(nogil=True)
    def output(x, y, z, intensity, label, confidence, sensor, ring, words):  # pragma: no cover
        conf = confidence.view(np.uint32)
        xb, yb, zb = x.view(np.uint32), y.view(np.uint32), z.view(np.uint32)
        ib = intensity.view(np.uint32)
        for i in range(x.shape[0]):
            b = 6 * i
            words[b], words[b + 1], words[b + 2], words[b + 3] = xb[i], yb[i], zb[i], ib[i]
            words[b + 4] = conf[i]
            words[b + 5] = (np.uint32(label[i]) | (np.uint32(sensor[i]) << np.uint32(8))
                            | (np.uint32(ring[i]) << np.uint32(16)))

    return frontend, volume, output


def main() -> int:
    from std_msgs.msg import Header

    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from bench_points import FixedEngine

    from volmap_ros.cli.bench import REAL_SCANS
    from volmap_ros.config import load_preset
    from volmap_ros.data.kitti import read_velodyne
    from volmap_ros.pipeline import output_points, VolMapPipeline
    from volmap_ros.pointcloud import rclpy_cloud, read_points

    real = Path(__file__).resolve().parent.parent.parent / 'shared' / 'data' / 'real'
    paths = sorted(p for pattern in REAL_SCANS for p in real.glob(pattern))
    if not paths:
        print(f'numba_points_prototype: no real KITTI scan under {real}', file=sys.stderr)
        return 2
    config = load_preset('kitti')
    pipeline = VolMapPipeline(config, FixedEngine(config.grid.shape))
    msg = rclpy_cloud(read_velodyne(paths[0]), Header(frame_id='velodyne'))
    cloud = read_points(msg)
    frontend_np = pipeline.frontends[config.sensors[0].name]
    points = frontend_np.to_vehicle(cloud).points
    result = pipeline.segment({config.sensors[0].name: points})
    encoder, n = pipeline.encoder, len(points)

    start = time.perf_counter()
    frontend, volume, output = kernels()
    print(f'import numba + define: {time.perf_counter() - start:.2f} s')
    raw = np.frombuffer(msg.data, np.float32)
    table = frontend_np.rings.table
    shift_z = frontend_np.extrinsic.translation32[2]

    def nb_frontend() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        xyz, intensity = np.empty((3, n), np.float32), np.empty(n, np.float32)
        ring, key = np.empty(n, np.uint16), np.empty(n, np.float32)
        if frontend(raw, 4, shift_z, table, xyz, intensity, ring, key):
            exact = np.flatnonzero(ring == 0xFFFF)
            ring[exact] = frontend_np.rings.exact(xyz[0, exact], xyz[1, exact],
                                                  cloud['z'][exact])
        return xyz, intensity, ring

    offset = encoder._channel_table(config.sensors[0].layers, encoder.num_cells)
    g = config.grid
    tangent = np.float32(np.tan(np.deg2rad(g.azimuth_fov_deg) / 2))

    def nb_volume() -> None:
        encoder._buffer.fill(0.0)
        volume(points.xyz[:, 0], points.xyz[:, 1], points.ring, offset, points.intensity,
               np.float32(g.x_min), np.float32(g.y_min), np.float32(g.cell_size),
               encoder.rows, encoder.cols, tangent, encoder._buffer.reshape(-1),
               np.empty(n, np.int64), np.zeros(encoder.num_cells, bool))

    def nb_output() -> array.array:
        data = array.array('B', b'\0') * (24 * n)
        output(points.xyz[:, 0], points.xyz[:, 1], points.xyz[:, 2], points.intensity,
               result.labels, result.confidence, points.sensor, points.ring,
               np.frombuffer(data, np.uint32))
        return data

    for name, call in (('frontend', nb_frontend), ('volume', nb_volume),
                       ('output', nb_output)):
        start = time.perf_counter()
        call()
        print(f'compile {name}: {time.perf_counter() - start:.2f} s')
    xyz, intensity, ring = nb_frontend()
    same = (np.array_equal(xyz.T, points.xyz) and np.array_equal(ring, points.ring)
            and np.array_equal(intensity, points.intensity)
            and bytes(nb_output()) == bytes(output_points(result).base.obj))
    print(f'frontend and output identical to numpy: {same}')
    pairs: dict[str, Callable[[], Any]] = {
        'numpy to_vehicle': lambda: frontend_np.to_vehicle(cloud), 'numba frontend': nb_frontend,
        'numpy encode': lambda: encoder.encode(points), 'numba volume': nb_volume,
        'numpy output_points': lambda: output_points(result), 'numba output': nb_output}
    samples: dict[str, list[float]] = {name: [] for name in pairs}
    for _ in range(300):
        for name, call in pairs.items():
            start = time.thread_time()
            call()
            samples[name].append(time.thread_time() - start)
    print(f'{n} points; median CPU ms over 300, alternately; load average '
          f'{os.getloadavg()[0]:.1f}')
    for name, values in samples.items():
        print(f'  {name:<22}{np.median(values) * 1e3:7.3f}')
    return 0 if same else 1


if __name__ == '__main__':
    sys.exit(main())
