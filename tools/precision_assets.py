"""Rebuild the precision assets shipped beside the weights (volmap_ros/weights/).

``check``: ``<preset>.check.npz``, the frames on which ``model.precision: auto`` checks a
reduced precision against fp32 at start-up: 64 encoded volumes (float16), the occupied cells
and the class of each (the majority of its labelled points), simulated from seeds 7000-7031,
which neither training (1000-1999), validation (5000-5039) nor any reported test (9000-9049,
9100-9111, 9900) uses.

``int8``: ``<preset>.int8.xml`` / ``.bin``, the OpenVINO IR of the shipped weights quantised
to int8 by NNCF post-training quantisation, calibrated on volumes of TRAINING seeds (the
shipped models were trained on simulated seeds 1000-1999 (cocoon) and 1000-1599 (kitti)).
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

import numpy as np

from volmap_ros.config import load_preset, VolMapConfig
from volmap_ros.data.sources import open_source, SourceOptions
from volmap_ros.inference import export_onnx, INT8_RT_KEY, model_digest
from volmap_ros.model import load_weights, shipped_weights_path
from volmap_ros.volume import cell_labels, VolumeEncoder

CHECK_SEEDS = {'cocoon': 'sim:7000-7031:2', 'kitti': 'sim:7000-7031:2'}
"""Held apart from training, validation and every reported test (see the module docstring)."""
CALIBRATION_SEEDS = {'cocoon': 'sim:1000-1127:1', 'kitti': 'sim:1000-1127:1'}
"""Training seeds of the shipped weights, one frame each."""
EGO_BODY = {'cocoon': True, 'kitti': False}
"""As the weights were trained: the kitti model with ``--no-ego-body``."""


def _frames(config: VolMapConfig, preset: str, spec: str) -> list:
    options = SourceOptions(ego_body=EGO_BODY[preset], workers=2)
    return list(open_source(spec, config, options))


def build_check(preset: str, spec: str, out: Path) -> None:
    """Simulate ``spec`` and write volumes (float16), occupied cells and their labels."""
    config = load_preset(preset)
    encoder = VolumeEncoder(config.grid)
    classes = len(config.class_names)
    volumes, cells, labels = [], [], []
    for number, frame in enumerate(_frames(config, preset, spec)):
        encoded = encoder.encode(frame.points)
        volumes.append(encoded.volume.astype(np.float16))
        occupied = np.flatnonzero(encoded.occupied)
        truth = cell_labels(encoded.cell_index, frame.labels, encoder.num_cells, classes)
        cells.append(occupied + number * encoder.num_cells)
        labels.append(truth[occupied])
    meta = {'preset': preset, 'source': spec, 'ego_body': EGO_BODY[preset],
            'shape': list(config.grid.shape), 'class_names': list(config.class_names),
            'frames': len(volumes), 'labels': 'majority class of the labelled points'}
    np.savez_compressed(out, volumes=np.stack(volumes), cells=np.concatenate(cells)
                        .astype(np.int32), labels=np.concatenate(labels),
                        meta=np.array(json.dumps(meta)))
    print(f'wrote {out} ({out.stat().st_size / 1e3:.0f} kB): {len(volumes)} frames of {spec}, '
          f'{sum(len(c) for c in cells)} occupied cells')


def build_int8(preset: str, spec: str, out: Path, subset: int) -> None:
    """Quantise the shipped weights of ``preset`` with NNCF, calibrated on ``spec``."""
    import nncf
    import openvino as ov

    config = load_preset(preset)
    model, _checkpoint, path = load_weights(config)
    encoder = VolumeEncoder(config.grid)
    start = time.perf_counter()
    calibration = [encoder.encode(f.points).volume[None].copy()
                   for f in _frames(config, preset, spec)]
    print(f'{len(calibration)} calibration volumes of {spec} in '
          f'{time.perf_counter() - start:.0f} s', file=sys.stderr)
    graph = ov.Core().read_model(export_onnx(model, config.grid.shape, with_head=True))
    quantized = nncf.quantize(graph, nncf.Dataset(calibration),
                              subset_size=min(subset, len(calibration)),
                              preset=nncf.QuantizationPreset.PERFORMANCE)
    quantized.set_rt_info(model_digest(model), INT8_RT_KEY)
    quantized.set_rt_info(json.dumps({'calibration': spec, 'weights': path.name,
                                      'nncf': nncf.__version__}), ['volmap', 'recipe'])
    ov.save_model(quantized, str(out), compress_to_fp16=False)
    print(f'wrote {out} and {out.with_suffix(".bin").name} '
          f'({out.with_suffix(".bin").stat().st_size / 1e3:.0f} kB)')


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('what', choices=('check', 'int8'))
    parser.add_argument('--preset', choices=tuple(CHECK_SEEDS), required=True)
    parser.add_argument('--data', default='', help='frames (default: the seeds above)')
    parser.add_argument('--subset', type=int, default=300, help='NNCF calibration subset')
    parser.add_argument('--out', default='', help='default: beside the shipped weights')
    args = parser.parse_args(argv)
    weights = shipped_weights_path(args.preset)
    if args.what == 'check':
        out = Path(args.out or weights.with_suffix('.check.npz'))
        build_check(args.preset, args.data or CHECK_SEEDS[args.preset], out)
    else:
        out = Path(args.out or weights.with_suffix('.int8.xml'))
        build_int8(args.preset, args.data or CALIBRATION_SEEDS[args.preset], out, args.subset)
    return 0


if __name__ == '__main__':
    sys.exit(main())
