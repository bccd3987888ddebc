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

``int8 --qat`` (:func:`build_int8_qat`, :class:`QatRecipe`) is quantisation-aware fine-tuning
distilled from fp32 instead, on :data:`QAT_DATA`; tried on 2026-12-21 (docs/performance.md,
"Quantisation-aware fine-tuning"), it shrank int8's class IoU gaps to about the tolerance but
not within it, so the shipped IRs are still the accuracy control's. ``spread`` bootstraps the
check's largest class gap over frame subsets (:func:`gap_spread`): how steady its verdict is.

    PYTHONPATH=. .venv/bin/python tools/precision_assets.py check --preset cocoon
    PYTHONPATH=. .venv/bin/python tools/precision_assets.py int8 --preset cocoon
    PYTHONPATH=. .venv/bin/python tools/precision_assets.py int8 --qat --preset kitti --out q.xml
    PYTHONPATH=. .venv/bin/python tools/precision_assets.py spread --preset kitti --int8 q.xml

Needs ``nncf`` (int8 only; the package itself does not).
"""

from __future__ import annotations

import argparse
import copy
import dataclasses
from dataclasses import asdict, dataclass
import io
import json
from pathlib import Path
import sys
import tempfile
import time
from typing import Any, Iterable, Sequence
import warnings

import numpy as np
import torch
from torch import nn

from volmap_ros.config import load_preset, VolMapConfig
from volmap_ros.data.sources import open_source, SourceOptions
from volmap_ros.inference import (export_onnx, fold_batchnorm, head_weights, INT8_RT_KEY,
                                  LabelHead, model_digest, NetworkOutputs)
from volmap_ros.learning.distill import class_divergence
from volmap_ros.model import load_weights, shipped_weights_path
from volmap_ros.point_head import cell_ground, point_features as features_of
from volmap_ros.precision import (checked_labels, CheckFrames, compare_to_fp32, cpu_precisions,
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
SPREAD_SEEDS = 'sim:7032-7159:2'
"""``spread``'s default frames: 256 check frames of seeds beside the shipped check's, used by
nothing else."""
TRAINING_DENSITY = '0.2-0.9'
"""The simulated traffic of the weights' training runs (``--density``)."""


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


@dataclass(frozen=True)
class QatRecipe:
    """How ``int8 --qat`` quantises: NNCF's post-training quantisation of the PyTorch network
    (preset mixed, the convolutions ``ignored`` in fp32) as the start, then quantisation-aware
    fine-tuning distilled from fp32: Adam on the int8 graph's fake-quantised weights and ranges,
    the loss the KL divergence of its class distribution from fp32's on the occupied cells (plus,
    for a point head, the cell term's squared error over its mean square), ``steps`` batches of
    ``batch_size`` training volumes. Every ``evaluate_every`` steps the graph is measured on
    the validation frames (training seeds), and the one that uses the least of the start-up
    tolerance there is written.
    """

    steps: int = 900
    batch_size: int = 4
    lr: float = 1e-4
    evaluate_every: int = 300
    ignored: tuple[str, ...] = ('enc0/1/0/conv2d/0',)
    seed: int = 0


QAT_DATA = {
    'cocoon': ('sim:1050-1299:4',),
    'kitti': ('kitti-tracking:{real}/kitti_tracking::0-95,129-153',
              'kitti:{real}/kitti_object_more/training:10,13,14,16,17,18,20,21,23,24,26,27,28,'
              '29,142,4747', 'sim:1050-1199:2'),
}
"""The fine-tuning frames of ``int8 --qat``: training frames of the shipped weights (for kitti
its real ones too), none of the validation's; ``{real}`` is ``--real-data``."""


def _frames(config: VolMapConfig, preset: str, spec: str, density: str = '') -> list:
    options = SourceOptions(ego_body=EGO_BODY[preset], workers=2, density=density)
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


class Fp32Comparison:
    """How an int8 graph compares with fp32 on check frames, as the start-up check compares
    (per point for weights with a point head): :meth:`of` gives (agreement, largest class IoU
    gap in points), fp32's labels computed once per frame selection."""

    def __init__(self, fp32_graph: Any, point_head: Any, checks: CheckFrames,
                 classes: int) -> None:
        import openvino as ov

        self._core = ov.Core()
        self._reference = CompiledEngine(self.compiled(fp32_graph), point_head)
        self._point_head = point_head
        self._checks = checks
        self._classes = classes
        self._reference_labels: dict[tuple[int, ...], np.ndarray] = {}

    def compiled(self, graph: Any) -> Any:
        return self._core.compile_model(graph, 'CPU', {'INFERENCE_PRECISION_HINT': 'f32'})

    def of(self, compiled: Any, frames: Iterable[int] | None = None) -> tuple[float, float]:
        chosen = tuple(range(len(self._checks.volumes)) if frames is None else frames)
        selected = self._checks.select(chosen)
        if chosen not in self._reference_labels:
            self._reference_labels[chosen] = checked_labels(self._reference, selected)[0]
        labels, truth = checked_labels(CompiledEngine(compiled, self._point_head), selected)
        return compare_to_fp32(labels, self._reference_labels[chosen], truth, self._classes)


def _calibration(config: VolMapConfig, preset: str, spec: str, validation: str
                 ) -> tuple[list[np.ndarray], CheckFrames]:
    encoder = VolumeEncoder(config.grid)
    start = time.perf_counter()
    calibration = [encoder.encode(f.points).volume[None].copy()
                   for f in _frames(config, preset, spec)]
    checks = read_check_frames(preset, validation)
    print(f'{len(calibration)} calibration volumes of {spec}, {len(checks.volumes)} check '
          f'frames of {validation} in {time.perf_counter() - start:.0f} s', file=sys.stderr)
    return calibration, checks


def _save_int8(graph: Any, model: Any, recipe: dict[str, Any], out: Path) -> None:
    """Write ``graph`` with the weights' digest (which the engine checks) and its recipe."""
    import nncf
    import openvino as ov

    graph.set_rt_info(model_digest(model), INT8_RT_KEY)
    graph.set_rt_info(json.dumps({**recipe, 'nncf': nncf.__version__}), ['volmap', 'recipe'])
    ov.save_model(graph, str(out), compress_to_fp16=False)
    print(f'wrote {out} and {out.with_suffix(".bin").name} '
          f'({out.with_suffix(".bin").stat().st_size / 1e3:.0f} kB)')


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
    calibration, checks = _calibration(config, preset, spec, validation)
    onnx = export_onnx(model, config.grid.shape, with_head=True)
    core = ov.Core()
    comparison = Fp32Comparison(core.read_model(onnx), head_weights(model), checks,
                                len(config.class_names))

    def score(compiled: Any, frames: Iterable[int]) -> tuple[float, None]:
        """What the accuracy control keeps within ``max_drop`` of fp32's (1.0)."""
        agreement, gap = comparison.of(compiled, frames)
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
    agreement, gap = comparison.of(comparison.compiled(quantized))
    print(f'int8 on the check frames of {validation}: {agreement:.4%} agreement, IoU gap '
          f'{gap:.2f} points ({TOLERANCE.usage(agreement, gap):.0%} of the tolerance)',
          file=sys.stderr)
    _save_int8(quantized, model, {'calibration': spec, 'validation': validation,
                                  **asdict(recipe), 'weights': path.name}, out)


def distillation_loss(student: Any, teacher: Any, occupied: torch.Tensor) -> torch.Tensor:
    """KL(fp32 || int8) of the class distributions on the occupied cells (B, H, W) bool, plus
    the cell term's squared error over fp32's mean square where there is one."""
    pairs = (student, teacher) if isinstance(student, torch.Tensor) else (student[0], teacher[0])
    loss = class_divergence(*pairs, occupied)
    if not isinstance(student, torch.Tensor):
        error = (student[1] - teacher[1]).pow(2).mean(-1)
        loss = loss + error[occupied].mean() / teacher[1].pow(2).mean().clamp_min(1e-6)
    return loss


def build_int8_qat(preset: str, spec: str, train: Sequence[str], validation: str, out: Path,
                   recipe: QatRecipe) -> None:
    """Quantise the shipped weights of ``preset`` by NNCF (calibrated on ``spec``), fine-tune
    the fake-quantised network towards fp32 on ``train`` (:class:`QatRecipe`), and write the
    graph that uses the least of the start-up tolerance on ``validation``."""
    import nncf
    import openvino as ov

    config = load_preset(preset)
    model, _checkpoint, path = load_weights(config)
    point_head = head_weights(model)
    network = fold_batchnorm(model).eval()
    calibration, checks = _calibration(config, preset, spec, validation)
    encoder = VolumeEncoder(config.grid)
    volumes = np.stack([encoder.encode(f.points).volume.copy() for source in train
                        for f in _frames(config, preset, source, TRAINING_DENSITY)])
    example = torch.zeros((1, *config.grid.shape))

    def graph_of(module: nn.Module) -> Any:
        with torch.no_grad(), warnings.catch_warnings():
            warnings.simplefilter('ignore')  # the tracer's checks of fake-quantised values
            return ov.convert_model(LabelHead(module.eval()), example_input=example,
                                    input=[tuple(example.shape)])

    teacher = NetworkOutputs(copy.deepcopy(network)).eval()
    comparison = Fp32Comparison(graph_of(NetworkOutputs(network)), point_head, checks,
                                len(config.class_names))
    student = nncf.quantize(
        NetworkOutputs(copy.deepcopy(network)),
        nncf.Dataset([torch.from_numpy(volume) for volume in calibration]),
        preset=nncf.QuantizationPreset.MIXED, subset_size=len(calibration),
        ignored_scope=nncf.IgnoredScope(names=[f'model/{name}' for name in recipe.ignored]))
    optimizer = torch.optim.Adam(student.parameters(), lr=recipe.lr)
    rng = np.random.default_rng(recipe.seed)
    torch.manual_seed(recipe.seed)
    best: tuple[float, int, Any] | None = None
    print(f'fine-tuning on {len(volumes)} volumes of {", ".join(train)}', file=sys.stderr)
    for step in range(recipe.steps + 1):
        if step % recipe.evaluate_every == 0 or step == recipe.steps:
            graph = graph_of(student)
            agreement, gap = comparison.of(comparison.compiled(graph))
            usage = TOLERANCE.usage(agreement, gap)
            print(f'step {step}: {agreement:.4%} agreement, IoU gap {gap:.2f} points '
                  f'({usage:.0%} of the tolerance) on {validation}', file=sys.stderr)
            if best is None or usage < best[0]:
                best = (usage, step, graph)
        if step == recipe.steps:
            break
        student.train()
        batch = torch.from_numpy(volumes[rng.choice(
            len(volumes), min(recipe.batch_size, len(volumes)), replace=False)])
        with torch.no_grad():
            target = teacher(batch)
        loss = distillation_loss(student(batch), target, batch.abs().amax(dim=1) > 0)
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
    assert best is not None
    print(f'chose step {best[1]} ({best[0]:.0%} of the tolerance on {validation})',
          file=sys.stderr)
    _save_int8(best[2], model, {'calibration': spec, 'validation': validation, 'qat': {
        **asdict(recipe), 'train': list(train), 'chosen_step': best[1]}, 'weights': path.name},
        out)


SPREAD_FRAMES = (64, 128, 256, 512)
"""The frame counts that :func:`gap_spread` draws."""


def gap_spread(preset: str, spec: str, int8: Sequence[Path], draws: int = 300,
               seed: int = 0) -> dict[int, dict[str, tuple[float, float, float]]]:
    """The largest class IoU gap to fp32 of bf16 (where the CPU has it), the shipped int8 IR
    and each of ``int8``, on ``draws`` draws (with replacement) of N frames of the check frames
    of ``spec``, for N in :data:`SPREAD_FRAMES`: {N: {candidate: (10th, 50th, 90th
    percentile)}}, in points."""
    import openvino as ov

    config = load_preset(preset)
    model = load_weights(config)[0]
    point_head = head_weights(model)
    checks = read_check_frames(preset, spec)
    core = ov.Core()
    graph = core.read_model(export_onnx(model, config.grid.shape, with_head=True))
    paths = {'int8 (shipped)': shipped_weights_path(preset).with_suffix('.int8.xml'),
             **{f'int8 {path}': path for path in int8}}
    # bf16 only where the CPU has it: elsewhere OpenVINO would run something else
    bf16 = ({'bf16': core.compile_model(graph, 'CPU', {'INFERENCE_PRECISION_HINT': 'bf16'})}
            if 'bf16' in cpu_precisions() else {})
    engines = {'fp32': core.compile_model(graph, 'CPU', {'INFERENCE_PRECISION_HINT': 'f32'}),
               **bf16, **{name: core.compile_model(core.read_model(str(path)), 'CPU', {
                   'INFERENCE_PRECISION_HINT': 'f32'}) for name, path in paths.items()}}
    labels = {}
    for name, compiled in engines.items():
        labels[name], truth = checked_labels(CompiledEngine(compiled, point_head), checks)
    items = checks.point_cells if checks.has_points and point_head is not None else checks.cells
    spread = bootstrap_gaps(labels, truth, items // int(np.prod(checks.shape[1:])),
                            len(config.class_names), draws, seed)
    for frames, percentiles in spread.items():
        rows = [f'{name} {low:.2f} / {mid:.2f} / {high:.2f}'
                for name, (low, mid, high) in percentiles.items()]
        print(f'{frames} frames: ' + '; '.join(rows))
    return spread


def bootstrap_gaps(labels: dict[str, np.ndarray], truth: np.ndarray, frame_of: np.ndarray,
                   classes: int, draws: int, seed: int
                   ) -> dict[int, dict[str, tuple[float, float, float]]]:
    """:func:`gap_spread`'s resampling: ``labels`` (M,) per candidate, fp32's under 'fp32',
    ``truth`` (M,) and the frame of each item ``frame_of`` (M,)."""
    by_frame = [np.flatnonzero(frame_of == frame) for frame in range(int(frame_of.max()) + 1)]
    rng = np.random.default_rng(seed)
    spread: dict[int, dict[str, tuple[float, float, float]]] = {}
    for frames in SPREAD_FRAMES:
        gaps: dict[str, list[float]] = {name: [] for name in labels if name != 'fp32'}
        for _ in range(draws):
            chosen = np.concatenate([by_frame[f] for f in rng.integers(0, len(by_frame), frames)])
            for name in gaps:
                gaps[name].append(compare_to_fp32(labels[name][chosen], labels['fp32'][chosen],
                                                  truth[chosen], classes)[1])
        spread[frames] = {name: tuple(float(np.percentile(values, q)) for q in (10, 50, 90))
                          for name, values in gaps.items()}
    return spread


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('what', choices=('check', 'int8', 'spread'))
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
    parser.add_argument('--qat', action='store_true',
                        help='int8 by quantisation-aware fine-tuning from fp32 (QatRecipe) '
                             'instead of the accuracy control')
    parser.add_argument('--qat-data', action='append', default=[], metavar='SPEC',
                        help="--qat's fine-tuning frames (repeat; default: QAT_DATA)")
    parser.add_argument('--qat-steps', type=int, default=QatRecipe.steps)
    parser.add_argument('--real-data', default='../shared/data/real',
                        help="where QAT_DATA's real frames are")
    parser.add_argument('--int8', action='append', default=[], type=Path, metavar='IR',
                        help='spread: another int8 IR of the shipped weights (repeat)')
    parser.add_argument('--out', default='', help='default: beside the shipped weights')
    args = parser.parse_args(argv)
    weights = shipped_weights_path(args.preset)
    if args.what == 'spread':
        print('largest class IoU gap to fp32, points: 10th / 50th / 90th percentile')
        gap_spread(args.preset, args.data or SPREAD_SEEDS, args.int8)
    elif args.what == 'check':
        out = Path(args.out or weights.with_suffix('.check.npz'))
        build_check(args.preset, args.data or CHECK_SEEDS[args.preset], out)
    else:
        out = Path(args.out or weights.with_suffix('.int8.xml'))
        if args.qat:
            train = args.qat_data or [spec.format(real=args.real_data)
                                      for spec in QAT_DATA[args.preset]]
            build_int8_qat(args.preset, args.data or CALIBRATION_SEEDS[args.preset], train,
                           args.validation or VALIDATION_SEEDS, out,
                           QatRecipe(steps=args.qat_steps))
            return 0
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
