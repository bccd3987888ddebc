"""Rebuild the precision assets shipped beside the weights (volmap_ros/weights/).

``check``: ``<preset>.check.npz``, the frames on which ``model.precision: auto`` checks a
reduced precision against fp32 at start-up: 64 encoded volumes (float16), the occupied cells
and the class of each (the majority of its labelled points), and for the point head up to
POINT_SAMPLE ROI points of each frame (their features (float16), cells and labels),
simulated from seeds 7000-7031,
which neither training (1000-1999), validation (5000-5039) nor any reported test (9000-9049,
9100-9111, 9900) uses.

``int8``: ``<preset>.int8.xml`` / ``.bin``, the OpenVINO IR of the shipped weights quantised
to int8 by NNCF post-training quantisation with accuracy control, calibrated on volumes of
TRAINING seeds (the shipped models were trained on simulated seeds 1000-1999 (cocoon) and
1000-1599 (kitti)): 1000-1127, one frame each; the layers that cost most agreement with fp32
on training seeds 1500-1531 are given back to fp32 until at most 0.4 % of the occupied cells
change class there.
The IR records the sha256 of the weights it was made from; the engine refuses it for others.

    PYTHONPATH=. .venv/bin/python tools/precision_assets.py check --preset cocoon
    PYTHONPATH=. .venv/bin/python tools/precision_assets.py int8 --preset cocoon

Needs ``nncf`` (int8 only; the package itself does not).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import sys
import time
from typing import Any, Iterable

import numpy as np

from volmap_ros.config import load_preset, VolMapConfig
from volmap_ros.data.sources import open_source, SourceOptions
from volmap_ros.inference import export_onnx, INT8_RT_KEY, model_digest
from volmap_ros.model import load_weights, shipped_weights_path
from volmap_ros.point_head import cell_ground, point_features as features_of
from volmap_ros.volume import cell_labels, VolumeEncoder

CHECK_SEEDS = {'cocoon': 'sim:7000-7031:2', 'kitti': 'sim:7000-7031:2'}
"""Held apart from training, validation and every reported test (see the module docstring)."""
CALIBRATION_SEEDS = {'cocoon': 'sim:1000-1127:1', 'kitti': 'sim:1000-1127:1'}
"""Training seeds of the shipped weights, one frame each."""
VALIDATION_SEEDS = 'sim:1500-1531:2'
"""The accuracy control's frames: training seeds of both models (cocoon 1000-1999, kitti
1000-1599), not the calibration's."""
EGO_BODY = {'cocoon': True, 'kitti': False}
"""As the weights were trained: the kitti model with ``--no-ego-body``."""


def _frames(config: VolMapConfig, preset: str, spec: str) -> list:
    options = SourceOptions(ego_body=EGO_BODY[preset], workers=2)
    return list(open_source(spec, config, options))


POINT_SAMPLE = 1024
"""ROI points per check frame for the point head's check (a seeded sample)."""


def build_check(preset: str, spec: str, out: Path) -> None:
    """Simulate ``spec`` and write volumes (float16), occupied cells and their labels, and a
    sample of each frame's ROI points with their point-head features, cells and labels."""
    config = load_preset(preset)
    encoder = VolumeEncoder(config.grid)
    classes = len(config.class_names)
    volumes, cells, labels = [], [], []
    point_features, point_cells, point_labels = [], [], []
    rng = np.random.default_rng(7000)
    for number, frame in enumerate(_frames(config, preset, spec)):
        encoded = encoder.encode(frame.points)
        volumes.append(encoded.volume.astype(np.float16))
        occupied = np.flatnonzero(encoded.occupied)
        truth = cell_labels(encoded.cell_index, frame.labels, encoder.num_cells, classes)
        cells.append(occupied + number * encoder.num_cells)
        labels.append(truth[occupied])
        points = frame.points
        lowest, ground = cell_ground(points.xyz[encoded.roi_index, 2], encoded.roi_cell,
                                     config.grid)
        keep = np.sort(rng.permutation(encoded.roi_index.size)[:POINT_SAMPLE])
        index, cell = encoded.roi_index[keep], encoded.roi_cell[keep]
        chosen = points.select(index)
        point_features.append(features_of(chosen.xyz, chosen.intensity, chosen.ring,
                                          chosen.layers, cell, lowest, ground, config.grid)
                              .astype(np.float16))
        point_cells.append(cell + number * encoder.num_cells)
        point_labels.append(frame.labels[index])
    meta = {'preset': preset, 'source': spec, 'ego_body': EGO_BODY[preset],
            'shape': list(config.grid.shape), 'class_names': list(config.class_names),
            'frames': len(volumes), 'labels': 'majority class of the labelled points'}
    meta['points'] = f'up to {POINT_SAMPLE} ROI points per frame (seeded sample)'
    np.savez_compressed(out, volumes=np.stack(volumes), cells=np.concatenate(cells)
                        .astype(np.int32), labels=np.concatenate(labels),
                        point_features=np.concatenate(point_features),
                        point_cells=np.concatenate(point_cells).astype(np.int32),
                        point_labels=np.concatenate(point_labels).astype(np.uint8),
                        meta=np.array(json.dumps(meta)))
    print(f'wrote {out} ({out.stat().st_size / 1e3:.0f} kB): {len(volumes)} frames of {spec}, '
          f'{sum(len(c) for c in cells)} occupied cells')


def build_int8(preset: str, spec: str, validation: str, out: Path, subset: int,
               max_drop: float) -> None:
    """Quantise the shipped weights of ``preset`` with NNCF, calibrated on ``spec``; layers
    are given back to fp32 (accuracy control) until the int8 graph picks fp32's class on all
    but ``max_drop`` of the occupied cells of ``validation`` (training seeds as well)."""
    import nncf
    import openvino as ov

    config = load_preset(preset)
    model, _checkpoint, path = load_weights(config)
    encoder = VolumeEncoder(config.grid)
    start = time.perf_counter()
    calibration = [encoder.encode(f.points).volume[None].copy()
                   for f in _frames(config, preset, spec)]
    checks = [encoder.encode(f.points).volume[None].copy()
              for f in _frames(config, preset, validation)]
    print(f'{len(calibration)} calibration volumes of {spec}, {len(checks)} of {validation} in '
          f'{time.perf_counter() - start:.0f} s', file=sys.stderr)
    core = ov.Core()
    onnx = export_onnx(model, config.grid.shape, with_head=True)
    reference = core.compile_model(core.read_model(onnx), 'CPU',
                                   {'INFERENCE_PRECISION_HINT': 'f32'})

    def agreement(compiled: Any, volumes: Iterable[np.ndarray]) -> float:
        """Share of the occupied cells where ``compiled`` picks fp32's class."""
        same = total = 0
        for volume in volumes:
            occupied = volume[0].max(axis=0) > 0
            same += int(np.count_nonzero((compiled(volume)[0][0] == reference(volume)[0][0])
                                         & occupied))
            total += int(np.count_nonzero(occupied))
        return same / max(total, 1)

    quantized = nncf.quantize_with_accuracy_control(
        core.read_model(onnx), nncf.Dataset(calibration), nncf.Dataset(checks),
        validation_fn=agreement, max_drop=max_drop, drop_type=nncf.DropType.ABSOLUTE,
        subset_size=min(subset, len(calibration)), preset=nncf.QuantizationPreset.MIXED)
    compiled = core.compile_model(quantized, 'CPU', {'INFERENCE_PRECISION_HINT': 'f32'})
    print(f'int8 agreement with fp32 on {validation}: {agreement(compiled, checks):.4%}',
          file=sys.stderr)
    quantized.set_rt_info(model_digest(model), INT8_RT_KEY)
    quantized.set_rt_info(json.dumps({'calibration': spec, 'validation': validation,
                                      'max_drop': max_drop, 'weights': path.name,
                                      'nncf': nncf.__version__}), ['volmap', 'recipe'])
    ov.save_model(quantized, str(out), compress_to_fp16=False)
    print(f'wrote {out} and {out.with_suffix(".bin").name} '
          f'({out.with_suffix(".bin").stat().st_size / 1e3:.0f} kB)')


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('what', choices=('check', 'int8'))
    parser.add_argument('--preset', choices=tuple(CHECK_SEEDS), required=True)
    parser.add_argument('--data', default='', help='frames (default: the seeds above)')
    parser.add_argument('--validation', default='',
                        help='frames of the accuracy control (default: training seeds '
                             'sim:1500-1531:2)')
    parser.add_argument('--max-drop', type=float, default=0.004,
                        help='largest loss of agreement with fp32 (share of occupied cells)')
    parser.add_argument('--subset', type=int, default=300, help='NNCF calibration subset')
    parser.add_argument('--out', default='', help='default: beside the shipped weights')
    args = parser.parse_args(argv)
    weights = shipped_weights_path(args.preset)
    if args.what == 'check':
        out = Path(args.out or weights.with_suffix('.check.npz'))
        build_check(args.preset, args.data or CHECK_SEEDS[args.preset], out)
    else:
        out = Path(args.out or weights.with_suffix('.int8.xml'))
        build_int8(args.preset, args.data or CALIBRATION_SEEDS[args.preset],
                   args.validation or VALIDATION_SEEDS, out, args.subset, args.max_drop)
    return 0


if __name__ == '__main__':
    sys.exit(main())
