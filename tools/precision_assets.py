"""Rebuild the precision assets shipped beside the weights (volmap_ros/weights/).

``check``: ``<preset>.check.npz``, the frames on which ``model.precision: auto`` checks a
reduced precision against fp32 at start-up: 64 encoded volumes (float16), the occupied cells
and the class of each (the majority of its labelled points), and for the point head up to
POINT_SAMPLE ROI points of each frame (their features (float16), cells and labels),
simulated from seeds 7000-7031,
which neither training (1000-1999), validation (5000-5039) nor any reported test (9000-9049,
9100-9111, 9900) uses.

``int8``: ``<preset>.int8.xml`` / ``.bin``, the OpenVINO IR of the shipped weights quantised
to int8 by NNCF post-training quantisation with accuracy control (preset mixed), calibrated on
volumes of TRAINING seeds (the sim-trained weights were trained on simulated seeds 1000-1999
(cocoon) and 1000-1599 (kitti_sim.pt, where kitti.pt starts); kitti.pt's own training frames
include sim:1000-1149:2): 1000-1127, one frame each. The accuracy control measures on check
frames of training seeds 1500-1531 x 2, exactly as the start-up check does (cells, or the
point head's labels), and gives layers back to fp32 until the preset's :data:`RECIPES` bound
holds there: ``agreement`` (the shipped IRs: at most 0.4 % of the occupied cells change class)
or ``tolerance`` (at most ``max_drop`` of the start-up tolerance used, e.g. 0.5: IoU gaps of
0.25 points and 99.75 % agreement). The IR records the sha256 of the weights it was made from
(the engine refuses it for others) and its recipe.

Tried on 2026-12-21 for issue #25 (AVX2 int8 is 1.8-2x faster than fp32), none within the
tolerance on both presets' check frames, so the shipped IRs are unchanged: real KITTI training
frames in the calibration (the check frames are simulated: far worse), full bias correction
(no change), activation ranges MINMAX (worse), MEAN_QUANTILE, MEAN_NO_OUTLIERS_MINMAX (worse),
HISTOGRAM (kitti's best: 0.62 / 0.70 points AVX2 / native; cocoon worse), the first
convolution, the classifier and the point head's cell term in fp32 (worse), the whole
full-resolution level in fp32 (99.86 % agreement, gap unchanged, speed-up 1.3x), and the
``tolerance`` control (gives back most of the network before the bound holds).

    PYTHONPATH=. .venv/bin/python tools/precision_assets.py check --preset cocoon
    PYTHONPATH=. .venv/bin/python tools/precision_assets.py int8 --preset cocoon

Needs ``nncf`` (int8 only; the package itself does not).
"""

from __future__ import annotations

import argparse
import dataclasses
from dataclasses import asdict, dataclass
import io
import json
from pathlib import Path
import sys
import tempfile
import time
from typing import Any, Iterable

import numpy as np

from volmap_ros.config import load_preset, VolMapConfig
from volmap_ros.data.sources import open_source, SourceOptions
from volmap_ros.inference import export_onnx, head_weights, INT8_RT_KEY, model_digest
from volmap_ros.model import load_weights, shipped_weights_path
from volmap_ros.point_head import cell_ground, point_features as features_of
from volmap_ros.precision import (checked_labels, CheckFrames, compare_to_fp32,
                                  load_check_frames, TOLERANCE)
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


@dataclass(frozen=True)
class Int8Recipe:
    """How ``int8`` quantises (NNCF post-training quantisation with accuracy control, preset
    mixed: symmetric per-channel weights, asymmetric per-tensor activations).

    Attributes:
        control: what the accuracy control bounds on the validation frames: ``agreement``
            (the share of their occupied cells with fp32's class may fall by ``max_drop``) or
            ``tolerance`` (the share of the start-up check's tolerance the int8 graph uses
            there, :meth:`~volmap_ros.precision.Tolerance.usage`, at most ``max_drop``).
        max_drop: the bound.
        activation_ranges: NNCF's range estimator of the activations, a
            ``RangeEstimatorParametersSet`` name (NNCF's default: ``MEAN_MINMAX``).
    """

    control: str = 'agreement'
    max_drop: float = 0.004
    activation_ranges: str = 'MEAN_MINMAX'


RECIPES = {'cocoon': Int8Recipe(), 'kitti': Int8Recipe()}
"""The recipe of each shipped IR (see the module docstring for what else was tried)."""


def _frames(config: VolMapConfig, preset: str, spec: str) -> list:
    options = SourceOptions(ego_body=EGO_BODY[preset], workers=2)
    return list(open_source(spec, config, options))


POINT_SAMPLE = 1024
"""ROI points per check frame for the point head's check (a seeded sample)."""


def encode_check_frames(preset: str, spec: str) -> dict[str, np.ndarray]:
    """Simulate (or read) ``spec`` and encode it as check frames: the arrays of a
    ``.check.npz`` (volumes (float16), occupied cells and their labels, a sample of each
    frame's ROI points with their point-head features (float16), cells and labels, meta)."""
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
    return {'volumes': np.stack(volumes), 'cells': np.concatenate(cells).astype(np.int32),
            'labels': np.concatenate(labels), 'point_features': np.concatenate(point_features),
            'point_cells': np.concatenate(point_cells).astype(np.int32),
            'point_labels': np.concatenate(point_labels).astype(np.uint8),
            'meta': np.array(json.dumps(meta))}


def build_check(preset: str, spec: str, out: Path) -> None:
    """Write the check frames of ``spec`` (:func:`encode_check_frames`) to ``out``."""
    arrays = encode_check_frames(preset, spec)
    np.savez_compressed(out, **arrays)
    print(f'wrote {out} ({out.stat().st_size / 1e3:.0f} kB): {len(arrays["volumes"])} frames '
          f'of {spec}, {arrays["cells"].size} occupied cells')


def read_check_frames(preset: str, spec: str) -> CheckFrames:
    """Check frames of ``spec`` in memory, exactly as the start-up check reads a file."""
    buffer = io.BytesIO()
    np.savez_compressed(buffer, **encode_check_frames(preset, spec))
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / 'frames.check.npz'
        path.write_bytes(buffer.getvalue())
        return load_check_frames(path)


class CompiledEngine:
    """An OpenVINO compiled model of the exported graph as the check runs an engine
    (``__call__``, ``point_inputs``, ``point_head``)."""

    def __init__(self, compiled: Any, point_head: Any) -> None:
        self._compiled = compiled
        self.point_head = point_head

    def __call__(self, volume: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        outputs = self._compiled(volume[None])
        return outputs[0][0], outputs[1][0]

    def point_inputs(self, volume: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        outputs = self._compiled(volume[None])
        cell_term = outputs[2]  # (1, H, W, hidden) -> (H * W, hidden) rows, as the engines
        return (outputs[0][0], outputs[1][0],
                np.ascontiguousarray(cell_term.reshape(-1, cell_term.shape[-1]), np.float32))


def build_int8(preset: str, spec: str, validation: str, out: Path, subset: int,
               recipe: Int8Recipe) -> None:
    """Quantise the shipped weights of ``preset`` with NNCF, calibrated on ``spec``; layers
    are given back to fp32 (accuracy control) until the int8 graph stays within ``recipe``'s
    bound on the check frames of ``validation`` (training seeds as well), measured as the
    start-up check measures (per point for weights with a point head)."""
    import nncf
    from nncf.quantization.advanced_parameters import AdvancedQuantizationParameters
    from nncf.quantization.range_estimator import RangeEstimatorParametersSet
    import openvino as ov

    config = load_preset(preset)
    model, _checkpoint, path = load_weights(config)
    point_head = head_weights(model)
    classes = len(config.class_names)
    encoder = VolumeEncoder(config.grid)
    start = time.perf_counter()
    calibration = [encoder.encode(f.points).volume[None].copy()
                   for f in _frames(config, preset, spec)]
    checks = read_check_frames(preset, validation)
    print(f'{len(calibration)} calibration volumes of {spec}, {len(checks.volumes)} check '
          f'frames of {validation} in {time.perf_counter() - start:.0f} s', file=sys.stderr)
    core = ov.Core()
    onnx = export_onnx(model, config.grid.shape, with_head=True)
    reference = CompiledEngine(core.compile_model(core.read_model(onnx), 'CPU', {
        'INFERENCE_PRECISION_HINT': 'f32'}), point_head)
    reference_labels: dict[tuple[int, ...], np.ndarray] = {}

    def compared(compiled: Any, frames: Iterable[int]) -> tuple[float, float]:
        """(agreement, largest class IoU gap) of ``compiled`` with fp32 on these frames."""
        chosen = tuple(frames)
        selected = checks.select(chosen)
        if chosen not in reference_labels:
            reference_labels[chosen] = checked_labels(reference, selected)[0]
        labels, truth = checked_labels(CompiledEngine(compiled, point_head), selected)
        return compare_to_fp32(labels, reference_labels[chosen], truth, classes)

    def score(compiled: Any, frames: Iterable[int]) -> tuple[float, None]:
        """What the accuracy control keeps within ``max_drop`` of fp32's (1.0)."""
        agreement, gap = compared(compiled, frames)
        return (agreement if recipe.control == 'agreement'
                else 1.0 - TOLERANCE.usage(agreement, gap)), None

    frames = range(len(checks.volumes))
    estimator = getattr(RangeEstimatorParametersSet, recipe.activation_ranges)
    quantized = nncf.quantize_with_accuracy_control(
        core.read_model(onnx), nncf.Dataset(calibration),
        nncf.Dataset(list(frames), lambda number: checks.volumes[number][None]),
        validation_fn=score, max_drop=recipe.max_drop, drop_type=nncf.DropType.ABSOLUTE,
        subset_size=min(subset, len(calibration)), preset=nncf.QuantizationPreset.MIXED,
        advanced_quantization_parameters=AdvancedQuantizationParameters(
            activations_range_estimator_params=estimator))
    compiled = core.compile_model(quantized, 'CPU', {'INFERENCE_PRECISION_HINT': 'f32'})
    agreement, gap = compared(compiled, frames)
    print(f'int8 on the check frames of {validation}: {agreement:.4%} agreement, IoU gap '
          f'{gap:.2f} points ({TOLERANCE.usage(agreement, gap):.0%} of the tolerance)',
          file=sys.stderr)
    quantized.set_rt_info(model_digest(model), INT8_RT_KEY)
    quantized.set_rt_info(json.dumps({'calibration': spec, 'validation': validation,
                                      **asdict(recipe), 'weights': path.name,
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
    parser.add_argument('--control', choices=('agreement', 'tolerance'),
                        help="what the accuracy control bounds (default: the preset's recipe)")
    parser.add_argument('--max-drop', type=float,
                        help="its bound (default: the preset's recipe)")
    parser.add_argument('--activation-ranges', metavar='NAME',
                        help="NNCF's range estimator of the activations (default: the "
                             "preset's recipe)")
    parser.add_argument('--subset', type=int, default=300, help='NNCF calibration subset')
    parser.add_argument('--out', default='', help='default: beside the shipped weights')
    args = parser.parse_args(argv)
    weights = shipped_weights_path(args.preset)
    if args.what == 'check':
        out = Path(args.out or weights.with_suffix('.check.npz'))
        build_check(args.preset, args.data or CHECK_SEEDS[args.preset], out)
    else:
        out = Path(args.out or weights.with_suffix('.int8.xml'))
        recipe = dataclasses.replace(RECIPES[args.preset], **{
            field: value for field, value in (('control', args.control),
                                              ('max_drop', args.max_drop),
                                              ('activation_ranges', args.activation_ranges))
            if value is not None})
        build_int8(args.preset, args.data or CALIBRATION_SEEDS[args.preset],
                   args.validation or VALIDATION_SEEDS, out, args.subset, recipe)
    return 0


if __name__ == '__main__':
    sys.exit(main())
